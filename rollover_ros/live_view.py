"""A live view in Foxglove without ROS: the estimator's run served on a Foxglove WebSocket.

`LiveView` starts a foxglove-sdk WebSocket server on 127.0.0.1 (loopback only) and logs JSON
messages on these channels, stamped with the record's clock (ns):

- ``/roll_rate``: ``t_s``, ``roll_rate_deg_s`` (each sample fed, roll direction +);
- ``/roll_angle``: ``t_s``, ``roll_angle_deg`` (each measured angle fed);
- ``/rollover/estimate``: every estimate — ``phase`` (name), ``phase_index`` (0 pre-trip …
  4 rest), ``phase_probability`` (by name), ``df_ft``, ``df_sd_ft``, ``thetaf_rolls``,
  ``thetaf_sd_rolls``, ``tf_s``, their ``±`` bounds (``df_lo_ft``/``df_hi_ft``,
  ``thetaf_lo_rolls``/``thetaf_hi_rolls``), the filtered roll rate and angle; null where
  there is no prediction yet;
- ``/rollover/events``: roll initiation, first contact, peak roll rate as each is found
  (``event``, ``t_s``);
- ``/diagnostics``: once a second, the samples skipped by reason.

`paced` turns `ingest.replay.run_record`'s observer into a player: it sleeps so that the
record's time runs at ``rate`` × the wall clock. The layout in ``docs/foxglove_layout.json``
plots these channels.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from fit.model import Phase
from fit.model.units import m_to_ft, rad_to_deg, rad_to_rolls
from fit.online import Estimate, OnlineEstimator
from fit.present.json_out import strict
from ingest.errors import IngestError
from ingest.replay import STREAMS

if TYPE_CHECKING:
    from ingest.record import TestRecord

HOST = "127.0.0.1"
PHASES = [p.name.lower() for p in Phase]
ROLL_RATE, ROLL_ANGLE = STREAMS.index("roll_rate"), STREAMS.index("roll_angle")
SETTLE_S = 0.3
"""After a client's first subscription, how long its others have to arrive, s."""
LINGER_S = 1.0
"""After the last message, how long the server stays up for it to reach the clients, s."""
BACKLOG_MESSAGES = 65536
"""The messages the server holds for a client that reads more slowly than they come (about a
minute of a 1 kHz roll rate with its estimates); past that the oldest are dropped
(foxglove-sdk's ``message_backlog_size``; its default, 1024, is about one second of it)."""


def _schema(**props: str) -> dict[str, Any]:
    return {"type": "object", "properties": {k: {"type": v} for k, v in props.items()}}


def estimate_json(est: Estimate) -> dict[str, Any]:
    """One estimate as the /rollover/estimate JSON message (paper units and SI; null where
    unknown: `fit.present.json_out.strict`)."""
    df, dsd = m_to_ft(est.df_m), m_to_ft(est.df_sd_m)
    th, tsd = rad_to_rolls(est.thetaf_rad), rad_to_rolls(est.thetaf_sd_rad)
    out: dict[str, Any] = strict({
        "t_s": est.t_s, "phase": PHASES[int(est.phase)], "phase_index": int(est.phase),
        "phase_probability": dict(zip(PHASES, map(float, est.phase_probability),
                                      strict=True)),
        "df_ft": df, "df_sd_ft": dsd, "df_lo_ft": df - dsd,
        "df_hi_ft": df + dsd, "thetaf_rolls": th, "thetaf_sd_rolls": tsd,
        "thetaf_lo_rolls": th - tsd, "thetaf_hi_rolls": th + tsd,
        "tf_s": est.tf_s, "tf_sd_s": est.tf_sd_s,
        "roll_rate_deg_s": rad_to_deg(est.roll_rate_rad_s),
        "roll_angle_rolls": rad_to_rolls(est.roll_angle_rad),
        "df_m": est.df_m, "thetaf_rad": est.thetaf_rad,
    })
    return out


