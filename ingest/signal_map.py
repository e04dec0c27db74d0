"""Which DBC message and signal is which record channel: the signal map.

A map is a small YAML file (see ``ingest/dbc/*.yaml``)::

    dbc: rollover_rr3k.dbc          # optional: the DBC this map is written for
    roll_rate:                      # a record channel: roll_rate, roll_angle, speed, gps_speed
      message: RollRate             # DBC message name (or frame id, e.g. 0x100)
      signal: RollRate              # DBC signal name
      sign: 1                       # +1 or -1: turns the signal into REP 103 (roll + right down)
      counter: Counter              # optional rolling-counter signal of the same message
      status: Status                # optional status signal; status_ok: values meaning ok
      status_ok: [0]
      unit: deg/s                   # optional: the signal's unit where the DBC gives none

Two DBCs ship with their maps: the project's RR3K sensor and the OxTS RT layout.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from ingest.errors import CorruptInputError, IngestError, MetadataError

if TYPE_CHECKING:  # cantools is imported where a DBC is loaded (0.5 s with python-can)
    from cantools.database.can import Database, Message, Signal

MAPPABLE = ("roll_rate", "roll_angle", "speed", "gps_speed")
"""Record channels a CAN signal can feed."""

BUILTIN_DBCS = {"rr3k": "rollover_rr3k", "oxts": "oxts_rt"}
"""Short names of the shipped DBC + map pairs."""


@dataclass(frozen=True)
class SignalSpec:
    """One mapped channel: the message, the signal and how to read it."""

    channel: str
    message: Message
    signal: Signal
    sign: float = 1.0
    counter: Signal | None = None
    status: Signal | None = None
    status_ok: tuple[int, ...] = (0,)
    unit: str | None = None
    """The map's ``unit:`` for the signal, where given; else the DBC's."""

    @property
    def signal_unit(self) -> str | None:
        """The unit the signal's values are in: the map's, else the DBC's."""
        return self.unit if self.unit is not None else self.signal.unit


@dataclass(frozen=True)
class SignalMap:
    """A DBC and the channels mapped onto its signals."""

    db: Database
    dbc_path: str
    specs: tuple[SignalSpec, ...]

    def for_frame_id(self, frame_id: int) -> list[SignalSpec]:
        """The specs decoded from frames with this identifier."""
        return [s for s in self.specs if s.message.frame_id == frame_id]

    @property
    def frame_ids(self) -> set[int]:
        """Identifiers of every mapped message."""
        return {s.message.frame_id for s in self.specs}


def named_beside(base: Path, name: str) -> str:
    """A DBC or signal map named in a file whose folder is ``base`` (a manifest, a test.yaml):
    a file name (one with a suffix) relative to that folder; a shipped DBC's short name
    (rr3k, oxts) or an absolute path as it is (as `load_dbc` tells the two apart)."""
    if Path(name).suffix and not Path(name).is_absolute():
        return str(base / name)
    return name


def builtin_path(name: str, suffix: str) -> Path:
    """Path of a shipped DBC (``suffix`` ".dbc") or map (".yaml") by short or file name."""
    stem = BUILTIN_DBCS.get(name, name)
    path = Path(str(resources.files("ingest").joinpath("dbc", stem + suffix)))
    if not path.is_file():
        raise IngestError(f"no shipped {suffix} named {name!r}; shipped: "
                          f"{', '.join(BUILTIN_DBCS)}")
    return path


def load_dbc(path_or_name: str | Path) -> tuple[Database, str]:
    """Load a DBC file (or a shipped one by short name: rr3k, oxts).

    Raises:
        IngestError: the file is missing or not a DBC cantools can parse.
    """
    text = str(path_or_name)
    path = Path(text) if Path(text).suffix else builtin_path(text, ".dbc")
    if not path.is_file():
        raise IngestError(f"{path}: no such DBC file")
    import cantools
    from cantools.database.can import Database
    from cantools.database.errors import UnsupportedDatabaseFormatError

    try:
        db = cantools.database.load_file(str(path))
    except (UnsupportedDatabaseFormatError, ValueError, OSError) as exc:
        raise IngestError(f"{path}: not a DBC cantools can read: {exc}") from None
    if not isinstance(db, Database):
        raise IngestError(f"{path}: not a CAN database")
    return db, str(path)


def _message(db: Database, ref: Any, where: str, channel: str) -> Message:
    try:
        if isinstance(ref, int) or (isinstance(ref, str) and ref.lower().startswith("0x")):
            return db.get_message_by_frame_id(int(ref, 16) if isinstance(ref, str) else ref)
        return db.get_message_by_name(str(ref))
    except ValueError:
        raise MetadataError(f"{where}: {channel}.message = {ref!r}: not a frame id (0x followed "
                            "by hexadecimal digits) nor a message name") from None
    except KeyError:
        raise IngestError(f"{where}: the DBC has no message {ref!r}") from None


