"""Decoding mapped CAN signals in bulk: bit extraction vectorised with numpy.

cantools supplies the database and each signal's layout (start bit, length, byte order, sign,
scale, offset, limits); the bits are pulled out of all frames of a message at once by viewing
the 8 data bytes that hold it (the first 8, or for a CAN FD signal further on, the 8 from the
byte of its first bit) of every frame as one 64-bit integer. The tests check the result
against cantools' own per-frame decode.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from ingest.can_frames import Frames
from ingest.errors import DecodeError, IngestError
from ingest.quality import QualityOptions, assess, describe
from ingest.record import CHANNEL_UNITS, MAGNITUDE_CHANNELS, Channel, SampleFlag
from ingest.signal_map import SignalMap, SignalSpec
from ingest.unit_names import si_factor

if TYPE_CHECKING:
    from cantools.database.can import Message, Signal

IntArray = npt.NDArray[np.int64]


def _bit_layout(signal: Signal) -> tuple[bool, int, int, int]:
    """(little-endian, byte offset, shift, length) of ``signal`` in the 64-bit word of the 8
    data bytes from the offset, read in its byte order: the first 8 bytes where the signal
    lies in them, else (CAN FD) the 8 from the byte of its first bit.

    Raises:
        DecodeError: a signal of more than 63 bits, or one that spans more than 8 bytes.
    """
    length = int(signal.length)
    if length > 63:
        raise DecodeError(f"signal {signal.name}: {length}-bit signals are not supported")
    little = signal.byte_order == "little_endian"
    if little:
        first = int(signal.start)  # LSB, counted from the frame's first bit
        offset = 0 if first + length <= 64 else first // 8
        shift = first - 8 * offset
    else:  # Motorola: DBC start bit is the MSB, numbered bit 7..0 within each byte
        msb_from_top = (int(signal.start) // 8) * 8 + (7 - int(signal.start) % 8)
        offset = 0 if msb_from_top + length <= 64 else msb_from_top // 8
        shift = 64 - (msb_from_top - 8 * offset) - length
    if shift < 0 or shift + length > 64:
        raise DecodeError(f"signal {signal.name}: bits {signal.start}+{length} span more than "
                          "8 bytes")
    return little, offset, shift, length


def raw_values(data: npt.NDArray[np.uint8], signal: Signal) -> IntArray:
    """The raw integer of ``signal`` in each frame (rows of data bytes), sign-extended.

    Raises:
        DecodeError: as `_bit_layout`.
    """
    little, offset, shift, length = _bit_layout(signal)
    window = data[:, offset: offset + 8]
    if window.shape[1] < 8:
        window = np.pad(window, ((0, 0), (0, 8 - window.shape[1])))
    words = np.ascontiguousarray(window, dtype=np.uint8)
    value = words.view("<u8" if little else ">u8").reshape(-1)
    raw: npt.NDArray[np.int64] = (
        (value >> np.uint64(shift)) & np.uint64((1 << length) - 1)).astype(np.int64)
    if signal.is_signed:
        raw = np.where(raw >= (1 << (length - 1)), raw - (1 << length), raw)
    return raw


def raw_reader(signal: Signal) -> Callable[[bytes], int]:
    """`raw_values` for one frame's data at a time, in plain integers, the bit layout worked
    out once: a few times faster than a one-row array, for frames decoded as they arrive.

    Raises:
        DecodeError: as `_bit_layout`.
    """
    little, offset, shift, length = _bit_layout(signal)
    order: Literal["little", "big"] = "little" if little else "big"
    mask, top, signed = (1 << length) - 1, 1 << (length - 1), bool(signal.is_signed)

    def read(data: bytes) -> int:
        raw = (int.from_bytes(data[offset: offset + 8].ljust(8, b"\0"), order) >> shift) & mask
        return raw - (top << 1) if signed and raw >= top else raw

    return read


def physical(raw: IntArray, signal: Signal) -> npt.NDArray[np.float64]:
    """Scaled value: raw · scale + offset (the signal's unit)."""
    return np.asarray(raw * float(signal.scale) + float(signal.offset), dtype=np.float64)


def range_limits(signal: Signal, magnitude: bool = False
                 ) -> tuple[frozenset[int], float, float]:
    """Where the signal's range ends: the raw type's extremes (a signed signal's two, an
    unsigned one's 0 and its maximum) and the DBC's min and max (the signal's unit; −inf and
    inf where the DBC gives no range). A value there may stand for one beyond it. For a
    ``magnitude`` (a channel that cannot be below 0: `ingest.record.MAGNITUDE_CHANNELS`) an
    end at 0 is its floor, not a saturation (a speed signal's [0|250] reads 0 at rest), and
    is left out."""
    bits = int(signal.length)
    raws = ((-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signal.is_signed
            else (0, (1 << bits) - 1))
    scale, offset = float(signal.scale), float(signal.offset)
    extremes = frozenset(r for r in raws if not (magnitude and r * scale + offset == 0.0))
    lowest, highest = -math.inf, math.inf
    if signal.minimum is not None and signal.maximum is not None and \
            signal.minimum < signal.maximum:
        lowest, highest = float(signal.minimum), float(signal.maximum)
        if magnitude and lowest == 0.0:
            lowest = -math.inf
    return extremes, lowest, highest


def at_range_limit(raw: IntArray, signal: Signal, magnitude: bool = False
                   ) -> npt.NDArray[np.bool_]:
    """Samples at the signal's range limit (`range_limits`)."""
    extremes, lowest, highest = range_limits(signal, magnitude)
    phys = physical(raw, signal)
    return np.asarray(np.isin(raw, list(extremes)) | (phys <= lowest) | (phys >= highest))


FrameDecoder = Callable[[bytes], tuple[float, bool] | None]
"""`frame_decoder`'s: a frame's data to (value SI, at the range limit), or None."""


def frame_decoder(spec: SignalSpec) -> FrameDecoder:
    """One frame's value of a mapped channel (SI, REP 103 sign) and whether it is at the
    signal's range limit (as `at_range_limit` judges a whole channel: the true value may be
    beyond it), or None if the frame has the wrong length or its status signal reports a
    fault: for live input, frame by frame (the node builds one per mapped signal; the
    layouts, limits and unit factor are worked out here, once).

    Raises:
        DecodeError: as `_bit_layout`.
    """
    msg, sig = spec.message, spec.signal
    value = raw_reader(sig)
    status = None if spec.status is None else raw_reader(spec.status)
    status_ok = spec.status_ok
    factor, _ = si_factor(spec.signal_unit, msg.name)
    scale, offset = float(sig.scale), float(sig.offset)
    to_si, length = factor * spec.sign, msg.length
    extremes, lowest, highest = range_limits(sig, spec.channel in MAGNITUDE_CHANNELS)

    def decode(data: bytes) -> tuple[float, bool] | None:
        if len(data) != length or (status is not None and status(data) not in status_ok):
            return None
        raw = value(data)
        phys = raw * scale + offset
        return phys * to_si, raw in extremes or not lowest < phys < highest

    return decode


@dataclass(frozen=True)
class DecodeReport:
    """What decoding noticed, in words, and the counts behind it."""

    warnings: tuple[str, ...]
    skipped_unmapped: dict[int, int]
    wrong_length: int


def counter_gaps(counter: IntArray, bits: int) -> tuple[npt.NDArray[np.bool_], int, int]:
    """What a rolling counter of ``bits`` bits says: the samples preceded by missing frames,
    how many frames are missing (a step of k > 1, modulo the wrap, is k − 1 missing), and how
    many frames repeat the counter of the one before (a step of 0: sent twice, not 2^bits − 1
    missing)."""
    step = np.diff(counter) % (1 << bits)
    gap = np.zeros(counter.size, dtype=bool)
    gap[1:] = step > 1
    missing = int(np.sum(step[step > 1] - 1))
    return gap, missing, int(np.count_nonzero(step == 0))


def _of_message(frames: Frames, msg: Message) -> npt.NDArray[np.bool_]:
    """The frames of a DBC message: its identifier, and 29-bit where the message is."""
    return np.asarray((frames.arbitration_id == msg.frame_id)
                      & (frames.is_extended == bool(msg.is_extended_frame)), dtype=bool)


def _id_bits(msg: Message) -> str:
    return "29-bit" if msg.is_extended_frame else "11-bit"


def decode_channel(frames: Frames, spec: SignalSpec,
                   options: QualityOptions = QualityOptions()) -> tuple[Channel, list[str], int]:
    """Decode one mapped channel from the frames of its message.

    Returns the channel (SI, REP 103 sign), the warnings, and the frames skipped for a
    wrong length.

    Raises:
        IngestError: no frames of the message, every frame of the wrong length, time going
            backwards, or a unit that cannot be converted.
    """
    msg, sig = spec.message, spec.signal
    name = f"0x{msg.frame_id:X} {msg.name}.{sig.name}"
    where = f"{frames.source}: {name}"
    sel = frames.select(_of_message(frames, msg))
    if len(sel) == 0:
        raise IngestError(f"{frames.source}: no frames of {msg.name} (0x{msg.frame_id:X}, "
                          f"{_id_bits(msg)}), which the signal map reads {spec.channel} from")
    warnings: list[str] = []
    right = sel.dlc >= msg.length
    wrong = int(np.count_nonzero(~right))
    longer = sorted({int(x) for x in sel.dlc[sel.dlc > msg.length]})
    if longer:  # decoded from their first bytes, as cantools does with allow_excess
        warnings.append(f"{where}: {int(np.count_nonzero(sel.dlc > msg.length))} frame(s) "
                        f"longer than the DBC's {msg.length} bytes (DLC {longer}): decoded "
                        "from their first bytes")
    if wrong:
        lengths = sorted({int(x) for x in sel.dlc[~right]})
        if wrong == len(sel):
            raise DecodeError(f"{where}: every frame has DLC {lengths}, the DBC says "
                              f"{msg.length}")
        warnings.append(f"{where}: skipped {wrong} frame(s) with DLC {lengths} (the DBC says "
                        f"{msg.length})")
        sel = sel.select(right)
    t = sel.t_s
    dt = np.diff(t)
    if np.any(dt < 0):
        i = int(np.flatnonzero(dt < 0)[0])
        raise IngestError(f"{where}: time goes backwards at frame {i + 1} of this message "
                          f"(t = {t[i + 1]:.6f} s after {t[i]:.6f} s)")
    if np.any(dt == 0):
        dup = np.concatenate([[False], dt == 0])
        same = np.all(sel.data[1:][dt == 0] == sel.data[:-1][dt == 0], axis=1)
        if not np.all(same):
            i = int(np.flatnonzero(dt == 0)[0])
            raise IngestError(f"{where}: two frames with the same time t = {t[i]:.6f} s and "
                              "different data")
        warnings.append(f"{where}: dropped {int(dup.sum())} duplicated frame(s)")
        sel = sel.select(~dup)
        t = sel.t_s

    raw = raw_values(sel.data, sig)
    factor, si_unit = si_factor(spec.signal_unit, where)
    if si_unit != CHANNEL_UNITS[spec.channel]:
        raise DecodeError(f"{where}: unit {spec.signal_unit!r} is not a unit of {spec.channel} "
                          f"({CHANNEL_UNITS[spec.channel]})")
    values = physical(raw, sig) * factor * spec.sign
    status_bad = None
    if spec.status is not None:
        status = raw_values(sel.data, spec.status)
        status_bad = ~np.isin(status, spec.status_ok)
    clipped = at_range_limit(raw, sig, spec.channel in MAGNITUDE_CHANNELS)
    flags = assess(t, values, raw=raw, clipped=clipped, status_bad=status_bad,
                   is_rate=spec.channel == "roll_rate", options=options)
    if spec.counter is not None:
        counter = raw_values(sel.data, spec.counter)
        gap, missing, repeated = counter_gaps(counter, int(spec.counter.length))
        flags[gap] |= np.uint8(SampleFlag.DROPOUT)
        if missing:
            warnings.append(f"{where}: the rolling counter {spec.counter.name} shows {missing} "
                            "missing frame(s)")
        if repeated:
            warnings.append(f"{where}: {repeated} frame(s) repeat the rolling counter "
                            f"{spec.counter.name} of the frame before")
    if dt.size and frames.t_s.max() - t[-1] > 10 * float(np.median(dt)):
        warnings.append(f"{where}: the frames stop at t = {t[-1]:.3f} s, "
                        f"{frames.t_s.max() - t[-1]:.3f} s before the log ends")
    warnings += describe(f"{where}", t, flags & ~np.uint8(SampleFlag.DROPOUT))
    return (Channel(t_s=t, values=values, unit=si_unit, source=where, flags=flags),
            warnings, wrong)


def decode(frames: Frames, signal_map: SignalMap,
           options: QualityOptions = QualityOptions()) -> tuple[dict[str, Channel], DecodeReport]:
    """Decode every mapped channel; count the frames of unmapped identifiers.

    Raises:
        IngestError: as `decode_channel`.
    """
    channels: dict[str, Channel] = {}
    warnings: list[str] = []
    wrong_total = 0
    absent = [s for s in signal_map.specs if not _of_message(frames, s.message).any()]
    if len(absent) == len(signal_map.specs):
        wanted = ", ".join(f"{s.message.name} (0x{s.message.frame_id:X}) for {s.channel}"
                           for s in absent)
        raise IngestError(f"{frames.source}: no frames of any mapped message: {wanted}")
    for spec in absent:
        warnings.append(f"{frames.source}: no frames of {spec.message.name} "
                        f"(0x{spec.message.frame_id:X}): no {spec.channel} from this input")
    for spec in signal_map.specs:
        if spec in absent:
            continue
        channel, found, wrong = decode_channel(frames, spec, options)
        channels[spec.channel] = channel
        warnings += found
        wrong_total += wrong
    mapped = np.zeros(len(frames), dtype=bool)
    for spec in signal_map.specs:
        mapped |= _of_message(frames, spec.message)
    ids, counts = np.unique(frames.arbitration_id[~mapped], return_counts=True)
    skipped = {int(i): int(c) for i, c in zip(ids, counts, strict=True)}
    if skipped:
        listed = ", ".join(f"0x{i:X} ({c})" for i, c in list(skipped.items())[:8])
        more = f" and {len(skipped) - 8} more" if len(skipped) > 8 else ""
        warnings.append(f"{frames.source}: skipped {sum(skipped.values())} frame(s) with "
                        f"identifiers not in the signal map: {listed}{more}")
    for kind, n in (("error", frames.error_frames), ("remote", frames.remote_frames)):
        if n:
            warnings.append(f"{frames.source}: skipped {n} {kind} frame(s)")
    warnings += [f"{frames.source}: {said}" for said in frames.reader_warnings]
    return channels, DecodeReport(tuple(warnings), skipped, wrong_total)