class LiveView:
    """The Foxglove WebSocket server and its channels.

    Raises:
        IngestError: the port cannot be served (taken, or not to be bound).
    """

    def __init__(self, port: int, offset_ns: int, name: str = "rollover") -> None:
        import foxglove
        from foxglove.websocket import ServerListener

        subscribed = self.subscribed = threading.Event()

        class _Listener(ServerListener):
            def on_subscribe(self, client: Any, channel: Any) -> None:
                subscribed.set()

        try:
            self._server = foxglove.start_server(name=name, host=HOST, port=port,
                                                 server_listener=_Listener(),
                                                 message_backlog_size=BACKLOG_MESSAGES)
        except Exception as exc:  # foxglove-sdk's FoxgloveError: the port is taken
            raise IngestError(f"cannot serve Foxglove on {HOST}:{port}: {exc}") from None
        self.port: int = int(self._server.port)
        self._offset_ns = offset_ns

        def channel(topic: str, schema: dict[str, Any]) -> Any:
            return foxglove.Channel(topic, schema=schema, message_encoding="json")

        self._rate = channel("/roll_rate", _schema(t_s="number", roll_rate_deg_s="number"))
        self._angle = channel("/roll_angle", _schema(t_s="number", roll_angle_deg="number"))
        self._estimate = channel("/rollover/estimate", _schema(
            t_s="number", phase="string", phase_index="integer", df_ft="number",
            df_sd_ft="number", thetaf_rolls="number", thetaf_sd_rolls="number",
            tf_s="number"))
        self._events = channel("/rollover/events", _schema(event="string", t_s="number"))
        self._diag = channel("/diagnostics", _schema(t_s="number", skipped="object"))
        self._sent = 0
        self._events_seen: set[str] = set()
        self._next_diag_s = -math.inf

    @property
    def url(self) -> str:
        """The server's address, for Foxglove's "Open connection"."""
        return f"ws://{HOST}:{self.port}"

    def wait_for_client(self, timeout_s: float) -> bool:
        """Wait until a client subscribes to a channel (or ``timeout_s``); True if one did.
        A client subscribes to its channels one after another: the others get a moment."""
        if not self.subscribed.wait(timeout_s):
            return False
        time.sleep(SETTLE_S)
        return True

    def _log(self, channel: Any, msg: dict[str, Any], t_s: float) -> None:
        channel.log(msg, log_time=max(round(t_s * 1e9) + self._offset_ns, 0))

    def observe(self, est: OnlineEstimator, t_s: float, stream: int, value: float) -> None:
        """An observer for `ingest.replay.run_record`: log the sample and what is new (the
        estimator keeps its estimates)."""
        estimates = est.estimates
        self.observe_pushed(est, t_s, stream, value, estimates[self._sent:])
        self._sent = len(estimates)

    def observe_pushed(self, est: OnlineEstimator, t_s: float, stream: int, value: float,
                       new: Sequence[Estimate]) -> None:
        """Log a sample and the estimates ``new`` that pushing it completed (the node's
        estimator keeps none), then once a second the samples skipped."""
        if stream == ROLL_RATE:
            self._log(self._rate, {"t_s": t_s, "roll_rate_deg_s": rad_to_deg(value)}, t_s)
        elif stream == ROLL_ANGLE:
            self._log(self._angle, {"t_s": t_s, "roll_angle_deg": rad_to_deg(value)}, t_s)
        for e in new:
            self._log(self._estimate, estimate_json(e), e.t_s)
            for name, at in (("roll initiation", e.trip_s), ("first contact",
                             e.first_contact_s), ("peak roll rate", e.peak_s)):
                if at is not None and name not in self._events_seen:
                    self._events_seen.add(name)
                    self._log(self._events, {"event": name, "t_s": at}, e.t_s)
        if t_s >= self._next_diag_s:
            self._next_diag_s = t_s + 1.0
            self._log(self._diag, {"t_s": t_s,
                                   "skipped": dataclasses.asdict(est.counters)}, t_s)

    def stop(self) -> None:
        """Stop the server."""
        self._server.stop()


def paced(observe: Callable[[OnlineEstimator, float, int, float], None],
          rate: float) -> Callable[[OnlineEstimator, float, int, float], None]:
    """``observe`` called at the record's pace: the first call's record time is then, and the
    record's time runs at ``rate`` × the wall clock."""
    start: list[float] = []  # record time and wall time of the first call

    def call(est: OnlineEstimator, t_s: float, stream: int, value: float) -> None:
        if not start:
            start.extend((t_s, time.monotonic()))
        ahead = (t_s - start[0]) / rate - (time.monotonic() - start[1])
        if ahead > 0.005:
            time.sleep(ahead)
        observe(est, t_s, stream, value)

    return call


def serve(record: TestRecord, port: int, rate: float, wait_timeout_s: float
          ) -> tuple[LiveView, Callable[[OnlineEstimator, float, int, float], None]]:
    """Start the server for a record, wait for a client (at most ``wait_timeout_s``), and
    return it with its observer paced at ``rate`` × real time.

    Raises:
        IngestError: the port cannot be served.
    """
    from ingest.mcap_record import clock_offset_ns

    view = LiveView(port, clock_offset_ns(record), name=f"rollover {record.test_id}")
    log = logging.getLogger("rollover")
    log.info(f"serving {record.test_id} to Foxglove at {view.url} (loopback only); waiting "
             f"up to {wait_timeout_s:g} s for a client to subscribe")
    if not view.wait_for_client(wait_timeout_s):
        log.info("note: no client subscribed; playing anyway")
    return view, paced(view.observe, rate)
