# One door found by a detector in one frame.
string pattern                  # 'a'..'j' (or a user pattern name)
bool[2] post_present
float64[2] post_bearing
ImageSegment[2] post_segment
bool[2] post_double
bool has_lintel
ImageSegment lintel_segment
bool lintel_double
float64 score
string state                    # open | closed | '' when not assessed
