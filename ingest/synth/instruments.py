"""What each instrument of a synthetic test would have recorded of the true motion.

Each function samples a `Motion` (times from roll initiation) the way one instrument does:
a roll-rate sensor on CAN (anti-alias filter, 1 kHz, noise, quantisation, range limit, failure),
a GPS receiver (10 Hz, meaningless after trip), video analysis (a few CG positions, roll angles
at quarter-roll steps), digitised published graphs (coarse steps, reading error).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import butter, sosfiltfilt

from fit.model.units import deg_to_rad
from ingest.synth.motion import FINE_HZ, Motion

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Series:
    """Sampled values: times from roll initiation (s) and values (SI), and the error of one
    value (one SD, SI) where the instrument states it (a reading error), else None."""

    t_s: FloatArray
    values: FloatArray
    error_sd: float | None = None


def roll_rate_sensor(m: Motion, rng: np.random.Generator, *, rate_hz: float = 1000.0,
                     noise_rad_s: float = deg_to_rad(1.0), bandwidth_hz: float = 200.0
                     ) -> Series:
    """A roll-rate sensor: 4-pole anti-alias low-pass at ``bandwidth_hz``, sampled at
    ``rate_hz``, white noise; values in rad/s (not yet quantised or clipped)."""
    sos = butter(4, bandwidth_hz, fs=FINE_HZ, output="sos")
    filtered = sosfiltfilt(sos, m.omega_rad_s)
    step = round(FINE_HZ / rate_hz)
    t = m.t_s[::step]
    return Series(t, filtered[::step] + rng.normal(0.0, noise_rad_s, t.size))


def gps_speed(m: Motion, rng: np.random.Generator, *, rate_hz: float = 10.0,
              end_s: float | None = None, noise_m_s: float = 0.08
              ) -> tuple[Series, npt.NDArray[np.bool_]]:
    """GPS speed over ground at ``rate_hz`` from the start of the data to ``end_s`` (default:
    the end). After trip the antenna rotates with the body: the speed it reports then is the
    antenna's, not the CG's, and some epochs lose the fix. Returns the speeds and, per epoch,
    whether the receiver reports a fix."""
    stop = m.t_s[-1] if end_s is None else end_s
    t = np.arange(m.t_s[0], stop, 1.0 / rate_hz)
    v = np.interp(t, m.t_s, m.v_m_s) + rng.normal(0.0, noise_m_s, t.size)
    omega = np.interp(t, m.t_s, m.omega_rad_s)
    theta = np.interp(t, m.t_s, m.theta_rad)
    after = t >= 0
    antenna = 1.6 * omega * np.sin(theta)  # antenna 1.6 m from the roll axis
    v = np.where(after, np.abs(v + antenna + rng.normal(0.0, 1.0, t.size)), v)
    fix = ~(after & (rng.random(t.size) < 0.3))
    return Series(t, np.maximum(v, 0.0)), fix


def video_positions(m: Motion, rng: np.random.Generator, n: int, *, error_m: float = 0.3
                    ) -> Series:
    """CG distance from the trip point at ``n`` known times between trip and rest (one in each
    of n - 1 equal stretches of the roll), with a foot or so of error; the last point is the
    rest position."""
    edges = np.linspace(0.08, 0.92, n)
    times = rng.uniform(edges[:-1], edges[1:]) * m.tf_s
    times = np.round(np.concatenate([times, [m.tf_s + 0.5]]) * 30.0) / 30.0  # video frames
    d = np.interp(times, m.t_s, m.d_m) + rng.normal(0.0, error_m, times.size)
    d[:-1] = np.maximum.accumulate(d[:-1])
    d[-1] = np.interp(times[-1], m.t_s, m.d_m)  # rest: measured on the ground, not on video
    return Series(times, d, error_m)


def video_roll_angles(m: Motion, rng: np.random.Generator, *, fps: float = 30.0) -> Series:
    """Total roll angle at quarter-roll steps: the video frame nearest each crossing."""
    quarter = np.pi / 2
    after = m.t_s >= 0
    theta, t = m.theta_rad[after], m.t_s[after]
    steps = np.arange(np.ceil(theta[0] / quarter), np.floor(theta.max() / quarter) + 1) * quarter
    times = np.interp(steps, np.maximum.accumulate(theta), t)
    times = np.round((times + rng.normal(0.0, 0.5 / fps, times.size)) * fps) / fps
    keep = np.concatenate([[True], np.diff(times) > 0])
    return Series(times[keep], steps[keep])


def digitized(m: Motion, rng: np.random.Generator, which: str, step_s: float,
              error: float) -> Series:
    """A quantity read off a published graph at ``step_s`` steps from trip to rest, with a
    reading error (SI units of the quantity): the graph as it is, rocking back included."""
    t = np.arange(0.0, m.tf_s + 0.5, step_s)
    source = {"roll_angle": m.theta_rad, "distance": m.d_m}[which]
    values = np.interp(t, m.t_s, source) + rng.normal(0.0, error, t.size)
    return Series(np.round(t, 3), values, error)
