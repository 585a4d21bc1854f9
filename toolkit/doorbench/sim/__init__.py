"""The simulator: office corridors rendered with the omni camera, a range finder and drifting
odometry, labelled from geometry (world -> scene -> render / rangefinder / labels; scenarios
plan the robot's path; simulate writes recordings or yields frames in memory)."""
