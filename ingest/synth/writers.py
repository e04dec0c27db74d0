"""Raw instrument files of a synthetic test, each written with its own library's writer:
CAN logs with python-can, bags with rosbags, NMEA sentences with pynmea2, CSV and YAML."""

from __future__ import annotations

import datetime as dt
import re
from pathlib import Path
from typing import Any

import can
import numpy as np
import numpy.typing as npt
import pynmea2
import yaml
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin

from fit.model.units import KNOT_M_S, m_to_ft, rad_to_deg
from ingest import ros_types as rt

RR3K_ID, OXTS_RATE_ID, OXTS_VEL_ID = 0x100, 0x608, 0x604
RR3K_FRAME = np.dtype([("roll", "<i2"), ("pitch", "<i2"), ("yaw", "<i2"), ("status", "u1"),
                       ("counter", "u1")])
OXTS_RATE_FRAME = np.dtype([("x", "<i2"), ("y", "<i2"), ("z", "<i2"), ("pad", "<i2")])
OXTS_VEL_FRAME = np.dtype([("forward", "<i2"), ("lateral", "<i2"), ("pad", "<u4")])
INT16 = (-32768, 32767)


def quantise(values: npt.NDArray[np.float64], lsb: float) -> npt.NDArray[np.int16]:
    """Values in units of ``lsb``, rounded and clipped to int16 (where a sensor saturates)."""
    return np.clip(np.round(values / lsb), *INT16).astype(np.int16)


def rr3k_payloads(roll_rate_rad_s: npt.NDArray[np.float64], status: npt.NDArray[np.uint8],
                  garbage: npt.NDArray[np.bool_], rng: np.random.Generator
                  ) -> npt.NDArray[np.uint8]:
    """RR3K frames (rollover_rr3k.dbc): roll rate × 0.1 deg/s, status, rolling counter; where
    ``garbage``, random roll-rate bits."""
    n = roll_rate_rad_s.size
    rec = np.zeros(n, dtype=RR3K_FRAME)
    rec["roll"] = quantise(rad_to_deg(roll_rate_rad_s), 0.1)
    rec["roll"][garbage] = rng.integers(*INT16, garbage.sum(), endpoint=True)
    rec["status"] = status
    rec["counter"] = np.arange(n) % 256
    return rec.view(np.uint8).reshape(n, 8)


def oxts_rate_payloads(roll_rate_rad_s: npt.NDArray[np.float64]) -> npt.NDArray[np.uint8]:
    """OxTS RateVehicle frames: AngRateX × 0.01 deg/s, saturating at ±327.67 deg/s."""
    rec = np.zeros(roll_rate_rad_s.size, dtype=OXTS_RATE_FRAME)
    rec["x"] = quantise(rad_to_deg(roll_rate_rad_s), 0.01)
    return rec.view(np.uint8).reshape(-1, 8)


def oxts_velocity_payloads(speed_m_s: npt.NDArray[np.float64]) -> npt.NDArray[np.uint8]:
    """OxTS VelocityLevel frames: VelForward × 0.01 m/s."""
    rec = np.zeros(speed_m_s.size, dtype=OXTS_VEL_FRAME)
    rec["forward"] = quantise(speed_m_s, 0.01)
    return rec.view(np.uint8).reshape(-1, 8)


def can_messages(t_s: npt.NDArray[np.float64], frame_id: int, payloads: npt.NDArray[np.uint8]
                 ) -> list[can.Message]:
    """python-can messages (absolute timestamps)."""
    return [can.Message(timestamp=float(t), arbitration_id=frame_id, is_extended_id=False,
                        data=bytes(p), channel=1) for t, p in zip(t_s, payloads, strict=True)]


def write_can_log(path: Path, messages: list[can.Message]) -> None:
    """Write with python-can's writer for the suffix, in time order. An ASC header's ``date``
    line (python-can writes the wall-clock time) is set to the log's start, and a TRC header's
    file path to the file's name, so that the file is the same every time it is generated."""
    messages = sorted(messages, key=lambda m: m.timestamp)
    writers = {".log": can.CanutilsLogWriter, ".asc": can.ASCWriter, ".blf": can.BLFWriter,
               ".trc": can.TRCWriter}
    with writers[path.suffix](path) as writer:
        for m in messages:
            writer.on_message_received(m)
    if path.suffix == ".asc":
        text = path.read_text()
        begin = re.search(r"^Begin Triggerblock (.+)$", text, re.M)
        if begin:
            text = re.sub(r"^date .+$", f"date {begin.group(1)}", text, count=1, flags=re.M)
            path.write_text(text)
    if path.suffix == ".trc":
        path.write_text(path.read_text().replace(str(path.resolve()), path.name))


def _utc(t: float) -> dt.datetime:
    return dt.datetime.fromtimestamp(t, dt.UTC)


