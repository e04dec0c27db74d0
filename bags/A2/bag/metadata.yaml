rosbag2_bagfile_information:
  compression_format: zstd
  compression_mode: file
  custom_data: null
  duration:
    nanoseconds: 10679000000
  files:
  - duration:
      nanoseconds: 10679000000
    message_count: 10680
    path: bag.mcap.zstd
    starting_time:
      nanoseconds_since_epoch: 1306961997000000000
  message_count: 10680
  relative_file_paths:
  - bag.mcap.zstd
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1306961997000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 10680
    topic_metadata:
      name: /imu/data
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  version: 9
