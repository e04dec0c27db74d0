"""Readers that turn instrument data into one test record (CAN, GPS, ROS bags, video analysis).

Not yet implemented: see the ingest issue. Like `fit`, this package never imports rclpy.
"""
