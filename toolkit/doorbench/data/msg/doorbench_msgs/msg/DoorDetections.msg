std_msgs/Header header
string detector                 # e.g. posada-split, posada-lsd, posada-hough
DoorDetection[] detections
