"""The controller's door following against posts the tests place: which door it follows, and
the posts it carries by odometry once the EKF is dropped (Posada §3.2)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from doorbench.records import Detection, Pose2D
from doorbench.track.servo import servo_command
from doorbench.track.triangulation import door_from_posts
from doorbench.traverse.controller import Controller, DoorView, door_line, on_line
from doorbench.traverse.params import FollowParams, TraverseParams

P = TraverseParams()


def _robot_frame(odom: Pose2D, point: np.ndarray) -> np.ndarray:
    c, s = math.cos(odom.theta), math.sin(odom.theta)
    d = point - np.array([odom.x, odom.y])
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def _view(id_: int, odom: Pose2D, p0: np.ndarray, p1: np.ndarray, detected: bool) -> DoorView:
    """A view of the door with posts p0, p1 (odometry frame, p0 -> p1 counter-clockwise)."""
    r0, r1 = _robot_frame(odom, p0), _robot_frame(odom, p1)
    bearings = (math.atan2(r0[1], r0[0]), math.atan2(r1[1], r1[0]))
    det = Detection("d", (True, True), bearings) if detected else None
    return DoorView(id_, bearings, None, door_from_posts(r0, r1).z, det)


def test_door_line_and_rays_give_back_the_posts() -> None:
    odom = Pose2D(0.7, -0.2, 0.3)
    p0, p1 = np.array([2.4, 1.0]), np.array([1.6, 1.0])  # a door in the left wall y = 1
    view = _view(0, odom, p0, p1, True)
    assert view.estimate is not None
    centre, direction = door_line(view.estimate, odom)
    assert centre == pytest.approx([2.0, 1.0])
    assert math.sin(direction) == pytest.approx(0.0, abs=1e-12)  # along the wall
    for post, bearing in zip((p0, p1), view.post_bearing, strict=True):
        assert on_line(odom, bearing, (centre, direction), 0.1) == pytest.approx(post)
    # a ray along the line meets it nowhere usable
    assert on_line(Pose2D(0.0, 1.0, 0.0), 0.0, (centre, direction), 0.1) is None


def test_the_corridors_end_wall_is_not_followed() -> None:
    """Both have EKF estimates and both are on the left; only the side-wall door is taken."""
    odom = Pose2D(1.0, -0.3, 0.0)
    side = _view(1, odom, np.array([2.9, 1.0]), np.array([2.1, 1.0]), True)
    # the end wall behind: its corners (x = 0, y = +-1) seen counter-clockwise, from the left
    # corner to the right one; its centre is behind on the left, 0.3 m to go along it
    end = _view(2, odom, np.array([0.0, 1.0]), np.array([0.0, -1.0]), True)
    ctl = Controller(P, "left")
    ctl.step([end, side], odom, lambda d: "open")
    assert ctl.followed == 1
    # any orientation allowed, the end wall is the nearest door ahead on the left
    anything = dataclasses.replace(P, follow=FollowParams(wall_parallel_deg=90.0))
    ctl = Controller(anything, "left")
    ctl.step([end, side], odom, lambda d: "open")
    assert ctl.followed == 2


def test_posts_are_carried_by_odometry_when_detections_drop_out() -> None:
    """Facing a door 1 m ahead, the posts are placed from the EKF line; with no view at all
    later, the servo steers by the carried posts as a perfect detector would."""
    p0, p1 = np.array([1.0, -0.45]), np.array([1.0, 0.45])
    odom = Pose2D(0.0, 0.05, 0.0)
    ctl = Controller(P, "left", phase="check")
    verdicts: list[Detection] = []

    def check(det: Detection) -> str:
        verdicts.append(det)
        return "open"

    ctl.step([_view(7, odom, p0, p1, True)], odom, check)
    assert ctl.phase == "traverse" and ctl.followed == 7
    later = Pose2D(0.3, 0.02, 0.1)
    v, w = ctl.step([], later, check)
    truth = _view(7, later, p0, p1, True).post_bearing
    assert (v, w) == pytest.approx(servo_command(truth, (0.0, 0.0), P.servo))
    # another hypothesis (a leaf edge between the posts) is not switched to
    leaf = _view(9, later, p0, np.array([1.0, 0.0]), True)
    assert ctl.step([leaf], later, check) == pytest.approx((v, w))
    assert ctl.followed == 7


def test_check_falls_back_to_the_carried_posts() -> None:
    """No detection with both posts after the turn: after check_frames the region between
    the carried posts is checked."""
    p0, p1 = np.array([1.2, -0.4]), np.array([1.2, 0.4])
    odom = Pose2D(0.0, 0.0, 0.0)
    ctl = Controller(P, "left")
    ctl.phase = "check"
    ctl._remember(_view(3, odom, p0, p1, True), odom)  # placed during the approach
    seen: list[Detection] = []
    for _ in range(P.approach.check_frames):
        ctl.step([], odom, lambda d: seen.append(d) or "open")
    assert ctl.phase == "traverse" and len(seen) == 1
    expected = _view(3, odom, p0, p1, True).post_bearing
    assert seen[0].post_bearing == pytest.approx(expected)
