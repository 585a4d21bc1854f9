"""Odometry motion model (Posada eq. 3, Thrun §5.4) against hand computation."""

import math

import numpy as np
import pytest

from doorbench.records import Pose2D
from doorbench.track.motion import (
    OdometryIncrement,
    jacobian_motion,
    jacobian_state,
    motion_noise,
    odometry_increment,
    predict,
    relative_pose,
)


def test_increment_recovers_built_motion():
    # Built by hand: turn 0.5, drive 2, turn 0.2 from (1, 2, 0.3).
    after = Pose2D(1 + 2 * math.cos(0.8), 2 + 2 * math.sin(0.8), 1.0)
    u = odometry_increment(Pose2D(1, 2, 0.3), after)
    assert (u.rot1, u.trans, u.rot2) == pytest.approx((0.5, 2.0, 0.2))


def test_turn_on_the_spot_is_all_rot2():
    u = odometry_increment(Pose2D(1, 1, 3.0), Pose2D(1, 1, -3.0))
    assert (u.rot1, u.trans, u.rot2) == pytest.approx((0.0, 0.0, 2 * math.pi - 6.0))


def test_predict_in_another_frame_equals_composition():
    # The increment measured in the odom frame, applied to a pose in the door frame (eq. 3),
    # equals composing that pose with the robot-frame increment.
    before, after = Pose2D(1, 2, 0.3), Pose2D(1.4, 1.7, -0.4)
    u = odometry_increment(before, after)
    door_state = np.array([-0.5, -2.0, 1.2])
    rel = relative_pose(before, after)
    c, s = math.cos(1.2), math.sin(1.2)
    expected = [-0.5 + c * rel.x - s * rel.y, -2.0 + s * rel.x + c * rel.y, 1.2 + rel.theta]
    assert predict(door_state, u) == pytest.approx(expected)


def test_eq3_by_hand():
    u = OdometryIncrement(0.1, 0.5, -0.3)
    x = predict(np.array([1.0, -1.0, 0.4]), u)
    assert x == pytest.approx([1 + 0.5 * math.cos(0.5), -1 + 0.5 * math.sin(0.5), 0.2])


def _numeric_jacobian(f, x0, eps=1e-6):
    cols = []
    for i in range(len(x0)):
        dx = np.zeros(len(x0))
        dx[i] = eps
        cols.append((f(x0 + dx) - f(x0 - dx)) / (2 * eps))
    return np.column_stack(cols)


def test_jacobians_match_finite_differences():
    state, u = np.array([0.3, -1.2, 2.0]), OdometryIncrement(0.4, 0.7, -0.2)
    g = _numeric_jacobian(lambda s: predict(s, u), state)
    m0 = np.array([0.4, 0.7, -0.2])
    v = _numeric_jacobian(lambda m: predict(state, OdometryIncrement(*m)), m0)
    assert jacobian_state(state, u) == pytest.approx(g, abs=1e-7)
    assert jacobian_motion(state, u) == pytest.approx(v, abs=1e-7)


def test_motion_noise_by_hand():
    m = motion_noise(OdometryIncrement(0.5, 2.0, 0.2), (0.1, 0.2, 0.3, 0.4))
    assert np.diag(m) == pytest.approx([0.825, 1.316, 0.804])
    assert m[0, 1] == m[1, 2] == 0.0
