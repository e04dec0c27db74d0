"""Readers that turn instrument data into one test record: CAN logs (candump, ASC, BLF, TRC,
gzip-compressed text logs, MDF4 bus logs) decoded with a DBC, MDF4 files of decoded signals,
NMEA GPS logs, ROS bags, video-analysis folders, ISO-MME data sets; the record itself
(`ingest.record`, written as a rosbag2 MCAP by `ingest.mcap_record`); SAE J211 CFC filtering;
event detection; the synthetic data generators (`ingest.synth`); the replay of a record
through the streaming estimator (`ingest.replay`). Errors are `ingest.errors.IngestError` and
its subclasses. Like `fit`, this package never imports rclpy.
"""
