"""Rollovers from a rigid-body physics engine: an independent source of test motion.

The pseudo-cylindrical model (`fit.model`) is what the fitter and the streaming estimator
assume; data generated from it can only show that they recover what went in. This module
makes rollovers the model did not make: a 2-D vehicle cross-section tumbling on flat ground
under pymunk (Chipmunk2D), a contact solver with Coulomb friction and restitution.

The vehicle (`outline`): a convex outline with rounded corners (0.2–0.35 m radius), as seen
from the front — the full width up to the beltline (tyres, sills, body sides), a greenhouse
narrowing to 80 % of the width at the roof — of height H and width W such that r = (H + W)/π is
the drawn effective radius, its CG at 40 % of H above the lowest point, mass m and roll
inertia m·k².

The run (`simulate`): at roll initiation the vehicle is airborne (lifted by the trip), its
lowest point 0.05–0.4 m above the ground, rolled by θ0, moving sideways at v0 in the roll
direction with roll rate ω0 and a small upward speed. The engine runs at 2 kHz until the
vehicle has been still for 1.5 s (or 25 s). Each new contact draws its own friction
coefficient (the scatter of a real surface: lognormal, 20 %); on dirt a soil drag opposing the
sliding speed acts while in contact, and on any surface a roll damping while in contact (the
energy a real body loses to crush and suspension; without it a rigid outline bounces metres
high and rocks for seconds at the end). Before roll initiation the motion is the tripping ramp of
`ingest.synth.motion` (level vehicle, ω rising to ω0 so that the angle is θ0 at trip).

What it is not: a vehicle model. No suspension, no deformation of the roof, no yaw or pitch,
no 3-D motion. It is a different mechanism from the pseudo-cylinder (discrete impacts, flight
between them, a roll rate that is a staircase), which is what an estimator must survive.

Everything SI, times from roll initiation. Deterministic per seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pymunk

from fit.model.units import G_STANDARD_M_S2, deg_to_rad, ft_to_m, mph_to_m_s
from ingest.synth.motion import FINE_HZ, PRE_TRIP_S, Motion

FloatArray = npt.NDArray[np.float64]

STEP_HZ = 2000.0
"""The engine's step rate, Hz."""
STILL_RATE_RAD_S = deg_to_rad(10.0)
"""Below this roll rate (and `STILL_SPEED_M_S`) the vehicle counts as still."""
STILL_SPEED_M_S = 0.3
SETTLE_S = 1.5
"""How long the vehicle must be still before the run ends, s."""
MAX_RUN_S = 25.0
CG_HEIGHT_REL = 0.40
"""CG height above the lowest point of the outline, as a fraction of H."""
FRICTION_SCATTER = 0.20
"""The lognormal scatter of friction between contacts (SD of its log)."""


@dataclass(frozen=True)
class Case:
    """One physics rollover's inputs (SI).

    Attributes:
        r_m, k_m: effective radius (H + W)/π and roll radius of gyration.
        width_m, height_m: the outline.
        mass_kg: the vehicle's mass.
        surface: "pavement" or "dirt".
        friction: mean Coulomb friction coefficient of the contacts.
        restitution: the contacts' coefficient of restitution.
        soil_drag_per_s: on dirt, the drag per unit sliding speed while in contact (force =
            −mass·soil_drag·v), 1/s; 0 on pavement.
        crush_per_s: the roll damping while in contact (torque = −m·k²·crush·ω), 1/s: the
            energy a real body loses to crush and suspension, which a rigid outline does not.
        corner_m: the radius of the outline's rounded corners, m.
        v0_m_s, omega0_rad_s, theta0_rad: the state at roll initiation (roll direction +).
        lift_m, lift_speed_m_s: height of the lowest point above ground and upward speed at
            roll initiation.
    """

    r_m: float
    k_m: float
    width_m: float
    height_m: float
    mass_kg: float
    surface: str
    friction: float
    restitution: float
    soil_drag_per_s: float
    crush_per_s: float
    corner_m: float
    v0_m_s: float
    omega0_rad_s: float
    theta0_rad: float
    lift_m: float
    lift_speed_m_s: float


