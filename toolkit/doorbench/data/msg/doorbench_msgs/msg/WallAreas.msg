# The wall areas of one pass with their truth, published once per pass.
std_msgs/Header header
string sequence
int32 pass_index
WallArea[] areas
