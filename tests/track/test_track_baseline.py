"""The triangulation baseline (Posada §3.1, Fig. 4): consecutive views against the widest one.

Three poses along a corridor see a door; the first view's bearings are 3° off (a poor early
detection). The paper's "two consecutive poses" triangulate the third frame from the second
(exact), the widest parallax from the first (off). The truth is computed by hand from the
geometry: posts, door frame and the robot pose in it.
"""

import math

import numpy as np
import pytest

from doorbench.records import Detection, Pose2D
from doorbench.track.ekf import EkfParams
from doorbench.track.tracker import TrackerParams, track_sequence

POST0, POST1 = np.array([3.0, 1.5]), np.array([3.0, 2.5])  # post 0 -> 1 counter-clockwise
POSES = (Pose2D(0.0, 0.0, 0.0), Pose2D(1.0, 0.0, 0.0), Pose2D(1.5, 0.0, 0.0))
OFF = math.radians(3.0)  # error of the first view's bearings


def _detection(pose: Pose2D, error: float) -> Detection:
    b = tuple(math.atan2(p[1] - pose.y, p[0] - pose.x) - pose.theta + error for p in (POST0, POST1))
    return Detection(pattern="e", post_present=(True, True), post_bearing=b)


def _last_measurement(ekf: EkfParams) -> Pose2D | None:
    frames = [(i, i, p, [_detection(p, OFF if i == 0 else 0.0)]) for i, p in enumerate(POSES)]
    result = track_sequence(frames, TrackerParams(gate_deg=20.0), ekf)
    last = result.frames[-1].estimates
    return last[0].measurement if last else None


def _robot_in_door_by_hand() -> tuple[float, float, float]:
    # door frame: origin (3, 2), x_D from post 1 to post 0 = (0, -1), y_D = x_D turned +90°
    # = (1, 0). The robot at (1.5, 0) facing +x: offset (-1.5, -2); x = offset . x_D = 2,
    # y = offset . y_D = -1.5; its heading (1, 0) is +90° from x_D.
    return 2.0, -1.5, math.pi / 2


def test_consecutive_triangulates_from_the_previous_pose() -> None:
    z = _last_measurement(EkfParams(baseline="consecutive", min_parallax_deg=5.0))
    assert z is not None
    assert (z.x, z.y, z.theta) == pytest.approx(_robot_in_door_by_hand(), abs=1e-9)


def test_widest_parallax_triangulates_from_the_first_pose() -> None:
    z = _last_measurement(EkfParams(baseline="widest_parallax", min_parallax_deg=5.0))
    assert z is not None
    x, y, _ = _robot_in_door_by_hand()
    assert math.hypot(z.x - x, z.y - y) > 0.1  # the 3° error of the first view shows


def test_the_parallax_gate_still_applies_to_consecutive_views() -> None:
    # the second and third poses see post 0 only 8.1° apart (36.9° -> 45°): under 10°
    assert math.degrees(math.atan2(1.5, 1.5) - math.atan2(1.5, 2.0)) < 10.0
    assert _last_measurement(EkfParams(baseline="consecutive", min_parallax_deg=10.0)) is None
