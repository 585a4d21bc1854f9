"""The unified (sphere) model of a central catadioptric camera (Geyer & Daniilidis 2001; Mei &
Rives 2007), with the axis vertical.

A ray X in the camera frame is put on the unit sphere, Xs = X/|X|, then projected from the
point at distance ``xi`` above the sphere's centre: m = (xs, ys) / (zs + xi); then pixel
u = fx*mx + cx, v = fy*my + cy. Lifting a pixel back to the sphere has a closed form (Mei &
Rives, eq. 6):  Xs = (eta*mx, eta*my, eta - xi), eta = (xi + sqrt(1 + (1 - xi^2) r^2)) /
(1 + r^2), r^2 = mx^2 + my^2.

Frames. The *robot* frame has x forward, y left, z up. The camera axis is vertical; the rig
says which end of it the image centre sees (``centre_up``) and how the image is turned about
it (``yaw``: the bearing seen along the image's +u axis). So a vertical world line images as
a radial line through (cx, cy), and a pixel's angle about the centre gives the bearing of its
ray. In Posada's rig the centre sees upward: lintels lie nearer the centre than the posts'
feet, and the paper's radius thresholds (§2.2, 17-28 % of the radius) assume it.

All functions are vectorised over numpy arrays of any shape (last axis = coordinates).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields

import numpy as np
from numba import njit

from doorbench.errors import DoorbenchError


@dataclass(frozen=True)
class OmniCamera:
    """Intrinsics and rig of the omni camera. Lengths in pixels unless named ``_m``.

    Defaults: the simulator's rig at the paper's 388x388 (Posada §4). xi = 0.95, a mirror
    1.20 m above the floor and a usable radius at -44 deg elevation put the lintel (2.05 m)
    of a door 1 m away at 17 % and 3 m away at 28 % of the radius, as §2.2 assumes.
    """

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

    # ---- geometry -----------------------------------------------------------------------
    def _to_camera(self, v: np.ndarray) -> np.ndarray:
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        x, y = c * x + s * y, -s * x + c * y
        if not self.centre_up:
            y, z = -y, -z
        return np.stack([x, y, z], axis=-1)

    def pixel_to_ray(self, uv: np.ndarray) -> np.ndarray:
        """Unit rays (robot frame) of pixels ``uv[..., 2]``, in closed form (compiled: the
        detector lifts a few hundred points per frame, and numpy's dozen passes over them
        cost more than the arithmetic)."""
        uv = np.asarray(uv, dtype=float)
        flat = np.ascontiguousarray(uv.reshape(-1, 2))
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        k = 1.0 - self.xi**2
        rays = _lift(flat, self.cx, self.cy, self.fx, self.fy, self.xi, k, self.centre_up, c, s)
        return rays.reshape(*uv.shape[:-1], 3)

    def ray_to_pixel(self, rays: np.ndarray) -> np.ndarray:
        """Pixels of rays or points ``rays[..., 3]`` (robot frame, from the viewpoint)."""
        v = self._to_camera(np.asarray(rays, dtype=float))
        n = np.linalg.norm(v, axis=-1)
        xs, ys, zs = v[..., 0] / n, v[..., 1] / n, v[..., 2] / n
        d = zs + self.xi
        return np.stack([self.fx * xs / d + self.cx, self.fy * ys / d + self.cy], axis=-1)

    def point_to_pixel(self, p_robot: np.ndarray) -> np.ndarray:
        """Pixels of 3-D points in the robot frame with z measured from the floor."""
        p = np.array(p_robot, dtype=float, copy=True)
        p[..., 2] -= self.mount_height_m
        return self.ray_to_pixel(p)

    def bearing(self, uv: np.ndarray) -> np.ndarray:
        """Bearing (rad, robot frame, CCW from forward, in (-pi, pi]) of pixels."""
        ray = self.pixel_to_ray(uv)
        return np.arctan2(ray[..., 1], ray[..., 0])

    def elevation(self, uv: np.ndarray) -> np.ndarray:
        """Elevation (rad above the horizontal) of the rays of pixels."""
        ray = self.pixel_to_ray(uv)
        return np.arcsin(np.clip(ray[..., 2], -1.0, 1.0))

    def radius_of_elevation(self, elevation: np.ndarray | float) -> np.ndarray:
        """Image radius (px, for fx == fy) at which rays of this elevation land."""
        e = np.asarray(elevation, dtype=float)
        zs = np.sin(e) if self.centre_up else -np.sin(e)
        return self.fx * np.cos(e) / (zs + self.xi)

    def elevation_of_radius(self, radius: np.ndarray | float) -> np.ndarray:
        """Inverse of :meth:`radius_of_elevation` (fx == fy), via the closed-form lift."""
        r = np.asarray(radius, dtype=float)
        uv = np.stack([self.cx + r, np.full_like(r, self.cy)], axis=-1)
        return self.elevation(uv)

    def pixel_of(self, bearing: np.ndarray | float, elevation: np.ndarray | float) -> np.ndarray:
        """Pixel of the ray with this bearing and elevation."""
        b, e = np.broadcast_arrays(np.asarray(bearing, float), np.asarray(elevation, float))
        ray = np.stack([np.cos(e) * np.cos(b), np.cos(e) * np.sin(b), np.sin(e)], axis=-1)
        return self.ray_to_pixel(ray)

    def pixel_grid(self) -> np.ndarray:
        """(height, width, 2) array of pixel centres (u, v)."""
        v, u = np.mgrid[0 : self.height, 0 : self.width].astype(float)
        return np.stack([u, v], axis=-1)

    def usable_mask(self) -> np.ndarray:
        """Pixels between the blind centre and the outer border."""
        g = self.pixel_grid()
        r = np.hypot(g[..., 0] - self.cx, g[..., 1] - self.cy)
        return (r >= self.blind_radius) & (r <= self.radius)

    # ---- serialisation (MCAP metadata record: str -> str) ---------------------------------
    def to_metadata(self) -> dict[str, str]:
        return {"model": "unified-mei", "params": json.dumps(asdict(self), sort_keys=True)}

    @classmethod
    def from_metadata(cls, meta: dict[str, str], where: str = "camera metadata") -> OmniCamera:
        if meta.get("model") != "unified-mei":
            raise DoorbenchError(
                f"{where}: camera model {meta.get('model')!r} is not supported "
                "(expected 'unified-mei')"
            )
        try:
            raw = json.loads(meta["params"])
        except (KeyError, json.JSONDecodeError) as exc:
            raise DoorbenchError(f"{where}: camera parameters do not parse ({exc})") from exc
        known = {f.name: f.type for f in fields(cls)}
        unknown = sorted(set(raw) - set(known))
        if unknown:
            raise DoorbenchError(f"{where}: unknown camera parameter(s) {', '.join(unknown)}")
        return cls(**raw)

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
    """Mei & Rives' closed-form lift (eq. 6) of (n, 2) pixels to (n, 3) unit rays on the
    sphere, then into the robot frame (flipped if the centre sees down, turned by yaw): the
    inverse of :meth:`OmniCamera._to_camera`. Only + - * / and sqrt, in the order numpy did
    them before this was compiled, so the same bits."""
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
