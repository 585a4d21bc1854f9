"""Posada's whole task in closed loop, in the simulator (Posada §3, §4).

Each frame rendered depends on the last command: render -> detector -> tracker and EKF
(§3.1) -> approach, 90° turn, open-state check, visual-servo traversal (§3.2) -> unicycle
robot with drifting wheel odometry -> next frame.

- :mod:`.params`: every parameter of the loop (robot footprint, approach, episode draw).
- :mod:`.episodes`: seeded episodes (door, start pose, lighting, a person in front).
- :mod:`.footprint`: the robot's footprint, contact and clearance against the scene.
- :mod:`.controller`: approach, turn, check and traversal as a state machine.
- :mod:`.loop`: one episode, frame by frame, written as an MCAP recording.
- :mod:`.run`: many episodes on local processes or a Dask cluster, same results either way.
"""
