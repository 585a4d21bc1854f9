"""The five features of an area (Lee §2, Table 1): DW, DF, D, DK, OC.

- DW: the area's width in mm (median over the pass's views).
- DF: how many of its two sides have a narrow neighbour, i.e. a door-frame area "less than
  about 50 mm" (§2, Fig. 3): 2 for a one-side-hinged door, 1 for a two-side-hinged one.
- D: the sign of the depth difference. Lee: "the door is located deeper than the wall", and
  Table 4 gives "-" p(door) = 0.91, so "-" means *deeper than the wall line*: D is the sign of
  (wall distance - area distance), i.e. minus our ``depth`` (+ deeper); "0" within tolerance.
- DK: a door-knob-like feature in the image inside the area at handle height: the area's
  scan points lifted to ``knob_height_m`` and projected into the omni image give a region
  (camera.pixel_of); a small horizontal structure with contrast inside it counts (see
  :func:`detect_knob`). DK "exist" when a knob is seen in at least ``knob_vote_fraction``
  of the area's views.
- OC: "a depth of a wall is abruptly changed compared to a previous depth record": the
  area's depth differs from its record on the previous pass by more than
  ``oc_depth_change_m``. An area with no previous record has "no change".
"""

from __future__ import annotations

import cv2
import numpy as np

from doorbench.bayes.areas import AreaObservation, TrackedArea
from doorbench.bayes.network import Features
from doorbench.bayes.params import BayesParams
from doorbench.camera import Camera


def depth_sign(depth_m: float, tolerance_m: float) -> str:
    """Lee's D: "-" deeper than the wall (depth > tol), "+" nearer, else "0"."""
    if depth_m > tolerance_m:
        return "-"
    if depth_m < -tolerance_m:
        return "+"
    return "0"


def frame_counts(ends: list[np.ndarray], widths: list[float], params: BayesParams) -> list[int]:
    """DF of each area: its sides (ends) that touch a narrow (door-frame) area."""
    narrow = np.asarray(widths) < params.frame_width_m + params.frame_width_margin_m
    counts = []
    for i, e in enumerate(ends):
        sides = 0
        for end in e:
            sides += any(
                narrow[j]
                and min(np.linalg.norm(end - other[0]), np.linalg.norm(end - other[1]))
                <= params.association_distance_m
                for j, other in enumerate(ends)
                if j != i
            )
        counts.append(sides)
    return counts


def open_close_change(depth_m: float, previous_depth_m: float | None, params: BayesParams) -> bool:
    """Lee's OC: the depth changed abruptly against the previous record of the same area."""
    if previous_depth_m is None:
        return False
    return abs(depth_m - previous_depth_m) > params.oc_depth_change_m


def knob_region(camera: Camera, obs: AreaObservation, params: BayesParams) -> np.ndarray | None:
    """Image polygon (N, 2) of the area's surface between the knob heights, or None."""
    if len(obs.interior_bearings) < 2:
        return None
    b = np.linspace(obs.interior_bearings.min(), obs.interior_bearings.max(), 24)
    r = np.interp(b, obs.interior_bearings, obs.interior_ranges)
    lo, hi = params.knob_height_m
    top = camera.pixel_of(b, np.arctan2(hi - camera.mount_height_m, r))
    bottom = camera.pixel_of(b, np.arctan2(lo - camera.mount_height_m, r))
    return np.concatenate([top, bottom[::-1]])


def knob_pixel_diameter(camera: Camera, obs: AreaObservation, params: BayesParams) -> float:
    """Expected image size (px) of a knob at the middle of the area, at mid handle height."""
    k = len(obs.interior_bearings) // 2
    b, r = obs.interior_bearings[k], obs.interior_ranges[k]
    z = float(np.mean(params.knob_height_m))
    centre = np.array([r * np.cos(b), r * np.sin(b), z])
    across = np.array([-np.sin(b), np.cos(b), 0.0]) * params.knob_diameter_m / 2
    ends = camera.point_to_pixel(np.stack([centre - across, centre + across]))
    return float(np.linalg.norm(ends[1] - ends[0]))


def detect_knob(
    image: np.ndarray, camera: Camera, obs: AreaObservation, params: BayesParams
) -> tuple[float, float] | None:
    """Pixel of a door-knob-like feature inside the area at handle height (Lee §2), or None.

    A knob or lever is a small horizontal structure; in the omni image a horizontal bar runs
    across the radial direction, while the door's vertical edges and the wood grain run
    along it. So the feature is the strongest response of the second derivative along the
    radial direction (Gaussian scale = a quarter of the knob's expected image size) inside
    the area's handle-height region. It counts when it stands out from the region
    (``knob_min_z`` median absolute deviations) and has contrast (``knob_min_contrast``,
    scale-normalised, in grey levels).
    """
    polygon = knob_region(camera, obs, params)
    if polygon is None:
        return None
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    sigma = max(0.7, knob_pixel_diameter(camera, obs, params) / 4)
    pad = int(np.ceil(3 * sigma)) + 2
    u0, v0 = (np.floor(polygon.min(axis=0)).astype(int) - pad).clip(0)
    u1, v1 = np.ceil(polygon.max(axis=0)).astype(int) + pad
    crop = grey[v0:v1, u0:u1].astype(np.float32)
    if min(crop.shape) < 5:
        return None
    mask = np.zeros(crop.shape, np.uint8)
    cv2.fillPoly(mask, [np.round(polygon - [u0, v0]).astype(np.int32)], 255)
    inside = mask > 0
    if inside.sum() < 10:
        return None
    g = cv2.GaussianBlur(crop, (0, 0), sigma)
    ixx = cv2.Sobel(g, cv2.CV_32F, 2, 0, ksize=3)
    iyy = cv2.Sobel(g, cv2.CV_32F, 0, 2, ksize=3)
    ixy = cv2.Sobel(g, cv2.CV_32F, 1, 1, ksize=3)
    vv, uu = np.mgrid[v0 : v0 + crop.shape[0], u0 : u0 + crop.shape[1]]
    cx, cy = camera.centre
    nx, ny = uu - cx, vv - cy
    norm = np.hypot(nx, ny) + 1e-9
    nx, ny = nx / norm, ny / norm
    i_rr = nx * nx * ixx + 2 * nx * ny * ixy + ny * ny * iyy  # d2I/dr2
    response = np.abs(i_rr - np.median(i_rr[inside]))
    response[~inside] = 0.0
    mad = float(np.median(response[inside])) + 1e-6
    v, u = np.unravel_index(int(np.argmax(response)), response.shape)
    peak = float(response[v, u])
    if peak / mad < params.knob_min_z or peak * sigma**2 < params.knob_min_contrast:
        return None
    return float(u + u0), float(v + v0)


def pass_features(
    areas: list[TrackedArea], previous_depths: list[float | None], params: BayesParams
) -> list[Features]:
    """The five features of each area of a pass (``previous_depths``: OC's earlier record)."""
    ends = [a.mean_ends() for a in areas]
    frames = frame_counts(ends, [a.width() for a in areas], params)
    return [
        Features(
            width_mm=1000.0 * a.width(),
            frames=f,
            depth=depth_sign(a.depth(), params.depth_tolerance_m),
            knob=a.knob_share() >= params.knob_vote_fraction,
            change=open_close_change(a.depth(), prev, params),
        )
        for a, f, prev in zip(areas, frames, previous_depths, strict=True)
    ]