def draw_case(rng: np.random.Generator) -> Case:
    """A case across Table 3's ranges: v0 29–58 mph, ω0 75–410 deg/s, θ0 0.13–0.25 rolls,
    r 3.1–3.9 ft, k 2.0–2.3 ft, pavement or dirt."""
    r = ft_to_m(rng.uniform(3.1, 3.9))
    width = rng.uniform(0.53, 0.60) * np.pi * r
    surface = "dirt" if rng.random() < 0.5 else "pavement"
    return Case(
        r_m=r, k_m=ft_to_m(rng.uniform(2.0, 2.3)), width_m=width, height_m=np.pi * r - width,
        mass_kg=rng.uniform(1400.0, 2400.0), surface=surface,
        friction=rng.uniform(0.55, 0.8) if surface == "dirt" else rng.uniform(0.4, 0.65),
        restitution=rng.uniform(0.0, 0.15),
        soil_drag_per_s=rng.uniform(0.2, 0.6) if surface == "dirt" else 0.0,
        crush_per_s=rng.uniform(3.0, 6.0), corner_m=rng.uniform(0.2, 0.35),
        v0_m_s=mph_to_m_s(rng.uniform(29.0, 58.0)),
        omega0_rad_s=deg_to_rad(rng.uniform(75.0, 410.0)),
        theta0_rad=2 * np.pi * rng.uniform(0.13, 0.25),
        lift_m=rng.uniform(0.05, 0.4), lift_speed_m_s=rng.uniform(0.0, 1.5))


def outline(case: Case) -> list[tuple[float, float]]:
    """The cross-section's convex outline about its CG (x across, y up), m; the corners are
    rounded by ``case.corner_m`` on top of it."""
    w, h = case.width_m / 2 - case.corner_m, case.height_m - 2 * case.corner_m
    low = -CG_HEIGHT_REL * h
    belt, roof, roof_w = low + 0.55 * h, low + h, 0.8 * w
    return [(-w, low), (w, low), (w, belt), (roof_w, roof), (-roof_w, roof), (-w, belt)]


@dataclass(frozen=True)
class Run:
    """The engine's run (SI, times from roll initiation, roll direction +).

    Attributes:
        t_s, d_m, v_m_s, omega_rad_s, theta_rad: CG distance from the trip point and its
            horizontal speed, roll rate and total roll angle, at `STEP_HZ`.
        height_m: the CG height above ground.
        first_contact_s: the first contact with the ground.
        rest_s: the last time the vehicle was not still (roll rate or speed above
            `STILL_RATE_RAD_S`, `STILL_SPEED_M_S`).
        impacts_s: the starts of contacts (new touches after flight).
    """

    t_s: FloatArray
    d_m: FloatArray
    v_m_s: FloatArray
    omega_rad_s: FloatArray
    theta_rad: FloatArray
    height_m: FloatArray
    first_contact_s: float
    rest_s: float
    impacts_s: FloatArray


@dataclass(frozen=True)
class Branch:
    """Another future of a run from ``t_s`` (s) on (`ingest.synth.physics_tests.other_future`):
    the contacts that begin from then draw their friction from ``rng``, and the roll rate and
    the sideways speed then are each multiplied by 1 + ``perturb_rel``·N(0, 1) (drawn from
    ``rng``; 0: the state as it was)."""

    t_s: float
    rng: np.random.Generator
    perturb_rel: float = 0.0


