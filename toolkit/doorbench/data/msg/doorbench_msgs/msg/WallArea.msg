# One area of the wall between two vertical lines (Lee §2), world frame, with door/wall truth.
string id
float64 x0
float64 y0
float64 x1
float64 y1
float64 width                   # metres
float64 depth                   # recess depth behind the wall plane, metres (+ deeper)
bool is_door
string door_id                  # '' for wall
string state                    # closed | open | ajar | '' for wall
int32 frames                    # number of door-frame (case) areas beside it: 0, 1, 2
bool knob