def map_sign(entry: dict[str, Any], where: str, channel: str) -> float:
    """A map entry's ``sign`` (default 1).

    Raises:
        MetadataError: a sign that is not 1 or -1.
    """
    raw = entry.get("sign", 1)
    try:
        sign = float(raw)
    except (TypeError, ValueError):
        sign = float("nan")
    if sign not in (1.0, -1.0):
        raise MetadataError(f"{where}: {channel}.sign = {raw!r}: must be 1 or -1")
    return sign


def _status_ok(entry: dict[str, Any], where: str, channel: str) -> tuple[int, ...]:
    raw = entry.get("status_ok", [0])
    out = []
    for x in raw if isinstance(raw, list) else [raw]:
        try:
            number = float(x)
        except (TypeError, ValueError):
            number = float("nan")
        if isinstance(x, bool) or not number.is_integer():
            raise MetadataError(f"{where}: {channel}.status_ok = {raw!r}: must be a whole "
                                "number or a list of them")
        out.append(int(number))
    return tuple(out)


def _signal(msg: Message, name: Any, where: str) -> Signal:
    try:
        sig = msg.get_signal_by_name(str(name))
    except KeyError:
        names = ", ".join(s.name for s in msg.signals)
        raise IngestError(f"{where}: message {msg.name} (0x{msg.frame_id:X}) has no signal "
                          f"{name!r}; it has: {names}") from None
    if sig.multiplexer_ids:
        raise IngestError(f"{where}: signal {msg.name}.{sig.name} is multiplexed; "
                          "multiplexed signals are not supported")
    if sig.is_float:
        raise IngestError(f"{where}: signal {msg.name}.{sig.name} is a float signal; "
                          "only integer signals are supported")
    return sig


def load_signal_map(map_path: str | Path | None, dbc: str | Path | None,
                    spec: object = None) -> SignalMap:
    """Load a signal map and its DBC.

    ``dbc`` None takes the map's ``dbc`` entry (resolved beside the map, or a shipped one);
    ``map_path`` None takes the shipped map of a shipped DBC. ``spec``: the map file's YAML
    already parsed (it is then not read again).

    Raises:
        IngestError: missing files, YAML errors, unknown channels, messages or signals.
    """
    if map_path is None:
        if dbc is None:
            raise IngestError("a CAN log needs a DBC (--dbc FILE, or rr3k / oxts for the shipped "
                              "ones) or a signal map (--map FILE)")
        db_stem = Path(str(dbc)).stem if Path(str(dbc)).suffix else BUILTIN_DBCS.get(
            str(dbc), str(dbc))
        if db_stem not in BUILTIN_DBCS.values():
            raise IngestError(f"{dbc}: no shipped signal map for this DBC; give one with --map "
                              "(see ingest/dbc/*.yaml for the format)")
        map_path = builtin_path(db_stem, ".yaml")
    where = str(map_path)
    try:
        if spec is None:
            spec = yaml.safe_load(Path(map_path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise IngestError(f"{map_path}: no such signal map") from None
    except (UnicodeDecodeError, OSError) as exc:
        raise CorruptInputError(f"{map_path}: cannot read the signal map: {exc}") from None
    except yaml.YAMLError as exc:
        raise IngestError(f"{map_path}: not valid YAML: {' '.join(str(exc).split())}") from None
    if not isinstance(spec, dict):
        raise IngestError(f"{map_path}: a signal map is a YAML mapping of channels")
    if dbc is None:
        if "dbc" not in spec:
            raise IngestError(f"{map_path}: names no DBC; give one with --dbc")
        beside = Path(map_path).parent / str(spec["dbc"])
        dbc = beside if beside.is_file() else str(spec["dbc"]).removesuffix(".dbc")
    db, dbc_path = load_dbc(dbc)
    specs = []
    for channel, entry in spec.items():
        if channel == "dbc":
            continue
        if channel not in MAPPABLE:
            raise IngestError(f"{where}: unknown channel {channel!r}; mappable: "
                              f"{', '.join(MAPPABLE)}")
        if not isinstance(entry, dict) or "message" not in entry or "signal" not in entry:
            raise IngestError(f"{where}: {channel} needs 'message' and 'signal'")
        msg = _message(db, entry["message"], where, channel)
        specs.append(SignalSpec(
            channel=channel, message=msg, signal=_signal(msg, entry["signal"], where),
            sign=map_sign(entry, where, channel),
            counter=_signal(msg, entry["counter"], where) if "counter" in entry else None,
            status=_signal(msg, entry["status"], where) if "status" in entry else None,
            status_ok=_status_ok(entry, where, channel),
            unit=str(entry["unit"]) if entry.get("unit") is not None else None,
        ))
    if not specs:
        raise IngestError(f"{where}: maps no channel")
    return SignalMap(db=db, dbc_path=dbc_path, specs=tuple(specs))
