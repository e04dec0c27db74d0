"""``rollover estimate``: the online estimator run offline over a test, estimates to MCAP."""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from rollover_ros.commands.arg_types import (
    add_foxglove_option,
    number_in,
    output_file,
    update_interval_s,
)
from rollover_ros.commands.ingest_cmd import FORMATS, add_input_options, read_and_warn
from rollover_ros.commands.log import log
from rollover_ros.commands.progress import progress

HELP = "run the online phase/rest estimator over a test and write its estimates to MCAP"
DESCRIPTION = """\
Run the streaming estimator (the one the ROS node runs) over a test's data in time order, as
if it were arriving live, and write every estimate as a rollover_msgs/msg/RolloverEstimate on
/rollover/estimate into an MCAP file (Foxglove opens it). The file is also the test record it
ran on (every channel it was fed, the metadata): inspect, fit and estimate read it as one.
Prints the phase changes and how the predicted rest distance and number of rolls
converge, against the measured values where the record has them. With --plot, also a figure
of that: the predicted rest distance (ft) and number of rolls with their 1-sigma bands over
time, the measured values, the roll rate tracked and the phases declared.

The record's roll initiation, first contact and trip speed are given to the estimator
(--detect-events: it finds them itself). Every channel the record has goes in: roll rate,
roll angles (video, digitised graphs), positions, GPS speed before trip. The estimator is
the node's (docs/online.md): weighted parameter sets of the model, each weighted by every
sample through a correlated model-discrepancy filter, predictions anchored on the measured
state. Also prints the phase changes with the phase probabilities, and the samples it
skipped and why. SI units in the messages.

""" + FORMATS


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the subcommand."""
    p = sub.add_parser("estimate", help=HELP, description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p)
    p.add_argument("-o", "--output", metavar="OUT.mcap", type=output_file,
                   help="the MCAP file to write (whole or not at all); needed unless --json, "
                        "--plot or --live")
    p.add_argument("--json", action="store_true",
                   help="print the run as JSON (phase changes, last prediction, measured, "
                        "skipped samples) instead of the table")
    p.add_argument("--plot", metavar="OUT.png", type=output_file,
                   help="also draw the predictions over time with their 1-σ bands (PNG)")
    p.add_argument("--detect-events", action="store_true",
                   help="do not give the estimator the record's trip, contact and speed")
    # fit.online.UPDATE_S, written out (the parser is built without importing numpy;
    # tests/rollover_ros/test_cli.py holds the two equal)
    p.add_argument("--update-s", type=update_interval_s, default=0.02,
                   help="time between estimates, s (0.001–1; default 0.02: 50 Hz; 0.01 "
                        "takes 1.7–1.9 times as long: docs/online.md, Speed)")
    # fit.online.ROLLING_SHAPES, written out: the parser is built without importing numpy
    # (tests/rollover_ros/test_cli.py runs every one of them through this option)
    p.add_argument("--rolling-shape", choices=("physics", "paper"), default="physics",
                   help="the prior of how the roll rate falls from the peak to rest: physics "
                        "(default; fitted to rigid-body rollovers, whose roll rate holds up "
                        "and then falls ever faster) or paper (the paper's constant "
                        "deceleration); docs/online.md")
    live = p.add_argument_group(
        "live view", "Play the test at its own pace and serve it to Foxglove (Open connection "
        "> Foxglove WebSocket > ws://127.0.0.1:PORT; layout: docs/foxglove_layout.json): roll "
        "rate, roll angle, phase, df and θf ± σ, events, skipped samples. No ROS needed.")
    live.add_argument("--live", action="store_true",
                      help="run at the record's pace (with --foxglove)")
    add_foxglove_option(live, "serve a Foxglove WebSocket")
    live.add_argument("--rate", type=number_in(0.01, 1000.0, "×"), default=1.0,
                      help="play at this multiple of real time (default 1)")
    live.add_argument("--wait-timeout", type=number_in(0.0, 3600.0, " s"), default=60.0,
                      help="wait this long for a Foxglove client to subscribe before "
                           "playing (default 60 s; it plays anyway after)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Estimate and write. Raises RolloverError for bad input."""
    from fit.model.units import m_s_to_mph
    from fit.online import ASSUMED_V0_M_S, rolling_shape
    from ingest.errors import IngestError
    from ingest.replay import run_record
    from rollover_ros.live_view import LINGER_S, serve

    if args.live != (args.foxglove is not None):
        raise IngestError("--live and --foxglove go together: --live --foxglove [PORT]")
    if args.output is None and not (args.json or args.plot or args.live):
        raise IngestError("say where the estimates go: -o OUT.mcap, --json, --plot OUT.png, "
                          "or play them live: --live --foxglove [PORT]")
    record = read_and_warn(args)
    view = serve(record, args.foxglove, args.rate, args.wait_timeout) if args.live else None
    start = time.perf_counter()
    try:
        with _progress(record, view is None) as observe:
            estimator = run_record(record, use_given_events=not args.detect_events,
                                   update_s=args.update_s,
                                   tuning=rolling_shape(args.rolling_shape),
                                   observe=observe if view is None else view[1])
    finally:
        if view is not None:
            time.sleep(LINGER_S)  # the clients' last messages are still being sent
            view[0].stop()
    estimates = estimator.estimates
    elapsed = time.perf_counter() - start
    from_positions = estimator.trip_speed_from_positions
    if estimator.trip_speed_assumed:
        log.warning(f"{record.test_id}: no trip speed (none given, no GPS speed before "
                    f"trip, too few positions after it): the predictions assume "
                    f"{ASSUMED_V0_M_S:.1f} m/s ({m_s_to_mph(ASSUMED_V0_M_S):.0f} mph)")
    elif from_positions is not None:
        log.info(f"note: {record.test_id}: trip speed {from_positions:.1f} m/s "
                 f"({m_s_to_mph(from_positions):.0f} mph) from the positions after roll "
                 "initiation (none given, no GPS speed before trip)")
    if not estimates:
        raise IngestError(f"{record.test_id}: the estimator produced no estimate: "
                          f"{_why_none(record, estimator)}")
    if args.output is not None:
        from rollover_ros.estimate_msg import write_estimates

        write_estimates(record, estimates, args.output)
    if args.json:
        print(_json(record, estimates, estimator, elapsed, args.rolling_shape))
    else:
        _print_summary(record, estimates, estimator, elapsed)
    if args.output is not None:
        log.info(f"wrote {args.output}")
    if args.plot:
        from fit.present.figures import save_png
        from fit.present.online_figures import estimates_figure

        title = f"{record.test_id}: online estimates" + (" (SYNTHETIC data)" if record.synthetic
                                                          else "")
        fig = estimates_figure(estimates, measured_df_m=record.rest_distance_m,
                               measured_thetaf_rad=record.total_roll_rad, title=title)
        try:
            save_png(fig, args.plot)
        except OSError as exc:
            raise IngestError(f"{args.plot}: cannot write: {exc}") from None
        log.info(f"wrote {args.plot}")
    return 0


