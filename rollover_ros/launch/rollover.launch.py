"""Launch the rollover estimator node (for a ROS 2 install with ros2 launch; the PyPI wheels
have no launch, use 'rollover node' there). Override parameters on the command line:
``ros2 launch rollover.launch.py r_m:=1.12 k_m:=0.69 surface:=dirt dbc:=rr3k``."""

from launch import LaunchDescription  # type: ignore[import-not-found]
from launch.actions import DeclareLaunchArgument, ExecuteProcess  # type: ignore[import-not-found]
from launch.substitutions import LaunchConfiguration  # type: ignore[import-not-found]

PARAMS = {"r_m": "1.1", "k_m": "0.68", "surface": "pavement", "dbc": "",
          "roll_rate_topic": "/roll_rate", "can_topic": "/from_can_bus"}


def generate_launch_description() -> LaunchDescription:
    """The node with its parameters as launch arguments."""
    args = [DeclareLaunchArgument(name, default_value=value) for name, value in PARAMS.items()]
    cmd = ["rollover", "node"]
    for name in PARAMS:
        cmd += ["-p", [f"{name}=", LaunchConfiguration(name)]]
    return LaunchDescription([*args, ExecuteProcess(cmd=cmd, output="screen")])
