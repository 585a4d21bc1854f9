# The confirmed door tracks of one frame of a closed-loop episode and the behaviour's phase.
std_msgs/Header header
string phase                    # approach | turn | check | traverse | done
string perception               # detector | oracle
DoorTrack[] tracks
