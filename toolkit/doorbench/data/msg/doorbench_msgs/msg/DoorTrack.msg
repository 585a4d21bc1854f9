# One door hypothesis of the tracker (Posada §3.1) in one frame of a closed-loop episode
# (doorbench traverse), or the oracle's true door.
int32 id
bool followed                   # the door the robot is approaching or passing
bool[2] post_known
float64[2] post_bearing         # rad, robot frame, post 0 -> post 1 counter-clockwise
bool has_estimate
float64 x                       # robot pose in the door frame (EKF, Posada eq. 8), m
float64 y                       # m
float64 theta                   # rad
