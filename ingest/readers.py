"""Reading inputs into a test record: pick the reader for each input, merge, assemble.

Inputs and their readers (by suffix, or by content where a suffix is ambiguous):

=====================================  ===================================================
input                                  reader
=====================================  ===================================================
folder with ``test.yaml``              `ingest.video` (video analysis / spreadsheet CSVs)
folder with ``*.mme`` (or ``.mme``)    `ingest.isomme` (ISO-MME)
``.mcap`` written by rollover ingest   `ingest.mcap_record` (a test record)
``.mcap``, ``.db3``, ``.bag``, folder  `ingest.bag` (rosbag2 MCAP or sqlite3, ROS 1)
with ``metadata.yaml``
``.asc``, ``.blf``, ``.trc``           `ingest.can_log` (CAN, decoded with the DBC)
``.log``                               candump CAN log, or NMEA if its lines are sentences
``.nmea``, ``.txt``                    `ingest.nmea` (GPS speed)
=====================================  ===================================================
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml
from mcap.writer import MCAP0_MAGIC

from ingest.bag import BAG_SUFFIXES, read_bag, unclosed_bag
from ingest.bag_topics import BagTopics
from ingest.can_frames import CAN_LOG_SUFFIXES, GZIP_SUFFIXES, is_blf
from ingest.can_log import read_can_part
from ingest.clock import common_origin, given_time_s, rebased
from ingest.errors import IngestError, UnknownFormatError, reading
from ingest.events import EventOptions, detect_trip, ends_rolling, integrated_angle
from ingest.isomme import is_isomme, read_isomme
from ingest.mcap_record import is_record, read_record
from ingest.mdf import MdfMap, is_mdf_map, load_mdf_map, read_mdf
from ingest.nmea import looks_like_nmea, read_nmea
from ingest.part import Part, merge
from ingest.quality import QualityOptions
from ingest.record import Channel, RollInitiation, SampleFlag, TestRecord, with_roll_sign
from ingest.signal_map import SignalMap, load_signal_map
from ingest.video import CSV_FILES, can_maps, is_video_folder, read_video_folder


@dataclass(frozen=True)
class IngestOptions:
    """Everything the readers may need besides the inputs.

    Attributes:
        dbc, signal_map: the DBC (path, or rr3k / oxts) and signal map for CAN inputs.
        topics: bag topics to read where a type has several.
        quality, events: thresholds.
        test_id: the test's id where no input gives it (default: the first input's name).
        trip_time_s: roll initiation time, overriding detection: on the record's clock (s
            from its origin), or past `ingest.clock.ABSOLUTE_CLOCK_S` on the inputs' absolute
            clock.
        roll_direction: +1 right side down, −1 left side down; None: from the data.
    """

    dbc: str | None = None
    signal_map: str | None = None
    topics: BagTopics = field(default_factory=BagTopics)
    quality: QualityOptions = field(default_factory=QualityOptions)
    events: EventOptions = field(default_factory=EventOptions)
    test_id: str | None = None
    trip_time_s: float | None = None
    roll_direction: int | None = None


MAGIC = {"mcap": MCAP0_MAGIC, "sqlite": b"SQLite format 3\x00", "rosbag1": b"#ROSBAG V2.0",
         "mdf": b"MDF     "}
"""The first bytes of the binary formats recognised by content (a BLF's: `is_blf`)."""


def _starts(path: Path, magic: bytes) -> bool:
    if not path.is_file():
        return False
    try:
        with path.open("rb") as fh:
            return fh.read(len(magic)) == magic
    except OSError:
        return False


@dataclass(frozen=True)
class Context:
    """What a reader may need besides the input: the options and the maps."""

    options: IngestOptions
    signal_map: SignalMap | None
    mdf_map: MdfMap | None


def _can(path: Path, ctx: Context) -> Part:
    if ctx.signal_map is None:
        raise IngestError(f"{path}: a CAN log needs a DBC (--dbc FILE, or rr3k / oxts for the "
                          "shipped ones) or a signal map (--map FILE)")
    return read_can_part(path, ctx.signal_map, ctx.options.quality)


@dataclass(frozen=True)
class Format:
    """One input format: its kind, what it is in words, how it is recognised by content and
    by name, and its reader (one signature for every format)."""

    kind: str
    what: str
    by_content: Callable[[Path], bool]
    suffixes: tuple[str, ...]
    read: Callable[[Path, Context], Part]


FORMATS: tuple[Format, ...] = (
    Format("video", "a video-analysis folder", is_video_folder, (),
           lambda p, c: read_video_folder(p)),
    Format("isomme", "an ISO-MME data set", is_isomme, (".mme",),
           lambda p, c: read_isomme(p, c.options.quality)),
    Format("record", "a test record",
           lambda p: _starts(p, MAGIC["mcap"]) and is_record(p), (),
           lambda p, c: record_part(read_record(p), str(p))),
    Format("bag", "a ROS bag",
           lambda p: (p.is_dir() and (p / "metadata.yaml").is_file())
           or _starts(p, MAGIC["mcap"]) or _starts(p, MAGIC["sqlite"])
           or _starts(p, MAGIC["rosbag1"]), BAG_SUFFIXES,
           lambda p, c: read_bag(p, c.options.topics, c.signal_map, c.options.quality)),
    Format("mdf", "an MDF4 file", lambda p: _starts(p, MAGIC["mdf"]), (".mf4",),
           lambda p, c: read_mdf(p, c.signal_map, c.mdf_map, c.options.quality)),
    Format("nmea", "an NMEA log",
           lambda p: p.is_file() and p.suffix.lower() in (".log", ".txt", ".nmea")
           and looks_like_nmea(p), (".nmea",), lambda p, c: read_nmea(p)),
    Format("can", "a CAN log", is_blf,
           CAN_LOG_SUFFIXES + GZIP_SUFFIXES, _can),
)
"""The formats read, in the order they are tried: by content first (folder layout, magic
bytes, NMEA sentences), then by name."""
_BY_KIND = {f.kind: f for f in FORMATS}
KIND_NAMES = {f.kind: f.what for f in FORMATS}


def kind_of(path: Path) -> str:
    """Which format an input is (`FORMATS`): recognised by content, else by its name.

    Raises:
        IngestError: the input does not exist; `UnknownFormatError`: of no format read.
    """
    if not path.exists():
        raise IngestError(f"{path}: no such file or folder")
    with reading(path, "an input"):
        for f in FORMATS:
            if f.by_content(path):
                return f.kind
    if path.is_dir():
        if (unclosed := unclosed_bag(path)) is not None:
            raise unclosed
        raise UnknownFormatError(f"{path}: a folder, but not a video-analysis export "
                                 "(test.yaml), an ISO-MME data set (*.mme) or a rosbag2 bag "
                                 "(metadata.yaml)")
    name = path.name.lower()
    for f in FORMATS:
        if any(name.endswith(s) for s in f.suffixes):
            return f.kind
    raise UnknownFormatError(f"{path}: unknown kind of input (suffix {path.suffix.lower()!r}); "
                             "see 'rollover ingest --help' for the formats read")


def read_part(path: str | Path, options: IngestOptions, signal_map: SignalMap | None,
              kind: str | None = None, mdf_map: MdfMap | None = None) -> Part:
    """One input's contribution, by its format's reader (``kind`` from `kind_of` if not
    given).

    Raises:
        IngestError: bad input, naming the input (`CorruptInputError` for whatever the
            libraries raise while reading it).
    """
    path = Path(path)
    fmt = _BY_KIND[kind or kind_of(path)]
    with reading(path, fmt.what):
        return rebased(fmt.read(path, Context(options, signal_map, mdf_map)))


def record_part(record: TestRecord, source: str) -> Part:
    """A record read back, as a contribution (its channels in REP 103 sign again)."""
    channels = with_roll_sign(record.channels(), record.roll_direction)
    return Part(source=f"{source} (record of {record.source})", channels=channels,
                test_id=record.test_id,
                vehicle=record.vehicle, surface=record.surface, synthetic=record.synthetic,
                provenance=record.provenance, roll_initiation=record.roll_initiation,
                first_contact_s=record.first_contact_s, rest_distance_m=record.rest_distance_m,
                total_roll_rad=record.total_roll_rad, warnings=record.warnings,
                clock_origin_ns=record.clock_origin_ns)


def load_maps(options: IngestOptions) -> tuple[SignalMap | None, MdfMap | None]:
    """The DBC signal map and the MDF channel map the options name (``--map`` is one or the
    other: ``message``/``signal`` entries, or ``channel`` entries).

    Raises:
        IngestError: as `load_signal_map` and `load_mdf_map`.
    """
    if options.signal_map is not None and Path(options.signal_map).is_file():
        with reading(options.signal_map, "a signal map"):
            spec = yaml.safe_load(Path(options.signal_map).read_text(encoding="utf-8"))
        if is_mdf_map(spec):
            mdf_map = load_mdf_map(options.signal_map, spec)
            return (load_signal_map(None, options.dbc) if options.dbc else None), mdf_map
        return load_signal_map(options.signal_map, options.dbc, spec), None
    if options.dbc is not None or options.signal_map is not None:
        return load_signal_map(options.signal_map, options.dbc), None
    return None, None


def read_inputs(inputs: Sequence[str | Path], options: IngestOptions = IngestOptions()
                ) -> TestRecord:
    """Read every input and assemble one test record.

    Raises:
        IngestError: bad input (names the file, topic or frame), or inputs that disagree.
    """
    paths = [Path(p) for p in inputs]
    if not paths:
        raise IngestError("no input given")
    kinds = [kind_of(p) for p in paths]
    if options.dbc is None and options.signal_map is None:
        options = _folder_maps(paths, kinds, options)
    signal_map, mdf_map = load_maps(options)
    part = merge(common_origin([read_part(p, options, signal_map, k, mdf_map)
                                for p, k in zip(paths, kinds, strict=True)]))
    record = assemble(part, options, default_id=paths[0].stem)
    unread = [f"{folder}: not read: {', '.join(names)} (a folder gives its test.yaml and "
              "CSVs; give the other files as inputs too)"
              for folder, k in zip(paths, kinds, strict=True) if k == "video"
              and (names := unread_in_folder(folder, paths))]
    return replace(record, warnings=(*record.warnings, *unread)) if unread else record


def _folder_maps(paths: Sequence[Path], kinds: Sequence[str], options: IngestOptions
                 ) -> IngestOptions:
    """``options`` with the DBC and signal map that the inputs' test.yaml name (`can_maps`),
    where one does. Raises IngestError: two that name different ones."""
    named = {(p, m) for path, k in zip(paths, kinds, strict=True) if k == "video"
             for p, m in [can_maps(path)] if p is not None or m is not None}
    if len(named) > 1:
        raise IngestError("the inputs' test.yaml name different DBCs or signal maps ("
                          + "; ".join(f"dbc {d}, map {m}" for d, m in sorted(named, key=str))
                          + "): give --dbc or --map")
    if not named:
        return options
    dbc, signal_map = next(iter(named))
    return replace(options, dbc=dbc, signal_map=signal_map)


def unread_in_folder(folder: Path, inputs: Sequence[Path]) -> list[str]:
    """The files and folders in a video-analysis ``folder`` that another reader would take
    (a CAN log, an NMEA log, a bag) but that are not among the ``inputs``: the folder's own
    reader takes its test.yaml and CSVs only."""
    given = {p.resolve() for p in inputs}
    names = []
    for child in sorted(folder.iterdir()):
        if child.name == "test.yaml" or child.name in CSV_FILES or child.resolve() in given:
            continue
        try:
            kind = kind_of(child)
        except IngestError:
            continue
        if kind != "video":
            names.append(child.name)
    return names


def _roll_direction(part: Part, given: int | None) -> tuple[int, str]:
    if given is not None:
        if given not in (1, -1):
            raise IngestError(f"roll direction must be +1 or -1, got {given}")
        return given, "given"
    rate = part.channels.get("roll_rate")
    if rate is not None and rate.usable.sum() > 1:
        good = rate.usable
        area = float(np.trapezoid(rate.values[good], rate.t_s[good]))
        if area != 0:
            return (1 if area > 0 else -1), "sign of the integrated roll rate"
    angle = part.channels.get("roll_angle")
    if angle is not None and angle.usable.sum() > 1:
        v = angle.values[angle.usable]
        if v[-1] != v[0]:
            return (1 if v[-1] > v[0] else -1), "sign of the roll angle change"
    return 1, "no rotation data: right side down assumed"


def _airborne_rate(rate: Channel | None, t0: float, t1: float | None) -> float | None:
    """The roll rate at roll initiation: the mean of the usable samples of the airborne phase
    [t0, t1] where it lasts 20 ms or more (the roll rate is constant while airborne), else
    the value at t0."""
    if rate is None:
        return None
    if t1 is not None and t1 - t0 >= 0.02:
        span = rate.usable & (rate.t_s >= t0) & (rate.t_s <= t1)
        if span.sum() >= 3:
            return float(np.mean(rate.values[span]))
    return _at(rate, t0)


def _at(ch: Channel | None, t: float) -> float | None:
    """A channel's usable value at t by linear interpolation (None outside its data)."""
    if ch is None or ch.usable.sum() < 2:
        return None
    good = ch.usable
    if not (ch.t_s[good][0] <= t <= ch.t_s[good][-1]):
        return None
    return float(np.interp(t, ch.t_s[good], ch.values[good]))


def assemble(part: Part, options: IngestOptions = IngestOptions(),
             default_id: str = "test") -> TestRecord:
    """Make the record: roll direction, roll initiation (given or detected) and its state,
    GPS after trip flagged, measured totals where the data give them.

    Raises:
        IngestError: an invalid roll direction.
    """
    direction, direction_src = _roll_direction(part, options.roll_direction)
    channels = with_roll_sign(part.channels, direction)
    provenance = dict(part.provenance)
    provenance["roll_direction"] = direction_src
    warnings = list(part.warnings)
    record = TestRecord(test_id=part.test_id or options.test_id or default_id,
                        vehicle=part.vehicle, surface=part.surface, source=part.source,
                        synthetic=bool(part.synthetic), roll_direction=direction,
                        first_contact_s=part.first_contact_s,
                        clock_origin_ns=part.clock_origin_ns).with_channels(channels)

    ri = part.roll_initiation
    if options.trip_time_s is not None:
        ri = RollInitiation(t_s=given_time_s(options.trip_time_s, part.clock_origin_ns),
                            source="given (--trip-time)")
    if ri is None and (found := detect_trip(record, options.events)):
        ri = RollInitiation(t_s=found[0], source=found[1])
    if ri is not None:
        angle = ri.roll_angle_rad
        if angle is None:
            angle = _at(record.roll_angle, ri.t_s)
        if angle is None and record.roll_rate is not None:
            theta_int = integrated_angle(record.roll_rate, ri.t_s + 0.01)
            if theta_int is not None:
                angle = float(np.interp(ri.t_s, record.roll_rate.t_s[:theta_int.size],
                                        theta_int))
        speed = ri.speed_m_s
        gps = channels.get("gps_speed")
        if speed is None and gps is not None:
            before = gps.usable & (gps.t_s < ri.t_s) & (gps.t_s >= ri.t_s - 0.5)
            if before.any():
                speed = float(np.mean(gps.values[before]))
        if speed is None:
            speed = _at(record.speed, ri.t_s)
        rate = ri.roll_rate_rad_s
        if rate is None:
            rate = _airborne_rate(record.roll_rate, ri.t_s, part.first_contact_s)
        ri = RollInitiation(t_s=ri.t_s, speed_m_s=speed, roll_rate_rad_s=rate,
                            roll_angle_rad=angle, source=ri.source)
        if gps is not None:
            after = gps.t_s >= ri.t_s
            if after.any():
                channels["gps_speed"] = gps.with_flags(after, SampleFlag.AFTER_TRIP)
    else:
        warnings.append("roll initiation neither given nor detected (no roll angle or "
                        "usable roll rate reaches the trip angle): give it with --trip-time")

    rest = part.rest_distance_m
    if rest is None and record.distance is not None and record.distance.usable.any():
        rest = float(record.distance.values[record.distance.usable][-1])
        provenance["rest_distance"] = "last usable position"
    total = part.total_roll_rad
    if total is None and record.roll_angle is not None and record.roll_angle.usable.any():
        total = float(record.roll_angle.values[record.roll_angle.usable][-1])
        provenance["total_roll"] = "last usable roll angle"
    if total is None and record.roll_rate is not None:
        theta = integrated_angle(record.roll_rate)
        if theta is not None:
            total = float(theta[-1])
            provenance["total_roll"] = "roll rate integrated from the first sample"
        else:
            warnings.append("total roll angle not known: the roll rate has unusable samples "
                            "and no roll angle is given")
    taken = [what for what, given, value in (("total roll angle", part.total_roll_rad, total),
                                             ("rest distance", part.rest_distance_m, rest))
             if given is None and value is not None]
    if taken and ends_rolling(record.roll_rate, options.events):
        ev = options.events
        warnings.append(f"the data end before rest (the roll rate does not stay under "
                        f"{np.degrees(ev.rest_rate_rad_s):.0f} deg/s for {ev.rest_hold_s:g} s "
                        f"after its peak): the {' and the '.join(taken)} from the last data "
                        + ("are what was reached by then, not the final values" if len(taken) > 1
                           else "is what was reached by then, not the final value"))
    return replace(record, roll_initiation=ri, rest_distance_m=rest, total_roll_rad=total,
                   provenance=provenance, warnings=tuple(warnings)).with_channels(channels)
