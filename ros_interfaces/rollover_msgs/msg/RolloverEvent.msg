# An event of a rollover test, stamped with when it happened. Every record MCAP has one message
# per event found on /rollover/events.

std_msgs/Header header
# roll_initiation, first_contact, peak_roll_rate or rest
string event
# how it was found: the file that gave it, or the rule that detected it
string source
# the event's value where it has one (peak_roll_rate: the roll rate, REP 103 sign), else NaN;
# its SI unit, or ""
float64 value
string unit
