"""Wheel odometry with drift: the true motion between frames, perturbed by the odometry
motion model's noise (Thrun, Burgard & Fox 2005, Table 5.6 ``sample_motion_model_odometry``),
the model Posada §3.1 predicts with (eq. 3), and integrated from the true start pose.

The increment and its noise covariance are ``doorbench.track.motion``'s, so the simulator
draws exactly the noise the tracker's EKF assumes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from doorbench.records import Pose2D
from doorbench.track.motion import OdometryIncrement, motion_noise, odometry_increment, predict


@dataclass(frozen=True)
class OdometryParams:
    # Thrun Table 5.6 alpha1..alpha4 (variance form: rad^2/rad^2, rad^2/m^2, m^2/m^2, m^2/rad^2).
    # Not given by Posada §3.1; chosen for a Pioneer 3DX on linoleum: ~5 % range, ~4 deg per 25 m.
    alphas: tuple[float, float, float, float] = (0.01, 0.002, 0.0025, 0.001)


def drift_step(
    odom: Pose2D, before: Pose2D, after: Pose2D, params: OdometryParams, rng: np.random.Generator
) -> Pose2D:
    """The odometry pose after the true motion ``before`` -> ``after``, from ``odom``: one
    noisy increment (a closed loop draws them as it moves)."""
    u = odometry_increment(before, after)
    sd = np.sqrt(np.diag(motion_noise(u, params.alphas)))
    n = rng.standard_normal(3) * sd
    state = np.array([odom.x, odom.y, odom.theta])
    state = predict(state, OdometryIncrement(u.rot1 + n[0], u.trans + n[1], u.rot2 + n[2]))
    return Pose2D(float(state[0]), float(state[1]), float(state[2]))


def drift(
    true_poses: Sequence[Pose2D], params: OdometryParams, rng: np.random.Generator
) -> list[Pose2D]:
    """Odometry poses for a run of true poses (the first one is where odometry starts)."""
    if not true_poses:
        return []
    odom = [true_poses[0]]
    for before, after in zip(true_poses[:-1], true_poses[1:], strict=True):
        odom.append(drift_step(odom[-1], before, after, params, rng))
    return odom
