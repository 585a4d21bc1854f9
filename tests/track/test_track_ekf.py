"""The §3.1 EKF on a synthetic corridor approach with noisy bearings and odometry."""

import math

import numpy as np
import pytest

from doorbench.records import Pose2D
from doorbench.track.ekf import DoorEkf, EkfParams
from doorbench.track.motion import OdometryIncrement, odometry_increment, relative_pose
from doorbench.track.triangulation import triangulate_door

POSTS = (np.array([3.45, 1.5]), np.array([2.55, 1.5]))  # x_D = world +x, centre (3, 1.5)


def truth_in_door(p: Pose2D) -> np.ndarray:
    return np.array([p.x - 3.0, p.y - 1.5, p.theta])


def test_converges_to_true_pose():
    rng = np.random.default_rng(7)
    n, baseline = 200, 60
    true = [Pose2D(0.015 * i, 0.002 * i, 0.05 * math.sin(i / 30)) for i in range(n)]
    odom = [true[0]]
    for a, b in zip(true, true[1:], strict=False):  # noisy odometry, integrated
        rel = relative_pose(a, b)
        o = odom[-1]
        dx, dy = rel.x * (1 + rng.normal(0, 0.02)), rel.y
        c, s = math.cos(o.theta), math.sin(o.theta)
        odom.append(
            Pose2D(
                o.x + c * dx - s * dy,
                o.y + s * dx + c * dy,
                o.theta + rel.theta + rng.normal(0, 0.002),
            )
        )
    bearings = [
        tuple(
            math.atan2(p[1] - t.y, p[0] - t.x) - t.theta + rng.normal(0, math.radians(0.3))
            for p in POSTS
        )
        for t in true
    ]
    params = EkfParams()
    ekf, raw_err, errors = None, [], []
    for i in range(baseline, n):
        if ekf is not None:
            ekf = ekf.predicted(odometry_increment(odom[i - 1], odom[i]))
        tri = triangulate_door(
            bearings[i - baseline],
            bearings[i],
            relative_pose(odom[i - baseline], odom[i]),
            params.min_parallax,
        )
        if tri is None:
            continue
        raw_err.append(np.linalg.norm(np.array([tri.z.x, tri.z.y]) - truth_in_door(true[i])[:2]))
        ekf = DoorEkf.initial(tri.z, params) if ekf is None else ekf.corrected(tri.z)
        err = np.array([ekf.pose.x, ekf.pose.y]) - truth_in_door(true[i])[:2]
        errors.append(np.linalg.norm(err))
    assert ekf is not None
    final = truth_in_door(true[-1])
    assert [ekf.pose.x, ekf.pose.y] == pytest.approx(final[:2], abs=0.1)
    assert ekf.pose.theta == pytest.approx(final[2], abs=math.radians(3))
    # once settled it stays within 10 cm, and it is smoother than the raw triangulations
    last = 3 * len(errors) // 4
    assert max(errors[last:]) < 0.1
    assert np.std(np.diff(errors[last:])) < 0.2 * np.std(np.diff(raw_err[last:]))
    # the covariance shrinks from its start (the measurement noise)
    assert np.all(np.diag(ekf.covariance) < 0.2 * np.array(params.measurement_noise))


def test_correction_wraps_the_angle_innovation():
    ekf = DoorEkf.initial(Pose2D(0.0, -1.0, math.pi - 0.05), EkfParams())
    after = ekf.corrected(Pose2D(0.0, -1.0, -math.pi + 0.05))
    # the estimate moves across +-pi by a small step, not through zero
    assert abs(abs(after.pose.theta) - math.pi) < 0.05


def test_gain_matches_scalar_kalman_by_hand():
    # P = R = diag(1, 1, 0.5): K = 1/2, so the posterior is the mean and P halves.
    ekf = DoorEkf.initial(Pose2D(0.0, 0.0, 0.0), EkfParams())
    after = ekf.corrected(Pose2D(1.0, -2.0, 0.4))
    assert after.mean == pytest.approx([0.5, -1.0, 0.2])
    assert np.diag(after.covariance) == pytest.approx([0.5, 0.5, 0.25])


