"""rollover_ros.node_params: the check of parameter values set at run time (no node, no
middleware: the check is a plain function of the parameters)."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize(("name", "value", "reason"), [
    ("surface", "ice", "surface must be one of ('pavement', 'dirt')"),
    ("rolling_shape", "flat", "rolling_shape must be one of"),
    ("dbc", "no_such.dbc", "no_such.dbc"),
])
def test_a_value_the_node_cannot_use_is_refused_with_its_reason(
        name: str, value: str, reason: str) -> None:
    from rclpy.parameter import Parameter

    from rollover_ros.node_params import check_parameters

    result = check_parameters([Parameter("r_m", value=1.2), Parameter(name, value=value)])
    assert not result.successful
    assert reason in result.reason


def test_values_it_can_use_pass() -> None:
    from rclpy.parameter import Parameter

    from rollover_ros.node_params import check_parameters

    result = check_parameters([Parameter("surface", value="dirt"),
                               Parameter("rolling_shape", value="paper"),
                               Parameter("dbc", value="rr3k"), Parameter("dbc", value="")])
    assert result.successful