def simulate(case: Case, rng: np.random.Generator, branch: Branch | None = None) -> Run:
    """Run one case to rest; ``branch``: another future from a time on (`Branch`).

    Raises:
        ValueError: the vehicle never touches the ground.
    """
    space = pymunk.Space()
    space.gravity = (0.0, -G_STANDARD_M_S2)
    space.iterations = 30
    ground = pymunk.Segment(space.static_body, (-100.0, 0.0), (1000.0, 0.0), 0.0)
    ground.friction, ground.elasticity, ground.collision_type = 1.0, 1.0, 1
    body = pymunk.Body(case.mass_kg, case.mass_kg * case.k_m**2)
    shape = pymunk.Poly(body, outline(case), radius=case.corner_m)
    shape.friction, shape.elasticity, shape.collision_type = case.friction, case.restitution, 2
    body.angle = -case.theta0_rad  # pymunk's angle is counter-clockwise; the roll is clockwise
    space.add(body, shape, ground)
    lowest = min(body.local_to_world(v).y for v in shape.get_vertices()) - case.corner_m
    body.position = (0.0, case.lift_m - lowest)
    body.velocity = (case.v0_m_s, case.lift_speed_m_s)
    body.angular_velocity = -case.omega0_rad_s
    touching = [0]
    contacts: list[float] = []
    clock = [0.0]

    def begin(arbiter: pymunk.Arbiter, _space: pymunk.Space, _data: object) -> None:
        draw = branch.rng if branch is not None and clock[0] >= branch.t_s else rng
        arbiter.friction = case.friction * float(np.exp(draw.normal(0.0, FRICTION_SCATTER)))
        touching[0] += 1
        contacts.append(clock[0])

    def separate(_arbiter: pymunk.Arbiter, _space: pymunk.Space, _data: object) -> None:
        touching[0] -= 1

    space.on_collision(1, 2, begin=begin, separate=separate)
    dt = 1.0 / STEP_HZ
    x0 = body.position.x
    rows: list[tuple[float, float, float, float, float, float]] = []
    still_since: float | None = None
    angle0 = body.angle
    for i in range(int(MAX_RUN_S * STEP_HZ)):
        clock[0] = t = i * dt
        rows.append((t, body.position.x - x0, body.velocity.x, -body.angular_velocity,
                     case.theta0_rad - (body.angle - angle0), body.position.y))
        still = (abs(body.angular_velocity) < STILL_RATE_RAD_S
                 and abs(body.velocity.x) < STILL_SPEED_M_S and touching[0] > 0)
        still_since = (still_since if still_since is not None else t) if still else None
        if still_since is not None and t - still_since > SETTLE_S:
            break
        if branch is not None and branch.perturb_rel and 0 <= t - branch.t_s < dt:
            spin, speed = 1 + branch.perturb_rel * branch.rng.standard_normal(2)
            body.angular_velocity *= spin
            body.velocity = (body.velocity.x * speed, body.velocity.y)
        if touching[0] > 0 and case.soil_drag_per_s > 0:
            drag = -case.mass_kg * case.soil_drag_per_s * body.velocity.x
            body.apply_force_at_world_point((drag, 0.0), (body.position.x, 0.0))
        if touching[0] > 0:
            body.torque -= body.moment * case.crush_per_s * body.angular_velocity
        space.step(dt)
    if not contacts:
        raise ValueError("the vehicle never touched the ground")
    a = np.array(rows)
    times, omega, v = a[:, 0], a[:, 3], a[:, 2]
    moving = (np.abs(omega) >= STILL_RATE_RAD_S) | (np.abs(v) >= STILL_SPEED_M_S)
    rest = float(times[np.flatnonzero(moving)[-1]]) if moving.any() else 0.0
    starts = np.asarray(contacts)
    # an impact: a contact that starts after at least 20 ms without one
    keep = np.concatenate([[True], np.diff(starts) > 0.02])
    return Run(t_s=times, d_m=a[:, 1], v_m_s=v, omega_rad_s=omega, theta_rad=a[:, 4],
               height_m=a[:, 5], first_contact_s=float(starts[0]), rest_s=rest,
               impacts_s=starts[keep])


def motion(run: Run) -> Motion:
    """The run as a `Motion` on the fine grid of `ingest.synth.motion` (the instruments sample
    it), with the tripping ramp before roll initiation; the run's own values after it."""
    w0, th0 = float(run.omega_rad_s[0]), float(run.theta_rad[0])
    v0 = float(run.v_m_s[0])
    t_trip = 2.0 * th0 / w0
    t = np.arange(-PRE_TRIP_S, run.t_s[-1], 1.0 / FINE_HZ)
    before = t < 0
    ramp = np.clip((t + t_trip) / t_trip, 0.0, 1.0)
    omega = np.where(before, w0 * ramp, np.interp(t, run.t_s, run.omega_rad_s))
    # the angle before trip: the ramp's area, θ0 at t = 0
    theta_ramp = th0 - w0 * (t_trip - np.clip(t + t_trip, 0.0, t_trip)) ** 2 / (2 * t_trip)
    theta_ramp = np.where(t + t_trip < 0, 0.0, theta_ramp)
    theta = np.where(before, theta_ramp, np.interp(t, run.t_s, run.theta_rad))
    v = np.where(before, v0, np.interp(t, run.t_s, run.v_m_s))
    d = np.where(before, v0 * t, np.interp(t, run.t_s, run.d_m))
    return Motion(t_s=t, v_m_s=v, d_m=d, omega_rad_s=omega, theta_rad=theta,
                  model_omega_rad_s=omega, model_theta_rad=theta, tf_s=run.rest_s,
                  impacts_s=run.impacts_s)
