"""The door localisation EKF of Posada §3.1: the robot pose (x, y, theta) in the door frame.

Prediction is the odometry motion model, eq. (3) (:mod:`doorbench.track.motion`); the
measurement z_t is the robot pose in the door frame triangulated from the post bearings,
eqs. (4)-(7) (:mod:`doorbench.track.triangulation`). Since z_t is the full state, H = I and
the correction is eq. (8) with the angle of the innovation wrapped. The filter starts from
the first z_t, i.e. from the first two consecutive measurements of the post bearings (§3.1,
last sentence). Door-frame conventions: see :mod:`doorbench.track.triangulation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from doorbench.params import NonNegative, Positive, PositiveInt
from doorbench.records import Pose2D
from doorbench.track.motion import (
    OdometryIncrement,
    jacobian_state,
    predict,
    process_covariance,
    wrap,
)
from doorbench.track.triangulation import as_vector


@dataclass(frozen=True)
class EkfParams:
    # sigma_x^2 (m^2), sigma_y^2 (m^2), sigma_theta^2 (rad^2) of z_t  # Posada §3.1
    measurement_noise: tuple[Positive, Positive, Positive] = (1.0, 1.0, 0.5)
    # Thrun et al. 2005 §5.4 alpha1..alpha4 (variance form, Table 5.6: rad^2/rad^2, rad^2/m^2,
    # m^2/m^2, m^2/rad^2). Posada §3.1 uses the model but gives no values. Not the simulator's
    # own noise (sim.odometry.OdometryParams, which would tell the filter the truth): the
    # documented estimate ROS amcl and Nav2 AMCL ship for the same "diff" model (alpha1..4 =
    # 0.2 each, the values Pioneer-class robots run amcl with when not calibrated).
    motion_alphas: tuple[NonNegative, NonNegative, NonNegative, NonNegative] = (
        0.2,
        0.2,
        0.2,
        0.2,
    )
    # Initial covariance diagonal; None = the measurement noise, since the filter starts from
    # one measurement (Posada §3.1, last sentence).
    initial_covariance: tuple[Positive, Positive, Positive] | None = None
    # Which earlier view of a post eq. (5) triangulates the current one against. Posada §3.1
    # (Fig. 4): "two consecutive poses", the filter started from "the first two consecutive
    # measurements": "consecutive" = the post's previous view. "widest_parallax" (ours): the
    # earlier view, among the last max_baseline_frames, farthest from parallel; consecutive
    # frames at 20 Hz (§4) barely move the robot, and the range error grows as
    # 1/sin(parallax). Default: ours, it measures better (README, "Paper readings chosen").
    baseline: Literal["consecutive", "widest_parallax"] = "widest_parallax"
    # Triangulation (eq. 5) is refused when the two rays to a post are closer than this to
    # parallel (deg; 0: only exactly parallel rays). Not in the paper; with the paper's fixed
    # R, poor early z_t bias the filter for long, so the default is strict (ours, chosen on a
    # synthetic corridor run; tune it).
    min_parallax_deg: NonNegative = 10.0
    # How many earlier views of a post the tracker keeps to find that baseline (ours; longer
    # windows admit earlier, farther and drift-laden z_t).
    max_baseline_frames: PositiveInt = 60

    def __post_init__(self) -> None:
        if min(self.measurement_noise) <= 0.0:
            raise ValueError("measurement_noise must be positive variances")
        if min(self.motion_alphas) < 0.0:
            raise ValueError("motion_alphas must be >= 0")
        if self.initial_covariance is not None and min(self.initial_covariance) <= 0.0:
            raise ValueError("initial_covariance must be positive variances")
        if not 0.0 <= self.min_parallax_deg < 90.0:
            raise ValueError("min_parallax_deg must be in [0, 90)")
        if self.max_baseline_frames < 1:
            raise ValueError("max_baseline_frames must be >= 1")

    @property
    def min_parallax(self) -> float:
        return math.radians(self.min_parallax_deg)


@dataclass(frozen=True)
class DoorEkf:
    """One filter state (immutable): mean (x, y, theta) and its 3x3 covariance."""

    mean: np.ndarray
    covariance: np.ndarray
    params: EkfParams

    @classmethod
    def initial(cls, z: Pose2D, params: EkfParams) -> DoorEkf:
        """Start from the first measurement z_t (two consecutive views of the posts)."""
        diag = params.initial_covariance or params.measurement_noise
        return cls(as_vector(z), np.diag(np.asarray(diag, float)), params)

    @property
    def pose(self) -> Pose2D:
        return Pose2D(float(self.mean[0]), float(self.mean[1]), float(self.mean[2]))

    def predicted(self, u: OdometryIncrement) -> DoorEkf:
        """A-priori estimate, eq. (3), P^- = G P G^T + V M V^T."""
        g = jacobian_state(self.mean, u)
        q = process_covariance(self.mean, u, self.params.motion_alphas)
        cov = g @ self.covariance @ g.T + q
        return DoorEkf(predict(self.mean, u), cov, self.params)

    def corrected(self, z: Pose2D) -> DoorEkf:
        """A-posteriori estimate, eq. (8) with H = I and a wrapped angle innovation."""
        r = np.diag(np.asarray(self.params.measurement_noise, float))
        innovation = as_vector(z) - self.mean
        innovation[2] = wrap(innovation[2])
        gain = self.covariance @ np.linalg.inv(self.covariance + r)
        mean = self.mean + gain @ innovation
        mean[2] = wrap(mean[2])
        i_k = np.eye(3) - gain
        cov = i_k @ self.covariance @ i_k.T + gain @ r @ gain.T  # Joseph form: stays symmetric
        return DoorEkf(mean, cov, self.params)
