"""``rollover ingest`` and ``rollover inspect``: instrument data into one test record."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rollover_ros.commands.arg_types import finite_float, output_file
from rollover_ros.commands.log import log

if TYPE_CHECKING:  # imported where used: `rollover --help` stays fast
    from ingest.readers import IngestOptions
    from ingest.record import TestRecord

FORMATS = """\
Inputs (any number; each channel from one of them):
  folder with test.yaml + CSVs   video analysis / spreadsheet export (see README: schema);
                                 test.yaml alone: the test (vehicle, surface, events)
                                 for the other inputs; its CAN logs, NMEA logs and bags
                                 are read when given as inputs too (a warning names those
                                 not given)
  folder with *.mme              ISO-MME data set (vehicle roll-rate channel ..VEHC......AVX.)
  .log .asc .blf .trc (.gz)      CAN log (candump, Vector ASC/BLF, PEAK TRC) + --dbc/--map
  .mf4                           ASAM MDF4: CAN bus log + --dbc/--map, or decoded signals +
                                 --map with channel: entries
  .mcap .db3 .bag, bag folder    ROS bag: sensor_msgs/Imu, can_msgs/Frame, NavSatFix,
                                 TwistStamped (topics found by type, or --*-topic)
  .log .nmea .txt with NMEA      GPS speed (RMC, VTG, GGA), used before trip only
  .mcap from rollover ingest     a test record
