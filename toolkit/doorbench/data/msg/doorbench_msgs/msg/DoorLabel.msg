# Ground truth for one door in one omni frame (computed from world geometry, never from a detector).
# Bearings are in the robot frame: radians, counter-clockwise from the robot's forward axis.
# The two posts are ordered so that post 0 -> post 1 runs counter-clockwise as seen by the robot.
string id
float64[2] post_bearing
ImageSegment[2] post_segment
bool[2] post_visible            # in view, not occluded, long enough to extract
bool[2] post_double             # inner and outer case edges resolvable as two lines
float64 lintel_bearing          # bearing of the lintel's midpoint
ImageSegment lintel_segment     # chord between the lintel's image end points
bool lintel_visible
bool lintel_double
bool double_door                # two leaves
string pattern                  # expected pattern 'a'..'j', or '' when no pattern is visible
string state                    # closed | open | ajar
float64 open_angle              # leaf angle, radians (0 = closed)
float64 distance                # horizontal distance camera -> door centre, metres
float64 width                   # clear opening, metres
float64 contrast                # |case - wall| luminance contrast, 0..1
float64 occlusion               # fraction of the door's bearing span hidden by a distractor
string occluded_by              # id of the occluding distractor, '' if none
# Robot pose in the door frame (Posada Fig. 4, eq. 7): x_D along the doorway from post 1 to
# post 0, y_D its normal, origin at the door centre.
float64 robot_x
float64 robot_y
float64 robot_theta
# Where the robot is: 'inside' the door's room (the door seen from the room side), 'outside'
# it (the corridor, another room), '' unknown. Recordings written before this field read as ''.
string robot_side
