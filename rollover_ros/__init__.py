"""The `rollover` command line (`cli`, one module per subcommand in `commands`) and the thin
ROS 2 node (`node`, `replay`).

Importing this package does not import rclpy; only the node and replay subcommands do.
"""
