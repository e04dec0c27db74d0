rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 9025000000
  files:
  - duration:
      nanoseconds: 9025000000
    message_count: 10111
    path: bag.db3
    starting_time:
      nanoseconds_since_epoch: 1306951197000000000
  message_count: 10111
  relative_file_paths:
  - bag.db3
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1306951197000000000
  storage_identifier: sqlite3
  topics_with_message_count:
  - message_count: 9026
    topic_metadata:
      name: /from_can_bus
      offered_qos_profiles: []
      serialization_format: cdr
      type: can_msgs/msg/Frame
      type_description_hash: 
        RIHS01_0cdc7d15657573ee6ff151e5cc1943888301e370d957e2c077a154f4755fd976
  - message_count: 903
    topic_metadata:
      name: /imu/data
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  - message_count: 91
    topic_metadata:
      name: /gps/fix
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/NavSatFix
      type_description_hash: 
        RIHS01_62223ab3fe210a15976021da7afddc9e200dc9ec75231c1b6a557fc598a65404
  - message_count: 91
    topic_metadata:
      name: /gps/vel
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/TwistStamped
      type_description_hash: 
        RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64
  version: 9