Shipped DBCs: --dbc rr3k (the project's high-range roll-rate sensor, 0.1 deg/s, +-3276.7
deg/s) and --dbc oxts (OxTS RT default layout; AngRateX clips at +-327.67 deg/s).
Samples that are clipped, stuck, garbage, without GPS fix or after trip (GPS) are flagged,
reported, and left out of fits; units are SI inside (rad/s, rad, m, m/s).
"""


def add_input_options(p: argparse.ArgumentParser) -> None:
    """The inputs and the options of reading them (shared by ingest, inspect and fit)."""
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="input files or folders")
    p.add_argument("--dbc", help="DBC for CAN inputs: a file, or rr3k / oxts (shipped)")
    p.add_argument("--map", dest="signal_map", metavar="FILE",
                   help="signal map (YAML: which message/signal is which channel, sign); "
                        "default: the shipped map of a shipped DBC")
    p.add_argument("--imu-topic", help="bag topic of sensor_msgs/msg/Imu (roll rate)")
    p.add_argument("--can-topic", help="bag topic of can_msgs/msg/Frame")
    p.add_argument("--fix-topic", help="bag topic of sensor_msgs/msg/NavSatFix")
    p.add_argument("--twist-topic", help="bag topic of geometry_msgs/msg/TwistStamped (GPS)")
    p.add_argument("--roll-rate-topic",
                   help="where a bag has both Imu and CAN frames: the topic the roll rate "
                        "comes from")
    p.add_argument("--test-id", help="test id where no input gives one")
    p.add_argument("--trip-time", type=finite_float, metavar="S",
                   help="roll initiation time on the inputs' clock, s (else given by "
                        "test.yaml or detected: roll angle reaching 45 deg)")
    p.add_argument("--roll-direction", choices=("right", "left"),
                   help="the side the vehicle rolled onto (default: from the data)")


def ingest_options(args: argparse.Namespace) -> IngestOptions:
    """The reading options given on the command line."""
    from ingest.bag_topics import BagTopics
    from ingest.readers import IngestOptions

    return IngestOptions(
        dbc=args.dbc, signal_map=args.signal_map,
        topics=BagTopics(imu=args.imu_topic, can=args.can_topic, navsatfix=args.fix_topic,
                         twist=args.twist_topic, roll_rate=args.roll_rate_topic),
        test_id=args.test_id, trip_time_s=args.trip_time,
        roll_direction={"right": 1, "left": -1}.get(args.roll_direction or ""),
    )


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``ingest`` and ``inspect``."""
    p = sub.add_parser("ingest", help="turn instrument data into one test record (MCAP)",
                       description="Read instrument data and write one test record: a rosbag2 "
                                   "MCAP file (standard messages; metadata in its custom "
                                   "data) that Foxglove and rosbags open.\n\n" + FORMATS,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p)
    p.add_argument("-o", "--output", required=True, metavar="RECORD.mcap", type=output_file,
                   help="the record to write (written whole or not at all)")
    p.add_argument("--json", action="store_true",
                   help="print the record's summary as JSON (as 'inspect --json' does)")
    p.set_defaults(run=run_ingest)
    q = sub.add_parser("inspect", help="show what a record or raw input holds",
                       description="Print what a test record or raw inputs hold: channels, "
                                   "rates, duration, flagged samples with their time ranges, "
                                   "events, measured totals, warnings. A CAN log given "
                                   "without --dbc or --map: its frames per identifier "
                                   "(11/29-bit, count, rate, DLCs, CAN FD, time span).\n\n"
                                   + FORMATS,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(q)
    q.add_argument("--json", action="store_true",
                   help="print the same as JSON (strict: no NaN; null where not known)")
    q.set_defaults(run=run_inspect)


def read_and_warn(args: argparse.Namespace) -> TestRecord:
    """The record of the command line's inputs, its warnings logged: a command that prints
    its results and not the record (fit, estimate) would otherwise not say them.

    Raises:
        IngestError: bad input.
    """
    from ingest.readers import read_inputs

    record = read_inputs(args.inputs, ingest_options(args))
    for warning in record.warnings:
        log.warning(warning)
    return record


def run_ingest(args: argparse.Namespace) -> int:
    """Read the inputs, write the record, print its summary. Raises IngestError."""
    from ingest.errors import IngestError
    from ingest.inspect import describe_record
    from ingest.mcap_record import write_record
    from ingest.readers import read_inputs

    if not args.output.lower().endswith(".mcap"):
        raise IngestError(f"{args.output}: the record is an MCAP file; name it *.mcap")
    record = read_inputs(args.inputs, ingest_options(args))
    write_record(record, args.output)
    if args.json:
        from fit.present.json_out import dumps, rollover_version

        print(dumps({"rollover_version": rollover_version(), "output": args.output,
                     "record": record_summary(record)}, indent=1))
    else:
        print(describe_record(record))
    log.info(f"wrote {args.output}")
    return 0


def run_inspect(args: argparse.Namespace) -> int:
    """Print what the inputs hold (``--json``: as JSON). CAN logs given without a DBC or map
    are described by their frames. Raises IngestError."""

    from ingest.can_stats import describe_frames, frame_stats
    from ingest.inspect import describe_record
    from ingest.readers import kind_of, read_inputs

    options = ingest_options(args)
    frames_only = options.dbc is None and options.signal_map is None
    logs = [p for p in args.inputs if frames_only and kind_of(Path(p)) == "can"]
    rest = [p for p in args.inputs if p not in logs]
    stats = [frame_stats(p) for p in logs]
    record = read_inputs(rest, options) if rest else None
    if args.json:
        from fit.present.json_out import dumps, rollover_version

        out: dict[str, Any] = {"rollover_version": rollover_version(),
                               "can_logs": [s.as_json() for s in stats]}
        if record is not None:
            out["record"] = record_summary(record)
        print(dumps(out, indent=1))
        return 0
    for s in stats:
        print(describe_frames(s))
    if record is not None:
        print(describe_record(record))
    return 0


def record_summary(record: TestRecord) -> dict[str, Any]:
    """A record's metadata, channels and totals as JSON-ready values (SI; null where not
    known: `fit.present.json_out.strict`)."""
    from fit.present.json_out import strict
    from ingest.record import SampleFlag

    ri = record.roll_initiation
    out: dict[str, Any] = strict({
        "test_id": record.test_id, "synthetic": record.synthetic, "source": record.source,
        "surface": record.surface,
        "vehicle": None if record.vehicle is None else {
            "name": record.vehicle.name, "r_m": record.vehicle.r_m, "k_m": record.vehicle.k_m},
        "roll_direction": record.roll_direction,
        "clock_origin_ns": record.clock_origin_ns,
        "roll_initiation": None if ri is None else {
            "t_s": ri.t_s, "speed_m_s": ri.speed_m_s,
            "roll_rate_rad_s": ri.roll_rate_rad_s, "roll_angle_rad": ri.roll_angle_rad,
            "source": ri.source},
        "first_contact_s": record.first_contact_s,
        "rest_distance_m": record.rest_distance_m,
        "total_roll_rad": record.total_roll_rad,
        "channels": {name: {
            "unit": ch.unit, "samples": int(ch.t_s.size), "usable": int(ch.usable.sum()),
            "rate_hz": ch.rate_hz, "first_s": float(ch.t_s[0]),
            "last_s": float(ch.t_s[-1]), "source": ch.source,
            "flagged": {str(flag.name).lower(): ch.count(flag) for flag in SampleFlag
                        if ch.count(flag)}}
            for name, ch in record.channels().items()},
        "warnings": list(record.warnings),
    })
    return out
