"""Geometry the Bayes tests build themselves: a corridor wall with a recessed door, a range
scan ray-cast against it and an omni image rendered of it (independent of doorbench.sim)."""

from __future__ import annotations

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.records import Pose2D, Scan

WALL_Y = 1.0  # left wall, world frame
DOOR_HALF = 0.42  # a 0.84 m door centred on x = 0
RECESS = 0.1  # door plane 0.1 m behind the wall


def door_wall(recess: float = RECESS) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """World segments: left wall with a recess, a flat right wall at y = -1."""
    y, d, h = WALL_Y, recess, DOOR_HALF
    return [
        ((-6.0, y), (-h, y)),
        ((-h, y), (-h, y + d)),
        ((-h, y + d), (h, y + d)),
        ((h, y + d), (h, y)),
        ((h, y), (6.0, y)),
        ((-6.0, -y), (6.0, -y)),
    ]


def cast(segments: list, origin: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Nearest hit distance of rays from ``origin`` (world angles) with the segments."""
    best = np.full(angles.shape, np.inf)
    d = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    for a, b in segments:
        a, b = np.asarray(a, float), np.asarray(b, float)
        e = b - a
        den = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
        w = a - origin
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[0] * (-e[1]) - w[1] * (-e[0])) / den
            s = (d[:, 0] * w[1] - d[:, 1] * w[0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        best = np.where(hit & (t < best), t, best)
    return best


def scan_from(pose: Pose2D, segments: list, step_deg: float = 0.25) -> Scan:
    """A 360° scan from ``pose`` (robot-frame angles from -pi)."""
    n = int(round(360 / step_deg))
    inc = 2 * np.pi / n
    rel = -np.pi + inc * np.arange(n)
    ranges = cast(segments, np.array([pose.x, pose.y]), rel + pose.theta)
    return Scan(0, -np.pi, inc, ranges, 0.05, 30.0)


def bearings_of(points_world: list[tuple[float, float]], pose: Pose2D) -> np.ndarray:
    """Robot-frame bearings of world points (where the vertical lines are)."""
    p = np.asarray(points_world, float)
    return np.arctan2(p[:, 1] - pose.y, p[:, 0] - pose.x) - pose.theta


def render_left_wall(
    camera: OmniCamera, pose: Pose2D, knob_xz: tuple[float, float] | None, knob_r: float = 0.03
) -> np.ndarray:
    """Grey omni image of the flat left wall y = WALL_Y: wall 170, door 90, knob 230, rest 40."""
    g = camera.pixel_grid()
    ray = camera.pixel_to_ray(g)
    c, s = np.cos(pose.theta), np.sin(pose.theta)
    wx, wy = c * ray[..., 0] - s * ray[..., 1], s * ray[..., 0] + c * ray[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (WALL_Y - pose.y) / wy
    x = pose.x + t * wx
    z = camera.mount_height_m + t * ray[..., 2]
    img = np.full(g.shape[:2], 40.0)
    on_wall = (wy > 0) & (z >= 0) & (z <= 2.6)
    img[on_wall] = 170.0
    img[on_wall & (np.abs(x) <= DOOR_HALF) & (z <= 2.05)] = 90.0
    if knob_xz is not None:
        kx, kz = knob_xz
        img[on_wall & (np.hypot(x - kx, z - kz) <= knob_r)] = 230.0
    img[~camera.usable_mask()] = 0.0
    noise = np.random.default_rng(0).normal(0.0, 2.0, img.shape)
    return np.clip(img + noise, 0, 255).astype(np.uint8)


# ---- a two-pass corridor: two framed, recessed doors on the left wall ------------------------
FRAME = 0.05  # door-frame (casing) width beside each door, flush with the wall
DOORS = {"A": -1.0, "B": 1.2}  # door centres (x) on the left wall y = WALL_Y


def corridor(open_doors: set[str]) -> tuple[list, list[tuple[str, float, float, str, float]]]:
    """World segments and the left wall's areas (id, x0, x1, kind, depth) left to right.

    Each door: a 50 mm flush casing each side, then a 0.1 m recess when closed, or the room
    behind it (3 m deep) when open.
    """
    segs: list = [((-8.0, -WALL_Y), (8.0, -WALL_Y))]
    areas: list[tuple[str, float, float, str, float]] = []
    wall_from, seg_from = -6.0, -6.0
    for name, c in sorted(DOORS.items(), key=lambda kv: kv[1]):
        lo, hi = c - DOOR_HALF, c + DOOR_HALF
        depth = 3.0 if name in open_doors else RECESS
        segs += [
            ((seg_from, WALL_Y), (lo, WALL_Y)),
            ((lo, WALL_Y), (lo, WALL_Y + depth)),
            ((lo, WALL_Y + depth), (hi, WALL_Y + depth)),
            ((hi, WALL_Y + depth), (hi, WALL_Y)),
        ]
        areas += [
            (f"wall-{name}", wall_from, lo - FRAME, "wall", 0.0),
            (f"frame-{name}0", lo - FRAME, lo, "frame", 0.0),
            (name, lo, hi, "door", depth),
            (f"frame-{name}1", hi, hi + FRAME, "frame", 0.0),
        ]
        wall_from, seg_from = hi + FRAME, hi
    segs.append(((seg_from, WALL_Y), (6.0, WALL_Y)))
    areas.append(("wall-end", wall_from, 6.0, "wall", 0.0))
    return segs, areas
