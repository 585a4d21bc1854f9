"""The rig check: one frame with what the camera model and the rig predict drawn on it, so a
person sees at once whether the rig is right: the usable ring and the blind disc, the horizon,
where a 2.0 m lintel and the floor fall 1, 2 and 3 m away, and the detector's bands (the
lintel band, Posada §2.2, and the post-top band).

If the rig is right, door tops lie on or between the lintel circles, the skirting or the
foot of the walls near the floor circles, and the lintels inside the lintel band.
"""

from __future__ import annotations

import cv2
import numpy as np

from doorbench.camera import Camera
from doorbench.detect.pipeline import DetectorParams

LINTEL_M = 2.0  # the lintel height drawn (a common door's)
DISTANCES_M = (1.0, 2.0, 3.0)
SCALE = 2  # drawn at twice the frame's size, so the labels stay legible

# BGR
RING = (0, 200, 255)
BLIND = (80, 80, 80)
HORIZON = (255, 255, 0)
LINTEL = (0, 255, 0)
FLOOR = (255, 120, 0)
LINTEL_BAND = (0, 160, 0)
POST_BAND = (200, 0, 200)


def _ring(camera: Camera, elevation: float, n: int = 360) -> np.ndarray:
    """The image curve of all rays of one elevation (int32 polyline, drawing scale)."""
    b = np.linspace(-np.pi, np.pi, n, endpoint=False)
    uv = camera.pixel_of(b, np.full_like(b, elevation)) * SCALE
    return np.round(uv[np.isfinite(uv).all(axis=1)]).astype(np.int32)


def _circle(camera: Camera, radius: float, n: int = 360) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    cx, cy = camera.centre
    uv = np.stack([cx + radius * np.cos(t), cy + radius * np.sin(t)], axis=-1) * SCALE
    return np.round(uv).astype(np.int32)


def _band(img: np.ndarray, camera: Camera, r0: float, r1: float, colour: tuple[int, ...]) -> None:
    """A translucent annulus between radii r0 and r1 (px)."""
    layer = np.zeros_like(img)
    cv2.fillPoly(layer, [_circle(camera, max(r0, r1))], colour, cv2.LINE_AA)
    cv2.fillPoly(layer, [_circle(camera, min(r0, r1))], (0, 0, 0), cv2.LINE_AA)
    mask = layer.any(axis=2)
    img[mask] = (0.7 * img[mask] + 0.3 * layer[mask]).astype(np.uint8)


def _label(img: np.ndarray, text: str, curve: np.ndarray, colour: tuple[int, ...], k: int) -> None:
    """``text`` at the k-th of 8 places round a curve (spread so labels do not pile up)."""
    if len(curve) == 0:
        return
    u, v = curve[(k * len(curve)) // 8 % len(curve)]
    cv2.putText(img, text, (int(u) + 3, int(v) - 3), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 3)
    cv2.putText(img, text, (int(u) + 3, int(v) - 3), cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1)


def draw_camera_check(image: np.ndarray, camera: Camera, params: DetectorParams) -> np.ndarray:
    """``image`` (grey or BGR, the camera's size) with the rig's predictions drawn on, BGR at
    :data:`SCALE` times its size, and a legend below."""
    img = image if image.ndim == 3 else cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    img = cv2.resize(img, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_LINEAR)
    R = camera.radius
    lo, hi = params.lines.lintel_radius
    if params.lines.lintel_band == "elevation":
        e_lo, e_hi = np.radians(params.lines.lintel_elevation_deg)
        lo, hi = (float(camera.radius_of_elevation(e)) / R for e in (e_lo, e_hi))
    _band(img, camera, lo * R, hi * R, LINTEL_BAND)
    p_lo, p_hi = params.patterns.post_top_radius
    for r in (p_lo * R, p_hi * R):
        cv2.polylines(img, [_circle(camera, r)], True, POST_BAND, 1, cv2.LINE_AA)
    blind = img.copy()
    cv2.fillPoly(blind, [_circle(camera, camera.blind_radius)], BLIND, cv2.LINE_AA)
    img = cv2.addWeighted(img, 0.4, blind, 0.6, 0.0)
    cv2.polylines(img, [_circle(camera, R)], True, RING, 2, cv2.LINE_AA)
    horizon = _ring(camera, 0.0)
    cv2.polylines(img, [horizon], True, HORIZON, 1, cv2.LINE_AA)
    _label(img, "horizon", horizon, HORIZON, 1)
    h = camera.mount_height_m
    for k, d in enumerate(DISTANCES_M):
        for z, colour, name in ((LINTEL_M, LINTEL, "lintel"), (0.0, FLOOR, "floor")):
            curve = _ring(camera, float(np.arctan2(z - h, d)))
            cv2.polylines(img, [curve], True, colour, 1, cv2.LINE_AA)
            _label(img, f"{name} {d:g} m", curve, colour, 3 + 2 * k + (name == "floor"))
    return np.vstack([img, _legend(img.shape[1], camera, (lo, hi), (p_lo, p_hi))])


def _legend(
    width: int, camera: Camera, lintel: tuple[float, float], post: tuple[float, float]
) -> np.ndarray:
    up = "up" if camera.centre_up else "down"
    rows = [
        (RING, f"usable ring r = {camera.radius:g} px"),
        (BLIND, f"blind disc r = {camera.blind_radius:g} px"),
        (HORIZON, "horizon (elevation 0)"),
        (LINTEL, f"{LINTEL_M:g} m lintel at 1, 2, 3 m"),
        (FLOOR, "floor at 1, 2, 3 m"),
        (LINTEL_BAND, f"lintel band {lintel[0]:.0%}-{lintel[1]:.0%} of r"),
        (POST_BAND, f"post-top band {post[0]:.0%}-{post[1]:.0%} of r"),
    ]
    head = (
        f"{camera.describe()}; mount {camera.mount_height_m:g} m, centre looks {up}, "
        f"yaw {np.degrees(camera.yaw):.1f} deg"
    )
    line_h = 18
    out = np.full((line_h * (len(rows) + 1) + 8, width, 3), 255, np.uint8)
    cv2.putText(out, head, (6, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    for i, (colour, text) in enumerate(rows, start=1):
        y = 14 + i * line_h
        cv2.rectangle(out, (6, y - 9), (26, y + 1), colour, -1)
        cv2.putText(out, text, (32, y), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return out
