# Annotations drawn over an image in Foxglove / Lichtblick (foxglove_msgs, ROS 2 edition).
foxglove_msgs/CircleAnnotation[] circles
foxglove_msgs/PointsAnnotation[] points
foxglove_msgs/TextAnnotation[] texts
