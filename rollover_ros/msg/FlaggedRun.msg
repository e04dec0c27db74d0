# A run of consecutive samples of one channel of a test record that carry one quality flag,
# as rollover's readers set them. Every record MCAP has one message per run on
# /rollover/flags, stamped with the run's first sample.

std_msgs/Header header
# the record channel (roll_rate, roll_angle, distance, speed, gps_speed) and its topic
string channel
string topic
# the flag's name, lower case (clipped, dropout, stuck, spike, no_fix, after_trip, ...)
# and its bit in the per-sample flags
string flag
uint8 flag_bit
# the run's last sample (its first is header.stamp) and how many samples it holds
builtin_interfaces/Time end
uint32 samples
