# A CAN frame, in the layout of ros2_socketcan's can_msgs/msg/Frame, so that frames recorded
# or published by ros2_socketcan interoperate (built here because can_msgs has no wheel).
std_msgs/Header header
uint32 id
bool is_rtr
bool is_extended
bool is_error
uint8 dlc
uint8[8] data
