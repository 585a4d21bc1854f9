"""The five features of an area (Lee §2, Table 1): DW, DF, D, DK, OC.

- DW: the area's width in mm (median over the pass's views).
- DF: how many of its two sides have a narrow neighbour, i.e. a door-frame area "less than
  about 50 mm" (§2, Fig. 3): 2 for a one-side-hinged door, 1 for a two-side-hinged one.
- D: the sign of the depth difference. Lee: "the door is located deeper than the wall", and
  Table 4 gives "-" p(door) = 0.91, so "-" means *deeper than the wall line*: D is the sign of
  (wall distance - area distance), i.e. minus our ``depth`` (+ deeper); "0" within tolerance.
- DK: a door-knob-like feature in the image inside the area at handle height: the area's
  scan points lifted to ``knob_height_m`` and projected into the omni image give a region
  (camera.pixel_of); a small round blob (cv2.SimpleBlobDetector, size from the knob's
  expected projection) with contrast to its surround inside it counts. DK "exist" when a
  knob is seen in at least ``knob_vote_fraction`` of the area's views.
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
from doorbench.camera import OmniCamera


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


def knob_region(camera: OmniCamera, obs: AreaObservation, params: BayesParams) -> np.ndarray | None:
    """Image polygon (N, 2) of the area's surface between the knob heights, or None."""
    if len(obs.interior_bearings) < 2:
        return None
    b = np.linspace(obs.interior_bearings.min(), obs.interior_bearings.max(), 24)
    r = np.interp(b, obs.interior_bearings, obs.interior_ranges)
    lo, hi = params.knob_height_m
    top = camera.pixel_of(b, np.arctan2(hi - camera.mount_height_m, r))
    bottom = camera.pixel_of(b, np.arctan2(lo - camera.mount_height_m, r))
    return np.concatenate([top, bottom[::-1]])


def knob_pixel_diameter(camera: OmniCamera, obs: AreaObservation, params: BayesParams) -> float:
    """Expected image size (px) of a knob at the middle of the area, at mid handle height."""
    k = len(obs.interior_bearings) // 2
    b, r = obs.interior_bearings[k], obs.interior_ranges[k]
    z = float(np.mean(params.knob_height_m))
    centre = np.array([r * np.cos(b), r * np.sin(b), z])
    across = np.array([-np.sin(b), np.cos(b), 0.0]) * params.knob_diameter_m / 2
    ends = camera.point_to_pixel(np.stack([centre - across, centre + across]))
    return float(np.linalg.norm(ends[1] - ends[0]))


def _blob_detector(diameter_px: float, params: BayesParams) -> cv2.SimpleBlobDetector:
    p = cv2.SimpleBlobDetector.Params()
    p.filterByColor = False  # dark knob on a light door or a bright one on a dark door
    p.filterByArea = True
    # contour areas of a few-pixel blob run about one pixel short of its diameter
    p.minArea = max(1.0, 0.25 * np.pi * (max(diameter_px - 1, 1) / 2) ** 2)
    p.maxArea = max(8.0, 4.0 * np.pi * (diameter_px / 2 + 1) ** 2)
    p.filterByCircularity = True
    p.minCircularity = params.knob_min_circularity
    p.filterByConvexity = False
    p.filterByInertia = True
    p.minInertiaRatio = 0.3
    p.minThreshold, p.maxThreshold, p.thresholdStep = 10, 250, 10
    p.minDistBetweenBlobs = 1.0
    return cv2.SimpleBlobDetector.create(p)


def detect_knob(
    image: np.ndarray, camera: OmniCamera, obs: AreaObservation, params: BayesParams
) -> tuple[float, float] | None:
    """Pixel of a door-knob-like blob inside the area at handle height (Lee §2), or None."""
    polygon = knob_region(camera, obs, params)
    if polygon is None:
        return None
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    diameter = knob_pixel_diameter(camera, obs, params)
    pad = int(np.ceil(2 * diameter)) + 2
    u0, v0 = np.floor(polygon.min(axis=0)).astype(int) - pad
    u1, v1 = np.ceil(polygon.max(axis=0)).astype(int) + pad
    u0, v0 = max(u0, 0), max(v0, 0)
    u1, v1 = min(u1, grey.shape[1]), min(v1, grey.shape[0])
    if u1 - u0 < 3 or v1 - v0 < 3:
        return None
    crop = grey[v0:v1, u0:u1]
    mask = np.zeros(crop.shape, np.uint8)
    cv2.fillPoly(mask, [np.round(polygon - [u0, v0]).astype(np.int32)], 255)
    best: tuple[float, float] | None = None
    best_contrast = params.knob_min_contrast
    for kp in _blob_detector(diameter, params).detect(crop):
        u, v = kp.pt
        if not mask[int(round(v)), int(round(u))]:
            continue
        c = _contrast(crop, u, v, kp.size / 2)
        if c >= best_contrast:
            best, best_contrast = (u + u0, v + v0), c
    return best


def _contrast(grey: np.ndarray, u: float, v: float, radius: float) -> float:
    """|mean inside the blob - median of the ring 1.5-2.5 radii around it| (grey levels)."""
    vv, uu = np.mgrid[0 : grey.shape[0], 0 : grey.shape[1]]
    d = np.hypot(uu - u, vv - v)
    inner = grey[d <= max(radius, 1.0)]
    ring = grey[(d >= 1.5 * max(radius, 1.0)) & (d <= 2.5 * max(radius, 1.5))]
    if inner.size == 0 or ring.size == 0:
        return 0.0
    return float(abs(inner.mean() - np.median(ring)))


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