def _motion_model(state: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Posada eq. (3) / Thrun et al. Table 5.6: rotate rot1, move trans, rotate rot2."""
    x, y, th = state
    r1, t, r2 = u
    return np.array([x + t * math.cos(th + r1), y + t * math.sin(th + r1), th + r1 + r2])


def _numeric_jacobian(f, x: np.ndarray, h: float = 1e-6) -> np.ndarray:  # type: ignore[no-untyped-def]
    cols = []
    for k in range(len(x)):
        dx = np.zeros(len(x))
        dx[k] = h
        cols.append((f(x + dx) - f(x - dx)) / (2 * h))
    return np.stack(cols, axis=1)


def test_prediction_covariance_is_the_textbook_ekf_step() -> None:
    """P^- = G P G^T + V M V^T (Thrun et al. 2005, Table 5.6 / EKF localisation; Posada §3.1)
    with G and V differentiated numerically from eq. (3) and M Thrun's variances of the
    three motions; a full (correlated) P so every term counts."""
    alphas = (0.05, 0.01, 0.02, 0.004)
    params = EkfParams(motion_alphas=alphas)
    mean = np.array([-1.3, -0.9, 0.7])
    a = np.array([[0.4, 0.1, -0.05], [0.0, 0.3, 0.08], [0.0, 0.0, 0.2]])
    cov = a @ a.T
    u = np.array([0.3, 0.25, -0.1])
    g = _numeric_jacobian(lambda s: _motion_model(s, u), mean)
    v = _numeric_jacobian(lambda w: _motion_model(mean, w), u)
    a1, a2, a3, a4 = alphas
    r1, t, r2 = u
    m = np.diag([a1 * r1**2 + a2 * t**2, a3 * t**2 + a4 * (r1**2 + r2**2), a1 * r2**2 + a2 * t**2])
    want = g @ cov @ g.T + v @ m @ v.T
    got = DoorEkf(mean, cov, params).predicted(OdometryIncrement(*u))
    assert got.mean == pytest.approx(_motion_model(mean, u), abs=1e-12)
    assert got.covariance == pytest.approx(want, abs=1e-8)
    assert np.allclose(got.covariance, got.covariance.T)


def test_general_correction_is_the_textbook_kalman_update() -> None:
    """Posada eq. (8) with H = I (Thrun Table 3.3): K = P (P + R)^-1, mu + K (z - mu),
    P+ = (I - K) P, for a correlated P unlike R, and an innovation that wraps across pi."""
    params = EkfParams(measurement_noise=(0.2, 0.5, 0.05))
    mean = np.array([0.4, -1.1, 3.0])
    a = np.array([[0.5, 0.2, 0.1], [0.0, 0.4, -0.1], [0.0, 0.0, 0.3]])
    cov = a @ a.T
    z = Pose2D(0.1, -1.3, -3.1)  # 0.18 rad from 3.0 the short way, across pi
    r = np.diag(params.measurement_noise)
    k = cov @ np.linalg.inv(cov + r)
    innovation = np.array([z.x, z.y, z.theta]) - mean
    innovation[2] = (innovation[2] + math.pi) % (2 * math.pi) - math.pi
    want_mean = mean + k @ innovation
    want_mean[2] = (want_mean[2] + math.pi) % (2 * math.pi) - math.pi
    want_cov = (np.eye(3) - k) @ cov
    got = DoorEkf(mean, cov, params).corrected(z)
    assert got.mean == pytest.approx(want_mean, abs=1e-12)
    assert got.covariance == pytest.approx(want_cov, abs=1e-12)
    assert np.linalg.det(got.covariance) < np.linalg.det(cov)  # information gained
