"""The node's parameters: their declarations (name, default, unit, range), the check of a
value set at run time, and a value given as text turned into its parameter's type."""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from fit.errors import RolloverError
from fit.online import ROLLING_SHAPES, UPDATE_S
from ingest.signal_map import load_signal_map

SURFACES = ("pavement", "dirt")


def float_range(lo: float, hi: float, text: str) -> ParameterDescriptor:
    """A double parameter's description and its allowed range [``lo``, ``hi``]."""
    return ParameterDescriptor(description=text, floating_point_range=[
        FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])


def declare_parameters(node: Node) -> None:
    """Declare the node's parameters on ``node``, with their defaults."""
    p = node.declare_parameter
    p("r_m", 1.1, float_range(0.3, 3.0, "vehicle effective radius r = (H + W)/π, m"))
    p("k_m", 0.68, float_range(0.2, 2.0, "vehicle roll radius of gyration, m"))
    p("surface", "pavement", ParameterDescriptor(description="pavement or dirt"))
    p("trip_time_s", float("nan"), ParameterDescriptor(
        description="roll initiation time on the input clock, s (NaN: detect)"))
    p("first_contact_s", float("nan"), ParameterDescriptor(
        description="first ground contact on the input clock, s (NaN: detect)"))
    p("trip_speed_m_s", float("nan"), ParameterDescriptor(
        description="trip speed, m/s (NaN: from GPS before trip)"))
    p("trip_roll_rate_rad_s", float("nan"), ParameterDescriptor(
        description="roll rate at roll initiation, rad/s, magnitude (NaN: as measured)"))
    p("trip_roll_angle_rad", float("nan"), ParameterDescriptor(
        description="roll angle at roll initiation, rad, magnitude (NaN: as measured)"))
    p("clip_limit_deg_s", 0.0, float_range(0.0, 10000.0,
                                      "roll-rate sensor range limit, deg/s (0: none)"))
    p("dbc", "", ParameterDescriptor(description="DBC for CAN input (file, rr3k, oxts)"))
    p("signal_map", "", ParameterDescriptor(description="signal map YAML (optional)"))
    p("roll_rate_topic", "/roll_rate", ParameterDescriptor(description="sensor_msgs/Imu"))
    p("can_topic", "/from_can_bus", ParameterDescriptor(description="can_msgs/Frame"))
    p("fix_topic", "/gps/fix", ParameterDescriptor(description="sensor_msgs/NavSatFix"))
    p("twist_topic", "/gps/speed", ParameterDescriptor(
        description="geometry_msgs/TwistStamped GPS speed"))
    p("roll_angle_topic", "/roll_angle", ParameterDescriptor(
        description="geometry_msgs/Vector3Stamped total roll angle, rad, in vector.x"))
    p("distance_topic", "/distance", ParameterDescriptor(
        description="geometry_msgs/PointStamped CG distance from the trip point, m, in point.x"))
    p("angle_sd_rad", float("nan"), ParameterDescriptor(
        description="a roll angle's error, rad, one SD (NaN: the estimator's default)"))
    p("position_sd_m", float("nan"), ParameterDescriptor(
        description="a distance's error, m, one SD (NaN: the estimator's default)"))
    p("can_interface", "", ParameterDescriptor(
        description="python-can interface to read directly (e.g. socketcan, virtual)"))
    p("can_channel", "", ParameterDescriptor(description="python-can channel"))
    p("stale_s", 0.5, float_range(0.01, 60.0, "no roll rate for this long: stale, s"))
    p("update_s", UPDATE_S, float_range(
        0.001, 1.0, f"time between estimates, s (default {UPDATE_S:g}; 0.01 takes about twice "
        "the CPU)"))
    p("rolling_shape", ROLLING_SHAPES[0], ParameterDescriptor(
        description="the rolling phase's shape prior: physics (the rigid-body rollovers') "
        "or paper (constant deceleration)"))


def check_parameters(params: list[Parameter[Any]]) -> SetParametersResult:
    """Refuse a surface, rolling shape or DBC the node cannot use (the reason names it)."""
    for prm in params:
        if prm.name == "surface" and prm.value not in SURFACES:
            return SetParametersResult(successful=False,
                                       reason=f"surface must be one of {SURFACES}")
        if prm.name == "rolling_shape" and prm.value not in ROLLING_SHAPES:
            return SetParametersResult(successful=False,
                                       reason=f"rolling_shape must be one of {ROLLING_SHAPES}")
        if prm.name == "dbc" and prm.value:
            try:
                load_signal_map(None, prm.value)
            except RolloverError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
    return SetParametersResult(successful=True)


def typed_value(node: Node, name: str, value: Any) -> Any:
    """``value`` (from the command line, a record or a launch file) as the declared type of
    ``node``'s parameter ``name``: a whole number for a double (``r_m=1``), a number for a string
    (``can_channel=0``), true/false for a bool.

    Raises:
        RolloverError: ``name`` is not a parameter of the node, or ``value`` is not of its
            type (the message names both and lists the parameters).
    """
    if not node.has_parameter(name):
        known = ", ".join(sorted(node.list_parameters([], 1).names))
        raise RolloverError(f"no node parameter {name!r}; the parameters are: {known}")
    kind = node.get_parameter(name).type_
    text = str(value).strip().lower()
    if kind == Parameter.Type.DOUBLE and not isinstance(value, bool):
        try:
            return float(value)
        except (TypeError, ValueError):
            pass
    elif kind == Parameter.Type.STRING:
        return str(value)
    elif kind == Parameter.Type.BOOL and text in ("true", "false", "1", "0"):
        return text in ("true", "1")
    elif kind == Parameter.Type.INTEGER and not isinstance(value, bool | float):
        try:
            return int(value)
        except (TypeError, ValueError):
            pass
    want = {Parameter.Type.DOUBLE: "a number", Parameter.Type.BOOL: "true or false",
            Parameter.Type.INTEGER: "a whole number"}.get(kind, kind.name.lower())
    raise RolloverError(f"parameter {name} = {value!r}: {name} takes {want}")
