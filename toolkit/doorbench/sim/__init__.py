"""The simulator: office corridors rendered with the omni camera, a range finder and drifting
odometry, labelled from geometry (world -> scene -> render / rangefinder / labels; scenarios
plan the robot's path; simulate writes recordings or yields frames in memory)."""

from doorbench.sim.simulate import SimParams, frames, simulate
from doorbench.sim.world import default_world, load_world, random_world

__all__ = ["SimParams", "default_world", "frames", "load_world", "random_world", "simulate"]
