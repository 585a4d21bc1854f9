"""The unified (sphere) model of a central catadioptric camera (Geyer & Daniilidis 2001; Mei &
Rives 2007), optionally with radial-tangential distortion and skew (Mei & Rives eq. 3-4, as
Kalibr's ``omni-radtan`` and OpenCV's omnidir module calibrate it).

A ray X in the camera frame is put on the unit sphere, Xs = X/|X|, then projected from the
point at distance ``xi`` above the sphere's centre: m = (xs, ys) / (zs + xi); distorted
(:mod:`doorbench.camera.radtan`); then pixel u = fx*mx + skew*my + cx, v = fy*my + cy.
Lifting a pixel back to the sphere has a closed form (Mei & Rives, eq. 6) once the
distortion is undone: Xs = (eta*mx, eta*my, eta - xi), eta = (xi + sqrt(1 + (1 - xi^2) r^2))
/ (1 + r^2), r^2 = mx^2 + my^2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from doorbench.camera import radtan
from doorbench.camera.model import Camera

NO_DISTORTION: radtan.Coefficients = (0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class OmniCamera(Camera):
    """Intrinsics and rig of the omni camera. Lengths in pixels unless named ``_m``.

    Defaults: the simulator's rig at the paper's 388x388 (Posada §4). xi = 0.95, a mirror
    1.20 m above the floor and a usable radius at -44 deg elevation put the lintel (2.05 m)
    of a door 1 m away at 17 % and 3 m away at 28 % of the radius, as §2.2 assumes.
    """

    model: ClassVar[str] = "unified-mei"

    width: int = 388
    height: int = 388
    xi: float = 0.95
    fx: float = 66.02
    fy: float = 66.02
    cx: float = 193.5
    cy: float = 193.5
    radius: float = 186.0  # usable image radius (outer border of the mirror), px
    blind_radius: float = 22.0  # the catadioptric blind centre (camera's own reflection), px
    centre_up: bool = True  # the image centre sees upward (Posada's rig)
    yaw: float = 0.0  # bearing (rad) of the ray seen along the image's +u axis
    mount_height_m: float = 1.20  # single viewpoint above the floor
    skew: float = 0.0  # K[0, 1] (OpenCV omnidir's s)
    distortion: radtan.Coefficients = NO_DISTORTION  # k1, k2, p1, p2 on the normalised plane

    @property
    def centre(self) -> tuple[float, float]:
        return (self.cx, self.cy)

    @property
    def distorted(self) -> bool:
        return self.distortion != NO_DISTORTION or self.skew != 0.0

    def intrinsics(self) -> dict[str, Any]:
        """xi, fx, fy, cx, cy; skew and distortion only where not zero, so an undistorted
        camera's metadata record reads as it did before they existed."""
        out: dict[str, Any] = dict(xi=self.xi, fx=self.fx, fy=self.fy, cx=self.cx, cy=self.cy)
        if self.skew != 0.0:
            out["skew"] = self.skew
        if self.distortion != NO_DISTORTION:
            out["distortion"] = list(self.distortion)
        return out

    def describe(self) -> str:
        extra = f", radtan {list(self.distortion)}" if self.distortion != NO_DISTORTION else ""
        return (
            f"{self.width}x{self.height} unified (Mei) model, xi={self.xi:g}{extra}, "
            f"radius {self.radius:g} px"
        )

    # ---- geometry -----------------------------------------------------------------------
    def _ideal(self, flat: np.ndarray) -> np.ndarray:
        """Pixels with skew and distortion undone: fx*m + c of the undistorted point m."""
        my = (flat[:, 1] - self.cy) / self.fy
        mx = (flat[:, 0] - self.cx - self.skew * my) / self.fx
        m = radtan.undistort(np.stack([mx, my], axis=-1), self.distortion)
        return np.stack([self.fx * m[:, 0] + self.cx, self.fy * m[:, 1] + self.cy], axis=-1)

    def _lift_rig(self, uv: np.ndarray, centre_up: bool, yaw: float) -> np.ndarray:
        uv = np.asarray(uv, dtype=float)
        flat = np.ascontiguousarray(uv.reshape(-1, 2))
        if self.distorted:
            flat = self._ideal(flat)
        c, s = np.cos(yaw), np.sin(yaw)
        k = 1.0 - self.xi**2
        rays = _lift(flat, self.cx, self.cy, self.fx, self.fy, self.xi, k, centre_up, c, s)
        return rays.reshape(*uv.shape[:-1], 3)

    def lift(self, uv: np.ndarray) -> np.ndarray:
        return self._lift_rig(uv, True, 0.0)

    def pixel_to_ray(self, uv: np.ndarray) -> np.ndarray:
        """Unit rays (robot frame) of pixels ``uv[..., 2]``, in closed form, the rig's turn
        included (compiled: the detector lifts a few hundred points per frame, and numpy's
        dozen passes over them cost more than the arithmetic)."""
        return self._lift_rig(uv, self.centre_up, self.yaw)

    def project(self, v: np.ndarray) -> np.ndarray:
        n = np.linalg.norm(v, axis=-1)
        xs, ys, zs = v[..., 0] / n, v[..., 1] / n, v[..., 2] / n
        d = zs + self.xi
        if not self.distorted:
            return np.stack([self.fx * xs / d + self.cx, self.fy * ys / d + self.cy], axis=-1)
        md = radtan.distort(np.stack([xs / d, ys / d], axis=-1), self.distortion)
        u = self.fx * md[..., 0] + self.skew * md[..., 1] + self.cx
        return np.stack([u, self.fy * md[..., 1] + self.cy], axis=-1)

    def radius_of_elevation(self, elevation: np.ndarray | float) -> np.ndarray:
        """Image radius (px, along +u) at which rays of this elevation land; closed form
        for an undistorted camera."""
        if self.distorted:
            return super().radius_of_elevation(elevation)
        e = np.asarray(elevation, dtype=float)
        zs = np.sin(e) if self.centre_up else -np.sin(e)
        return self.fx * np.cos(e) / (zs + self.xi)

    @classmethod
    def fitted(cls, width: int = 388, height: int | None = None, **kw: float) -> OmniCamera:
        """The default rig scaled to an image of another size (same field of view)."""
        height = width if height is None else height
        base = cls()
        s = min(width, height) / min(base.width, base.height)
        return cls(
            width=width,
            height=height,
            fx=base.fx * s,
            fy=base.fy * s,
            cx=(width - 1) / 2.0,
            cy=(height - 1) / 2.0,
            radius=base.radius * s,
            blind_radius=base.blind_radius * s,
            **kw,  # type: ignore[arg-type]
        )


@njit(cache=True)
def _lift(uv, cx, cy, fx, fy, xi, one_minus_xi2, centre_up, cos_yaw, sin_yaw):  # type: ignore[no-untyped-def]
    """Mei & Rives' closed-form lift (eq. 6) of (n, 2) undistorted pixels to (n, 3) unit rays
    on the sphere, then into the robot frame (flipped if the centre sees down, turned by
    yaw): :meth:`Camera.to_robot` fused in. Only + - * / and sqrt, in numpy's order of
    operations, so it gives the same bits as the formula written out in numpy."""
    out = np.empty((uv.shape[0], 3))
    for i in range(uv.shape[0]):
        mx = (uv[i, 0] - cx) / fx
        my = (uv[i, 1] - cy) / fy
        r2 = mx * mx + my * my
        eta = (xi + np.sqrt(1.0 + one_minus_xi2 * r2)) / (1.0 + r2)
        x, y, z = eta * mx, eta * my, eta - xi
        if not centre_up:
            y, z = -y, -z
        out[i, 0] = cos_yaw * x - sin_yaw * y
        out[i, 1] = sin_yaw * x + cos_yaw * y
        out[i, 2] = z
    return out
