"""Scaramuzza's polynomial model of a central omni camera, as the OCamCalib toolbox calibrates
it (Scaramuzza, Martinelli & Siegwart 2006; the toolbox's ``cam2world`` / ``world2cam``).

A pixel (row, col) is first made "ideal" by the inverse of the affine stretch [c d; e 1] about
the centre (xc, yc): (x, y) = A^-1 (row - xc, col - yc). Its ray is then (x, y, f(rho)) with
rho = |(x, y)| and f the DIRECT polynomial ``pol`` (a0 + a1 rho + a2 rho^2 + ..., a1 = 0;
a0 < 0: in OCamCalib's frame the centre sees -z). Back: ``world2cam`` evaluates the INVERSE
polynomial ``invpol`` of theta = atan(z / |(x, y)|) to get rho. ``invpol`` is only a fit of
the inverse (its error is often a tenth of a pixel), so doorbench takes it as the start of
Newton's method on f(rho) = rho tan(theta): projection is then the exact inverse of the lift.

OCamCalib's pixel coordinates are (row, column), 0-based in ``calib_results.txt`` (its
exporter writes xc-1, yc-1); doorbench's are (u = column, v = row). Its camera frame (row,
col, z) is doorbench's (v, u, -z): a proper rotation, so image handedness is kept.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar

import numpy as np
from numpy.polynomial import polynomial as P

from doorbench.camera.model import Camera


@dataclass(frozen=True)
class ScaramuzzaCamera(Camera):
    """OCamCalib's intrinsics (``pol``, ``invpol`` ascending as in calib_results.txt; centre
    ``xc`` row, ``yc`` column; affine ``c d e``) and the rig. Lengths in pixels."""

    model: ClassVar[str] = "scaramuzza"

    pol: tuple[float, ...]
    invpol: tuple[float, ...]
    xc: float  # centre row
    yc: float  # centre column
    width: int
    height: int
    c: float = 1.0
    d: float = 0.0
    e: float = 0.0
    radius: float = 0.0
    blind_radius: float = 0.0
    centre_up: bool = True
    yaw: float = 0.0
    mount_height_m: float = 1.20

    @property
    def centre(self) -> tuple[float, float]:
        return (self.yc, self.xc)

    def intrinsics(self) -> dict[str, Any]:
        return dict(
            pol=list(self.pol), invpol=list(self.invpol), xc=self.xc, yc=self.yc,
            c=self.c, d=self.d, e=self.e,
        )  # fmt: skip

    def describe(self) -> str:
        return (
            f"{self.width}x{self.height} Scaramuzza (OCamCalib) polynomial model, degree "
            f"{len(self.pol) - 1}, radius {self.radius:g} px"
        )

    def lift(self, uv: np.ndarray) -> np.ndarray:
        """OCamCalib's cam2world, in doorbench's camera frame."""
        uv = np.asarray(uv, dtype=float)
        du, dv = uv[..., 0] - self.yc, uv[..., 1] - self.xc
        inv_det = 1.0 / (self.c - self.d * self.e)
        x = inv_det * (dv - self.d * du)  # along the rows
        y = inv_det * (-self.e * dv + self.c * du)  # along the columns
        z = P.polyval(np.hypot(x, y), self.pol)
        return np.stack([y, x, -z], axis=-1)

    def project(self, v: np.ndarray) -> np.ndarray:
        """OCamCalib's world2cam (rho from ``invpol``), refined by Newton's method on the
        direct polynomial; NaN where it does not converge (rays the calibration never saw)."""
        row, col, z = v[..., 1], v[..., 0], -v[..., 2]
        norm = np.hypot(row, col)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = z / norm  # tan(theta)
            if self.invpol:
                rho = P.polyval(np.arctan(t), self.invpol)
            else:
                rho = np.interp(np.arctan(t), *self._theta_table, left=np.nan, right=np.nan)
            dpol = P.polyder(self.pol)
            for _ in range(30):
                step = (P.polyval(rho, self.pol) - rho * t) / (P.polyval(rho, dpol) - t)
                rho = rho - step
                if not np.nanmax(np.abs(step), initial=0.0) > 1e-10:
                    break
            ok = np.abs(P.polyval(rho, self.pol) - rho * t) <= 1e-7 * np.maximum(1.0, rho)
            rho = np.where(ok & (rho >= 0.0), rho, np.nan)
            x = np.where(norm > 0.0, row * rho / norm, 0.0)
            y = np.where(norm > 0.0, col * rho / norm, 0.0)
        r = x * self.c + y * self.d + self.xc
        c = x * self.e + y + self.yc
        return np.stack([c, r], axis=-1)

    @cached_property
    def _theta_table(self) -> tuple[np.ndarray, np.ndarray]:
        """theta(rho) over the image, up to where it stops rising: Newton's start when the
        file has no ``invpol``."""
        rho = np.linspace(1e-9, float(np.hypot(self.width, self.height)), 4000)
        theta = np.arctan(P.polyval(rho, self.pol) / rho)
        stop = np.flatnonzero(np.diff(theta) <= 0)
        n = stop[0] + 1 if len(stop) else len(rho)
        return theta[:n], rho[:n]


def fitted_to(camera: Camera, degree: int = 4, invpol_degree: int = 12) -> ScaramuzzaCamera:
    """A polynomial camera that sees as ``camera`` does: ``pol`` (a1 = 0, as OCamCalib fits
    it) fitted by least squares to ``camera``'s lift along the image's +u axis over the
    usable radius, ``invpol`` to its inverse; same centre, image size and rig."""
    cx, cy = camera.centre
    r = np.linspace(0.0, camera.radius, 2001)[1:]
    ray = camera.lift(np.stack([cx + r, np.full_like(r, cy)], axis=-1))
    f = -r * ray[:, 2] / ray[:, 0]  # doorbench's (x, 0, z) is OCamCalib's (0, rho, f(rho))
    s = camera.radius  # fit in rho / radius, for conditioning
    powers = [0, *range(2, degree + 1)]
    basis = np.stack([(r / s) ** k for k in powers], axis=-1)
    coef, *_ = np.linalg.lstsq(basis, f, rcond=None)
    pol = np.zeros(degree + 1)
    pol[powers] = coef / s ** np.array(powers, float)
    rho = np.linspace(0.0, 1.2 * camera.radius, 2000)[1:]
    theta = np.arctan(P.polyval(rho, pol) / rho)
    invpol = P.polyfit(theta, rho, invpol_degree)
    return ScaramuzzaCamera(
        pol=tuple(float(a) for a in pol),
        invpol=tuple(float(a) for a in invpol),
        xc=cy,
        yc=cx,
        **{k: v for k, v in camera.rig.given().items()},
    )
