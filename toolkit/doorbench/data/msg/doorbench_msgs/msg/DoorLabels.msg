# All labels of one omni frame, stamped like the image it belongs to.
std_msgs/Header header
string sequence                 # scenario run this frame belongs to
int32 pass_index                # pass number within a two-pass sequence (Lee §4.3), else 0
DoorLabel[] doors
DistractorLabel[] distractors
