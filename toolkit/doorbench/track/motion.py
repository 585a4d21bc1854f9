"""The odometry motion model (Thrun, Burgard & Fox 2005, §5.4) used by Posada §3.1, eq. (3).

The relative motion between two odometry poses is three basic motions: a rotation
``delta_rot1``, a straight move ``delta_trans``, a rotation ``delta_rot2``. These three numbers
do not depend on the frame the poses are written in, so the EKF (whose state is the robot pose
in the *door* frame) applies the increment measured in the odometry frame to its own state:
eq. (3) with theta in the door frame.

Noise (Thrun Table 5.6, variance form): the three motions are perturbed independently with
variances ``alpha1 rot1^2 + alpha2 trans^2``, ``alpha3 trans^2 + alpha4 (rot1^2 + rot2^2)`` and
``alpha1 rot2^2 + alpha2 trans^2``; the process covariance is ``V M V^T``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from doorbench.records import Pose2D

# Below this translation (m) the heading of the straight move is undefined: a turn on the spot.
_MIN_TRANSLATION = 1e-9


def wrap(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (float(angle) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class OdometryIncrement:
    """Posada eq. (3) / Thrun §5.4: rotation, straight move, rotation."""

    rot1: float
    trans: float
    rot2: float


def odometry_increment(before: Pose2D, after: Pose2D) -> OdometryIncrement:
    """(delta_rot1, delta_trans, delta_rot2) between two odometry poses (Thrun eq. 5.34-5.36)."""
    dx, dy = after.x - before.x, after.y - before.y
    trans = float(np.hypot(dx, dy))
    turn = wrap(after.theta - before.theta)
    if trans < _MIN_TRANSLATION:
        return OdometryIncrement(0.0, trans, turn)
    rot1 = wrap(np.arctan2(dy, dx) - before.theta)
    return OdometryIncrement(rot1, trans, wrap(turn - rot1))


def relative_pose(before: Pose2D, after: Pose2D) -> Pose2D:
    """Pose ``after`` expressed in the robot frame of ``before`` (the odometry increment)."""
    c, s = np.cos(before.theta), np.sin(before.theta)
    dx, dy = after.x - before.x, after.y - before.y
    return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap(after.theta - before.theta))


def predict(state: np.ndarray, u: OdometryIncrement) -> np.ndarray:
    """Posada eq. (3): the a-priori state (x, y, theta) after the increment ``u``."""
    x, y, th = state
    heading = th + u.rot1
    return np.array(
        [
            x + u.trans * np.cos(heading),
            y + u.trans * np.sin(heading),
            wrap(th + u.rot1 + u.rot2),
        ]
    )


def jacobian_state(state: np.ndarray, u: OdometryIncrement) -> np.ndarray:
    """G = d(eq. 3)/d(x, y, theta)."""
    heading = state[2] + u.rot1
    return np.array(
        [
            [1.0, 0.0, -u.trans * np.sin(heading)],
            [0.0, 1.0, u.trans * np.cos(heading)],
            [0.0, 0.0, 1.0],
        ]
    )


def jacobian_motion(state: np.ndarray, u: OdometryIncrement) -> np.ndarray:
    """V = d(eq. 3)/d(rot1, trans, rot2)."""
    heading = state[2] + u.rot1
    c, s = np.cos(heading), np.sin(heading)
    return np.array(
        [
            [-u.trans * s, c, 0.0],
            [u.trans * c, s, 0.0],
            [1.0, 0.0, 1.0],
        ]
    )


def motion_noise(u: OdometryIncrement, alphas: tuple[float, float, float, float]) -> np.ndarray:
    """M: diagonal covariance of (rot1, trans, rot2) from Thrun's alpha1..alpha4."""
    a1, a2, a3, a4 = alphas
    r1, t, r2 = u.rot1**2, u.trans**2, u.rot2**2
    return np.diag([a1 * r1 + a2 * t, a3 * t + a4 * (r1 + r2), a1 * r2 + a2 * t])


def process_covariance(
    state: np.ndarray, u: OdometryIncrement, alphas: tuple[float, float, float, float]
) -> np.ndarray:
    """Q = V M V^T, the motion noise mapped into the state space."""
    v = jacobian_motion(state, u)
    return v @ motion_noise(u, alphas) @ v.T