@contextmanager
def _progress(record: Any, shown: bool) -> Iterator[Any]:
    """An observer for `run_record` that moves a progress bar every 1000 samples fed (None
    where no bar is drawn: ``-q``, not a terminal, or the live view)."""
    from ingest.replay import STREAMS
    from rollover_ros.commands.log import progress_shown

    if not (shown and progress_shown()):
        yield None
        return
    channels = record.channels()
    total = sum(channels[name].t_s.size for name in STREAMS if name in channels)
    with progress(total // 1000 + 1, f"estimating {record.test_id}", " k samples") as step:
        fed = [0]

        def observe(_est: Any, _t: float, stream: int, _value: float) -> None:
            if stream < 0:  # a tick between samples, not a sample
                return
            fed[0] += 1
            if fed[0] % 1000 == 0:
                step("")

        yield observe


def _skipped(counters: Any) -> dict[str, int]:
    """The estimator's skipped samples by reason (words), those with any (`Counters.skipped`:
    a resync or a start over is not a skip)."""
    return {name.replace("_", " "): n for name, n in counters.skipped().items() if n}


def _why_none(record: Any, estimator: Any) -> str:
    """Why a run made no estimate: what the estimator's screen took and skipped, or, where
    nothing reached it, the record's usable samples by channel (those it is fed: not the CG
    speed)."""
    skipped = _skipped(estimator.counters)
    if estimator.samples or skipped:
        return (f"it took {estimator.samples} samples and skipped "
                + (", ".join(f"{why} {n}" for why, n in skipped.items()) or "none"))
    have = [f"{name.replace('_', ' ')} {int(ch.usable.sum())} of {ch.t_s.size}"
            for name, ch in record.channels().items() if name != "speed"]
    return (f"no usable sample ({'; '.join(have) or 'no channel'} usable; 'rollover "
            "inspect' says why the others are flagged)")


def _print_summary(record: Any, estimates: Any, estimator: Any, elapsed: float) -> None:
    """The phase changes, the samples skipped and the last prediction against the measured."""
    from fit.model import Phase
    from fit.model.units import m_to_ft, rad_to_rolls
    from rollover_ros.estimate_msg import phase_line

    span = estimates[-1].t_s - estimates[0].t_s
    t0 = estimates[0].trip_s if estimates[0].trip_s is not None else estimates[0].t_s
    print(f"{record.test_id}: {len(estimates)} estimates over {span:.2f} s of data in "
          f"{elapsed:.2f} s ({span / max(elapsed, 1e-9):.1f} × real time)"
          + ("  [SYNTHETIC data]" if record.synthetic else ""))
    last_phase = None
    for est in estimates:
        if est.phase != last_phase:
            ref = est.trip_s if est.trip_s is not None else t0
            print("  " + phase_line(est.t_s - ref, est.phase, est.df_m, est.df_sd_m,
                                    est.thetaf_rad, est.thetaf_sd_rad)
                  + (f"  (P {est.phase_probability[est.phase]:.2f})"
                     if est.phase != Phase.PRE_TRIP else "")
                  + (f"  still since {est.tf_s - ref:+.2f} ± {est.tf_sd_s:.2f} s"
                     if est.phase == Phase.REST else ""))
            last_phase = est.phase
    final = estimates[-1]
    if final.phase not in (Phase.REST, Phase.PRE_TRIP):
        ref = final.trip_s if final.trip_s is not None else t0
        print(f"  {Phase(final.phase).name.lower()} at the data's end ({final.t_s - ref:+.3f} "
              "s): rest was not declared")
    if estimator.counters.total():
        print("  skipped samples: " + ", ".join(
            f"{why} {n}" + (" (taken as bounds: the roll rate beyond the range)"
                            if why == "clipped" else "")
            for why, n in _skipped(estimator.counters).items()))
    if estimator.counters.restart:
        print(f"  started over {estimator.counters.restart} time(s): the stamps went back "
              "and stayed back")
    if record.rest_distance_m is not None and record.total_roll_rad is not None:
        print(f"  measured: df {m_to_ft(record.rest_distance_m):.1f} ft, θf "
              f"{rad_to_rolls(record.total_roll_rad):.2f} rolls; last prediction "
              f"{m_to_ft(final.df_m):.1f} ± {m_to_ft(final.df_sd_m):.1f} ft, "
              f"{rad_to_rolls(final.thetaf_rad):.2f} ± {rad_to_rolls(final.thetaf_sd_rad):.2f}"
              " rolls")


def _json(record: Any, estimates: Any, estimator: Any, elapsed: float, shape: str) -> str:
    """The run as strict JSON (SI): the rolling shape's prior ``shape``, every phase change
    with its prediction and probability, the last prediction, the measured values, the
    samples skipped."""
    from fit.model import Phase
    from fit.present.json_out import dumps, rollover_version

    changes, last_phase = [], None
    for est in estimates:
        if est.phase != last_phase:
            changes.append({"t_s": est.t_s, "phase": Phase(est.phase).name.lower(),
                            "probability": float(est.phase_probability[est.phase]),
                            "df_m": est.df_m, "df_sd_m": est.df_sd_m,
                            "thetaf_rad": est.thetaf_rad, "thetaf_sd_rad": est.thetaf_sd_rad})
            last_phase = est.phase
    final = estimates[-1]
    return dumps({
        "rollover_version": rollover_version(), "test_id": record.test_id,
        "synthetic": record.synthetic, "estimates": len(estimates),
        "data_span_s": estimates[-1].t_s - estimates[0].t_s, "compute_s": elapsed,
        "rolling_shape": shape,
        "phase_changes": changes,
        "last": {"t_s": final.t_s, "df_m": final.df_m, "df_sd_m": final.df_sd_m,
                 "thetaf_rad": final.thetaf_rad, "thetaf_sd_rad": final.thetaf_sd_rad,
                 "tf_s": final.tf_s, "tf_sd_s": final.tf_sd_s},
        "measured": {"df_m": record.rest_distance_m, "thetaf_rad": record.total_roll_rad},
        "skipped": estimator.counters.skipped(), "started_over": estimator.counters.restart})
