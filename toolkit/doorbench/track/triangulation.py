"""Door posts and door pose from bearings at two robot poses (Posada §3.1, eqs. 4-7, Fig. 4).

Conventions (they match ``records.DoorLabel.robot_in_door`` and ``DoorLabel.msg``):

* Robot frame: x forward, y left; bearings counter-clockwise from forward.
* Posts: post 0 -> post 1 runs counter-clockwise as seen by the robot (the detector's and the
  labels' order). The paper's L1 is post 0, its L2 is post 1.
* Door frame: origin at the door centre (midpoint of the posts), x_D along the doorway from
  post 1 to post 0, y_D = x_D turned 90 deg counter-clockwise (right-handed, z up). With the
  posts in that order the robot is always on the y_D < 0 side, and a robot facing the door
  centre head-on has theta = +pi/2 in the door frame.
* Door pose (x_d, y_d, theta_d): the door frame's origin and x_D direction in the robot frame.
  Robot pose in the door frame (eq. 7) is its inverse.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from doorbench.records import Pose2D
from doorbench.track.motion import wrap


def unit(bearing: float) -> np.ndarray:
    """Eq. (4) without the range: r_hat = (cos beta, sin beta)."""
    return np.array([math.cos(bearing), math.sin(bearing)])


def parallax(bearing_before: float, bearing_now: float, motion: Pose2D) -> float:
    """Angle (rad, >= 0) between the two rays to one post, both turned into the current frame.

    ``motion`` is the current robot pose in the robot frame of the earlier view
    (``motion.relative_pose(before, now)``).
    """
    return abs(wrap(bearing_now - (bearing_before - motion.theta)))


def triangulate_post(
    bearing_before: float, bearing_now: float, motion: Pose2D, min_parallax: float
) -> np.ndarray | None:
    """Eq. (5): the post in the current robot frame, or None if the rays are near-parallel.

    ``k r_hat = k' r_hat' - d``: r_hat' is the earlier ray turned into the current frame
    (bearing ``bearing_before - motion.theta``) and d the displacement from the earlier to the
    current pose, in the current frame. The 2x2 system [r_hat, -r_hat'] (k, k') = -d is solved
    directly; rays closer than ``min_parallax`` (rad) to parallel or anti-parallel, or meeting
    behind either viewpoint, give None.
    """
    sin_parallax = math.sin(parallax(bearing_before, bearing_now, motion))
    if sin_parallax < math.sin(min_parallax) or sin_parallax == 0.0:
        return None
    r_now = unit(bearing_now)
    r_before = unit(bearing_before - motion.theta)
    c, s = math.cos(motion.theta), math.sin(motion.theta)
    d = np.array([c * motion.x + s * motion.y, -s * motion.x + c * motion.y])
    k, k_before = np.linalg.solve(np.column_stack([r_now, -r_before]), -d)
    if k <= 0.0 or k_before <= 0.0:
        return None
    return k * r_now


def door_pose(post0: np.ndarray, post1: np.ndarray) -> Pose2D:
    """Eq. (6): the door pose in the robot frame from the posts r_1 (post 0) and r_2 (post 1).

    With r_i = k_i (cos beta_i, sin beta_i): x_d, y_d are the mean of the posts and theta_d the
    direction of r_1 - r_2, i.e. atan2(k1 sin b1 - k2 sin b2, k1 cos b1 - k2 cos b2). The
    paper prints ``k1 cos(b1) - k2 sin(b2)`` in the denominator, a typo: only the cosine form
    is the direction of the doorway. atan2 (not arctan) keeps the quadrant.
    """
    centre = (np.asarray(post0, float) + np.asarray(post1, float)) / 2.0
    along = np.asarray(post0, float) - np.asarray(post1, float)
    return Pose2D(float(centre[0]), float(centre[1]), math.atan2(along[1], along[0]))


def robot_in_door(door: Pose2D) -> Pose2D:
    """Eq. (7): the robot pose in the door frame, the inverse of the door pose."""
    c, s = math.cos(door.theta), math.sin(door.theta)
    return Pose2D(
        -door.x * c - door.y * s,
        door.x * s - door.y * c,
        wrap(-door.theta),
    )


def as_vector(pose: Pose2D) -> np.ndarray:
    return np.array([pose.x, pose.y, pose.theta])


@dataclass(frozen=True)
class DoorTriangulation:
    """Both posts (current robot frame), the door pose (eq. 6) and z_t (eq. 7)."""

    posts: tuple[np.ndarray, np.ndarray]
    door: Pose2D
    z: Pose2D


def triangulate_door(
    bearings_before: tuple[float, float],
    bearings_now: tuple[float, float],
    motion: Pose2D,
    min_parallax: float,
) -> DoorTriangulation | None:
    """Eqs. (5)-(7) for a door seen with both posts from two poses; None if degenerate."""
    p0 = triangulate_post(bearings_before[0], bearings_now[0], motion, min_parallax)
    p1 = triangulate_post(bearings_before[1], bearings_now[1], motion, min_parallax)
    if p0 is None or p1 is None:
        return None
    return door_from_posts(p0, p1)


def door_from_posts(post0: np.ndarray, post1: np.ndarray) -> DoorTriangulation:
    door = door_pose(post0, post1)
    return DoorTriangulation((post0, post1), door, robot_in_door(door))
