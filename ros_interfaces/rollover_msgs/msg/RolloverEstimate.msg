# An online estimate of a rollover in progress: the phase and the predicted rest
# (SI units; roll rate and angle positive in the direction of the roll; times are seconds on
# the input clock, NaN where not known).

uint8 PHASE_PRE_TRIP=0
uint8 PHASE_AIRBORNE=1
uint8 PHASE_SLIDING=2
uint8 PHASE_ROLLING=3
uint8 PHASE_REST=4

std_msgs/Header header
uint8 phase
# the probability of each phase, in PHASE_* order (pre-trip, airborne, sliding, rolling, rest)
float64[5] phase_probability

# predicted rest: distance from the trip point, total roll angle, time of rest; 1-sigma
float64 rest_distance_m
float64 rest_distance_sd_m
float64 total_roll_angle_rad
float64 total_roll_angle_sd_rad
float64 rest_time_s
float64 rest_time_sd_s

# the current state
float64 cg_speed_m_s
float64 cg_distance_m
float64 roll_rate_rad_s
float64 roll_angle_rad

# the model parameters inferred so far
float64 sliding_drag_coefficient
float64 h1_m
float64 h2_m

# events found so far
float64 roll_initiation_s
float64 first_contact_s
float64 peak_roll_rate_s
