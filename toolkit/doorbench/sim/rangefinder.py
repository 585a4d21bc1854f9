"""A planar range finder in the simulated world: a 2-D laser by default, or a sonar ring.

Beams are cast against the scene faces whose height range contains the sensor's height, so
the scan sees cabinets and people but not pictures, and reaches into rooms through open
doors (Lee §2: the depth of an area and its open/close change come from the range sensor;
Posada §3.2: a sonar scan as the failsafe for the open-door check). A sonar beam is wide: it
returns the nearest echo within its cone (sampled by a few rays).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from doorbench.records import Pose2D, Scan
from doorbench.sim.scene import Scene


@dataclass(frozen=True)
class RangeFinderParams:
    """Defaults: a 360 deg laser at 0.5 deg, like the LRF Lee §4.1 used for distances."""

    beams: int = 720
    fov_deg: float = 360.0
    height_m: float = 0.3  # scan plane above the floor
    range_min: float = 0.05
    range_max: float = 8.0
    sigma_m: float = 0.01  # range noise
    sigma_rel: float = 0.005  # plus this fraction of the range
    dropout: float = 0.01  # probability of no return (NaN)
    beam_width_deg: float = 0.0  # > 0: a wide sonar beam, nearest echo in the cone
    cone_rays: int = 7  # rays sampling a wide beam

    @classmethod
    def sonar_ring(cls) -> RangeFinderParams:
        """Lee §4.1's ring of 16 sonars: 22.5 deg apart, ~20 deg wide, noisier, 5 m."""
        return cls(
            beams=16,
            fov_deg=360.0,
            range_max=5.0,
            sigma_m=0.02,
            sigma_rel=0.01,
            dropout=0.02,
            beam_width_deg=20.0,
        )


@njit(cache=True)
def cast_rays(ox, oy, dirx, diry, p0x, p0y, ex, ey, use, out):  # type: ignore[no-untyped-def]
    """Distance along each unit ray to the nearest face with ``use`` set (inf if none)."""
    for i in range(dirx.size):
        dx = dirx[i]
        dy = diry[i]
        best = np.inf
        for j in range(p0x.size):
            if not use[j]:
                continue
            denom = dx * ey[j] - dy * ex[j]
            if abs(denom) < 1e-12:
                continue
            qx = p0x[j] - ox[i]
            qy = p0y[j] - oy[i]
            t = (qx * ey[j] - qy * ex[j]) / denom
            if t <= 1e-6 or t >= best:
                continue
            u = (qx * dy - qy * dx) / denom
            if 0.0 <= u <= 1.0:
                best = t
        out[i] = best


def ray_distances(
    scene: Scene, origins: np.ndarray, angles: np.ndarray, height: float
) -> np.ndarray:
    """Exact distances from ``origins`` (n, 2) along world ``angles`` (n,) at ``height``."""
    use = (scene.z0 <= height) & (scene.z1 >= height)
    e = scene.p1 - scene.p0
    origins = np.broadcast_to(origins, (len(angles), 2))
    out = np.empty(len(angles))
    cast_rays(
        np.ascontiguousarray(origins[:, 0]),
        np.ascontiguousarray(origins[:, 1]),
        np.cos(angles),
        np.sin(angles),
        np.ascontiguousarray(scene.p0[:, 0]),
        np.ascontiguousarray(scene.p0[:, 1]),
        np.ascontiguousarray(e[:, 0]),
        np.ascontiguousarray(e[:, 1]),
        use,
        out,
    )
    return out


def scan(
    scene: Scene, pose: Pose2D, stamp_ns: int, params: RangeFinderParams, rng: np.random.Generator
) -> Scan:
    """One noisy scan from ``pose`` (beam angles in the robot frame, LaserScan semantics)."""
    p = params
    fov = np.radians(p.fov_deg)
    inc = fov / p.beams
    angle_min = -fov / 2 if p.fov_deg < 360.0 else -np.pi
    beam = angle_min + inc * np.arange(p.beams)
    spread = np.radians(p.beam_width_deg) * (
        np.linspace(-0.5, 0.5, p.cone_rays) if p.beam_width_deg > 0 else np.zeros(1)
    )
    ang = pose.theta + beam[:, None] + spread[None, :]
    d = ray_distances(scene, np.array([pose.x, pose.y]), ang.ravel(), p.height_m)
    d = d.reshape(ang.shape).min(axis=1)
    d = d + rng.standard_normal(d.shape) * (
        p.sigma_m + p.sigma_rel * np.where(np.isfinite(d), d, 0)
    )
    d[(d > p.range_max) | ~np.isfinite(d)] = np.inf
    d[d < p.range_min] = p.range_min
    d[rng.random(d.shape) < p.dropout] = np.nan
    return Scan(
        stamp_ns=stamp_ns,
        angle_min=float(angle_min),
        angle_increment=float(inc),
        ranges=d.astype(np.float32),
        range_min=p.range_min,
        range_max=p.range_max,
    )
