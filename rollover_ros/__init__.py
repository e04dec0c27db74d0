"""The `rollover` command line and (in a later issue) the thin ROS 2 node.

Importing this package does not import rclpy; only the node subcommands will.
"""
