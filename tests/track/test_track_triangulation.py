"""Eqs. (4)-(7) on hand-built geometry."""

import math

import numpy as np
import pytest

from doorbench.records import Pose2D
from doorbench.track.motion import relative_pose
from doorbench.track.triangulation import robot_in_door, triangulate_door, triangulate_post


def bearing(pose: Pose2D, p) -> float:
    return math.atan2(p[1] - pose.y, p[0] - pose.x) - pose.theta


def in_robot(pose: Pose2D, p) -> np.ndarray:
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    d = np.asarray(p, float) - [pose.x, pose.y]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


# A door in the world: centre (3, 1.5), x_D pointing along +x at 10 deg, 0.9 m wide.
PHI = math.radians(10)
CENTRE = np.array([3.0, 1.5])
POST0 = CENTRE + 0.45 * np.array([math.cos(PHI), math.sin(PHI)])
POST1 = CENTRE - 0.45 * np.array([math.cos(PHI), math.sin(PHI)])
BEFORE, NOW = Pose2D(0.2, -0.1, 0.25), Pose2D(1.1, 0.2, 0.6)


def test_post_order_decides_the_side_of_the_door_frame():
    """The module's convention: with post 0 -> post 1 counter-clockwise as seen by the robot
    (true of this geometry), the robot is on the y_D < 0 side; swapping the posts turns the
    door frame by pi, which puts the robot on the y_D > 0 side."""
    assert math.sin(bearing(NOW, POST1) - bearing(NOW, POST0)) > 0  # the geometry's order
    motion = relative_pose(BEFORE, NOW)
    ccw = triangulate_door(
        (bearing(BEFORE, POST0), bearing(BEFORE, POST1)),
        (bearing(NOW, POST0), bearing(NOW, POST1)),
        motion,
        0.01,
    )
    cw = triangulate_door(
        (bearing(BEFORE, POST1), bearing(BEFORE, POST0)),
        (bearing(NOW, POST1), bearing(NOW, POST0)),
        motion,
        0.01,
    )
    assert ccw is not None and cw is not None
    assert ccw.z.y < 0 < cw.z.y
    assert [cw.z.x, cw.z.y] == pytest.approx([-ccw.z.x, -ccw.z.y])
    assert math.cos(cw.door.theta - ccw.door.theta) == pytest.approx(-1.0)
    # the robot's distance to the door centre is the geometry's, whatever the order
    d = np.hypot(*(np.array([NOW.x, NOW.y]) - CENTRE))
    assert np.hypot(ccw.z.x, ccw.z.y) == pytest.approx(d) == np.hypot(cw.z.x, cw.z.y)


def test_posts_recovered_exactly():
    motion = relative_pose(BEFORE, NOW)
    for post in (POST0, POST1):
        got = triangulate_post(bearing(BEFORE, post), bearing(NOW, post), motion, 0.01)
        assert got == pytest.approx(in_robot(NOW, post), abs=1e-9)


def test_door_pose_and_robot_in_door():
    motion = relative_pose(BEFORE, NOW)
    tri = triangulate_door(
        (bearing(BEFORE, POST0), bearing(BEFORE, POST1)),
        (bearing(NOW, POST0), bearing(NOW, POST1)),
        motion,
        0.01,
    )
    assert tri is not None
    # door pose: the centre and x_D direction in the robot frame
    assert [tri.door.x, tri.door.y] == pytest.approx(in_robot(NOW, CENTRE))
    assert tri.door.theta == pytest.approx(PHI - NOW.theta)
    # robot in the door frame, computed directly: rotate (robot - centre) by -phi
    c, s = math.cos(PHI), math.sin(PHI)
    d = np.array([NOW.x, NOW.y]) - CENTRE
    assert tri.z.x == pytest.approx(c * d[0] + s * d[1])
    assert tri.z.y == pytest.approx(-s * d[0] + c * d[1])
    assert tri.z.theta == pytest.approx(NOW.theta - PHI)
    assert tri.z.y < 0  # the robot is on the y_D < 0 side by the labels' convention


def test_eq7_is_the_inverse_transform():
    door = Pose2D(1.3, -2.2, 2.5)
    t = np.array(
        [
            [math.cos(door.theta), -math.sin(door.theta), door.x],
            [math.sin(door.theta), math.cos(door.theta), door.y],
            [0, 0, 1],
        ]
    )
    inv = np.linalg.inv(t)
    z = robot_in_door(door)
    assert [z.x, z.y] == pytest.approx(inv[:2, 2])
    assert z.theta == pytest.approx(math.atan2(inv[1, 0], inv[0, 0]))


def test_parallel_rays_and_points_behind_are_refused():
    # driving straight at a post: both rays coincide
    post = np.array([5.0, 0.0])
    a, b = Pose2D(0, 0, 0), Pose2D(1, 0, 0)
    assert triangulate_post(bearing(a, post), bearing(b, post), relative_pose(a, b), 0.01) is None
    # rays that meet behind the viewpoints
    assert triangulate_post(math.radians(100), math.radians(80), relative_pose(a, b), 0.01) is None
