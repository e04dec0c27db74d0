"""rollover_ros/launch/rollover.launch.py: the node it starts, with its arguments."""

from __future__ import annotations

import sys
from typing import Any

from tests.rollover_ros.helpers import ROOT


def _launch_command(overrides: dict[str, str]) -> list[str]:
    """rollover_ros/launch/rollover.launch.py's command line with its launch arguments set
    (defaults, then ``overrides``), through stand-ins for the launch package's classes (no
    ros-launch wheel exists)."""
    import importlib.util
    import types
    from dataclasses import dataclass

    @dataclass
    class LaunchConfiguration:
        name: str

    @dataclass
    class DeclareLaunchArgument:
        name: str
        default_value: str

    @dataclass
    class ExecuteProcess:
        cmd: list[Any]
        output: str

    modules = {"launch": types.ModuleType("launch"),
               "launch.actions": types.ModuleType("launch.actions"),
               "launch.substitutions": types.ModuleType("launch.substitutions")}
    modules["launch"].LaunchDescription = list  # type: ignore[attr-defined]
    modules["launch.actions"].DeclareLaunchArgument = DeclareLaunchArgument  # type: ignore
    modules["launch.actions"].ExecuteProcess = ExecuteProcess  # type: ignore[attr-defined]
    modules["launch.substitutions"].LaunchConfiguration = LaunchConfiguration  # type: ignore
    saved = {name: sys.modules.get(name) for name in modules}
    sys.modules.update(modules)
    try:
        spec = importlib.util.spec_from_file_location(
            "rollover_launch", ROOT / "rollover_ros" / "launch" / "rollover.launch.py")
        assert spec is not None and spec.loader is not None
        launch_file = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(launch_file)
        actions = launch_file.generate_launch_description()
    finally:
        for name, module in saved.items():
            if module is None:
                del sys.modules[name]
            else:
                sys.modules[name] = module
    values = {a.name: a.default_value for a in actions if isinstance(a, DeclareLaunchArgument)}
    values |= overrides
    (process,) = [a for a in actions if isinstance(a, ExecuteProcess)]
    return ["".join(values[p.name] if isinstance(p, LaunchConfiguration) else p for p in part)
            if isinstance(part, list) else part for part in process.cmd]


def test_launch_file_starts_the_node_with_its_arguments(ros_env: dict[str, str]) -> None:
    from rollover_ros.cli import build_parser
    from rollover_ros.commands.ros_cmd import node_parameters
    from rollover_ros.node import RolloverNode

    for overrides in ({}, {"r_m": "1", "k_m": "0.7", "surface": "dirt", "dbc": "rr3k"}):
        cmd = _launch_command(overrides)
        assert cmd[:2] == ["rollover", "node"]
        args = build_parser().parse_args(cmd[1:])
        node = RolloverNode(**node_parameters(args))  # the command `rollover node` runs
        try:
            assert node.get_parameter("r_m").value == float(overrides.get("r_m", "1.1"))
            assert node.get_parameter("surface").value == overrides.get("surface", "pavement")
            assert node.get_parameter("dbc").value == overrides.get("dbc", "")
            assert node.get_parameter("roll_rate_topic").value == "/roll_rate"
        finally:
            node.close()
            node.destroy_node()
