"""Radial-tangential ("radtan", plumb-bob) distortion on the normalised image plane, as Kalibr
(``distortion_model: radtan``, coefficients k1 k2 r1 r2) and OpenCV's omnidir module (D = k1
k2 p1 p2) apply it after the unified model's projection (Mei & Rives 2007, eq. 3):

    xd = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2)
    yd = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y,   r^2 = x^2 + y^2.

It has no closed-form inverse: :func:`undistort` solves it by Newton's method.
"""

from __future__ import annotations

import numpy as np

from doorbench.errors import DoorbenchError

Coefficients = tuple[float, float, float, float]  # k1, k2, p1, p2


def distort(m: np.ndarray, k: Coefficients) -> np.ndarray:
    """Distorted normalised points of undistorted ones ``m[..., 2]``."""
    k1, k2, p1, p2 = k
    x, y = m[..., 0], m[..., 1]
    r2 = x * x + y * y
    radial = 1.0 + k1 * r2 + k2 * r2 * r2
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    return np.stack([xd, yd], axis=-1)


def undistort(
    md: np.ndarray, k: Coefficients, tol: float = 1e-13, max_iter: int = 30
) -> np.ndarray:
    """Undistorted normalised points whose distortion is ``md[..., 2]`` (Newton's method from
    the distorted point; converges in a few steps for calibrated lenses). Points where it
    does not converge (outside the region the distortion is invertible in) are NaN."""
    k1, k2, p1, p2 = k
    m = np.array(md, dtype=float, copy=True)
    for _ in range(max_iter):
        x, y = m[..., 0], m[..., 1]
        r2 = x * x + y * y
        radial = 1.0 + k1 * r2 + k2 * r2 * r2
        d_radial = 2.0 * (k1 + 2.0 * k2 * r2)  # d radial / d(x or y), over x or y
        res = distort(m, k) - md
        a = radial + x * x * d_radial + 2.0 * p1 * y + 6.0 * p2 * x  # d xd / dx
        b = x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y  # d xd / dy = d yd / dx
        d = radial + y * y * d_radial + 6.0 * p1 * y + 2.0 * p2 * x  # d yd / dy
        det = a * d - b * b
        step_x = (d * res[..., 0] - b * res[..., 1]) / det
        step_y = (a * res[..., 1] - b * res[..., 0]) / det
        m[..., 0] -= step_x
        m[..., 1] -= step_y
        if not np.nanmax(np.abs(res), initial=0.0) > tol:
            break
    bad = ~(np.abs(distort(m, k) - md).max(axis=-1, initial=0.0) <= 1e-9)
    m[bad] = np.nan
    return m


def check(k: object, where: str) -> Coefficients:
    """Four finite coefficients, or a clear error naming ``where``."""
    try:
        values = tuple(float(v) for v in k)  # type: ignore[attr-defined]
    except (TypeError, ValueError) as exc:
        raise DoorbenchError(f"{where}: radtan coefficients must be 4 numbers ({exc})") from exc
    if len(values) != 4 or not all(np.isfinite(values)):
        raise DoorbenchError(f"{where}: radtan coefficients must be 4 finite numbers, got {k}")
    return values  # type: ignore[return-value]