def write_nmea(path: Path, t_s: npt.NDArray[np.float64], speed_m_s: npt.NDArray[np.float64],
               fix: npt.NDArray[np.bool_]) -> None:
    """RMC, VTG and GGA per epoch (absolute times), rendered by pynmea2 with checksums."""
    lines = []
    for t, v, ok in zip(t_s, speed_m_s, fix, strict=True):
        stamp = _utc(float(t))
        hms = stamp.strftime("%H%M%S.") + f"{stamp.microsecond // 10000:02d}"
        knots = float(v) / KNOT_M_S
        lines.append(str(pynmea2.RMC("GP", "RMC", (
            hms, "A" if ok else "V", "3342.512", "N", "11206.837", "W", f"{knots:.2f}",
            "090.0", stamp.strftime("%d%m%y"), "", ""))))
        lines.append(str(pynmea2.VTG("GP", "VTG", (
            "090.0", "T", "", "M", f"{knots:.2f}", "N", f"{float(v) * 3.6:.2f}", "K",
            "A" if ok else "N"))))
        lines.append(str(pynmea2.GGA("GP", "GGA", (
            hms, "3342.512", "N", "11206.837", "W", "1" if ok else "0", "09", "0.9", "350.0",
            "M", "-27.0", "M", "", ""))))
    path.write_text("\n".join(lines) + "\n", encoding="ascii")


def write_csv(path: Path, header: str, t_s: npt.NDArray[np.float64],
              values: npt.NDArray[np.float64], decimals: int) -> None:
    """Two columns, times to the ms."""
    rows = "".join(f"{t:.3f},{v:.{decimals}f}\n" for t, v in zip(t_s, values, strict=True))
    path.write_text(header + "\n" + rows, encoding="utf-8")


def stated_errors(distance_m: float | None, roll_angle_rad: float | None) -> dict[str, float]:
    """The ``errors`` of a video-analysis test.yaml (`ingest.video`): the reading errors of
    its positions (m) and roll angles (rad) where stated, in ft and deg."""
    out: dict[str, float] = {}
    if distance_m is not None:
        out["distance_ft"] = round(m_to_ft(distance_m), 4)
    if roll_angle_rad is not None:
        out["roll_angle_deg"] = round(rad_to_deg(roll_angle_rad), 3)
    return out


def write_yaml(path: Path, data: dict[str, Any]) -> None:
    """A YAML file in the order given."""
    path.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True), encoding="utf-8")


def _ns(t: float) -> int:
    """A bag stamp (integer ns) of a POSIX time: to the µs, as the generated sensors are
    stamped (a float second at POSIX times is within 0.12 µs of the µs meant)."""
    return round(t * 1e6) * 1000


def write_bag(path: Path, plugin: StoragePlugin, *, frames: list[can.Message] | None = None,
              imu: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None = None,
              gps: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                         npt.NDArray[np.bool_]] | None = None, compress: bool = False) -> None:
    """A rosbag2 (sqlite3 or MCAP) with CAN frames on /from_can_bus (can_msgs/msg/Frame, the
    ros2_socketcan layout), an Imu on /imu/data and GPS on /gps/fix and /gps/vel."""
    store = rt.typestore()
    ts = store.types
    writer = Writer(path, version=9, storage_plugin=plugin)
    if compress:  # as ros2 bag record --compression-mode file --compression-format zstd
        writer.set_compression(CompressionMode.FILE, CompressionFormat.ZSTD)
    with writer as w:
        out: list[tuple[int, Any, bytes | memoryview]] = []
        if frames is not None:
            conn = w.add_connection("/from_can_bus", rt.CAN_FRAME, typestore=store)
            for m in frames:
                t = _ns(m.timestamp)
                msg = ts[rt.CAN_FRAME](
                    header=rt.header(t, "can0"), id=m.arbitration_id, is_rtr=False,
                    is_extended=False, is_error=False, dlc=m.dlc,
                    data=np.frombuffer(bytes(m.data).ljust(8, b"\0"), np.uint8).copy())
                out.append((t, conn, store.serialize_cdr(msg, rt.CAN_FRAME)))
        if imu is not None:
            conn = w.add_connection("/imu/data", rt.IMU, typestore=store)
            for t_s, rate in zip(*imu, strict=True):
                t = _ns(float(t_s))
                out.append((t, conn, store.serialize_cdr(rt.imu(t, float(rate), "imu_link"),
                                                         rt.IMU)))
        if gps is not None:
            fix_conn = w.add_connection("/gps/fix", rt.NAVSATFIX, typestore=store)
            vel_conn = w.add_connection("/gps/vel", rt.TWIST_STAMPED, typestore=store)
            for t_s, v, ok in zip(*gps, strict=True):
                t = _ns(float(t_s))
                status = ts["sensor_msgs/msg/NavSatStatus"](status=0 if ok else -1, service=1)
                fix = ts[rt.NAVSATFIX](header=rt.header(t, "gps"), status=status,
                                       latitude=33.7085, longitude=-112.114, altitude=350.0,
                                       position_covariance=np.zeros(9),
                                       position_covariance_type=0)
                twist = ts["geometry_msgs/msg/Twist"](linear=rt.vector3(float(v)),
                                                      angular=rt.vector3(0.0))
                vel = ts[rt.TWIST_STAMPED](header=rt.header(t, "gps"), twist=twist)
                out.append((t, fix_conn, store.serialize_cdr(fix, rt.NAVSATFIX)))
                out.append((t, vel_conn, store.serialize_cdr(vel, rt.TWIST_STAMPED)))
        for t, conn, data in sorted(out, key=lambda x: x[0]):
            w.write(conn, t, data)

