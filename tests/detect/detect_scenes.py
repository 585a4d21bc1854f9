"""Omni test images drawn from 3-D geometry the tests build (not from the detector).

A door stands in a wall facing the robot: its centre at ``distance`` along ``bearing``, its
posts vertical 3-D lines from the floor to ``height``, its lintel the horizontal line between
their tops. Projected with the camera model and filled with OpenCV, the wall/leaf boundary
gives single lines; a frame band of ``frame_m`` around the leaf gives double lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from doorbench.camera import OmniCamera


@dataclass(frozen=True)
class Door:
    bearing_deg: float
    distance_m: float
    width_m: float = 0.9
    height_m: float = 2.05
    frame_m: float = 0.0  # 0: no frame (single lines)

    def corners(self, grow: float = 0.0) -> np.ndarray:
        """(4, 3) bottom-0, top-0, top-1, bottom-1; post 0 clockwise (smaller bearing)."""
        b = np.deg2rad(self.bearing_deg)
        centre = self.distance_m * np.array([np.cos(b), np.sin(b)])
        along = np.array([np.sin(b), -np.cos(b)])  # clockwise direction along the wall
        half = self.width_m / 2 + grow
        p0, p1 = centre + half * along, centre - half * along
        top = self.height_m + grow
        return np.array([[*p0, 0.0], [*p0, top], [*p1, top], [*p1, 0.0]])

    def post_bearings(self) -> tuple[float, float]:
        c = self.corners()
        return float(np.arctan2(c[1, 1], c[1, 0])), float(np.arctan2(c[2, 1], c[2, 0]))


def outline(camera: OmniCamera, corners: np.ndarray, samples: int = 200) -> np.ndarray:
    """Image polygon of a 3-D quadrilateral, sampled densely along its edges."""
    pts = []
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        t = np.linspace(0.0, 1.0, samples, endpoint=False)[:, None]
        pts.append(camera.point_to_pixel(a + t * (b - a)))
    return np.concatenate(pts)


def render(
    camera: OmniCamera,
    doors: list[Door],
    wall: int = 110,
    frame: int = 40,
    leaf: int = 185,
    noise: float = 1.0,
    seed: int = 0,
) -> np.ndarray:
    # smooth shading spreads the wall's histogram, as in a real frame, so that equalisation
    # does not blow the sensor noise of a flat wall up to full contrast
    g = camera.pixel_grid()
    r = np.hypot(g[..., 0] - camera.cx, g[..., 1] - camera.cy) / camera.radius
    shade = (
        wall
        + 60.0 * (r - 0.5)
        + 25.0 * np.cos(np.arctan2(g[..., 1] - camera.cy, g[..., 0] - camera.cx))
    )
    img = np.clip(shade, 0, 255).astype(np.uint8)
    for door in doors:
        if door.frame_m > 0:
            poly = outline(camera, door.corners(door.frame_m))
            cv2.fillPoly(img, [np.round(poly * 16).astype(np.int32)], frame, cv2.LINE_AA, 4)
        poly = outline(camera, door.corners())
        cv2.fillPoly(img, [np.round(poly * 16).astype(np.int32)], leaf, cv2.LINE_AA, 4)
    rng = np.random.default_rng(seed)
    out = img.astype(np.float64) + rng.normal(0.0, noise, img.shape) if noise else img.astype(float)
    out[~camera.usable_mask()] = 0
    return np.clip(out, 0, 255).astype(np.uint8)
