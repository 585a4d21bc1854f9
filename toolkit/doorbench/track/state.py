"""Open or closed, from one image and a range scan (Posada §3.2).

§3.2: "The region between the door posts is analyzed in terms of its texture. A homogeneous
texture indicates a closed door, whereas random texture implies an open door. The sonar scan
is merely a failsafe confirmation of the visual classification." The paper names no texture
measure and no threshold, so both are parameters.

The region is the image wedge between the two post bearings (less a margin at each side, so
the door case's own edges stay out) and between the elevations of the posts' ends (less a
margin). Its texture is measured on the smoothed grey image as the mean gradient magnitude
(grey levels per pixel), the standard deviation, or the grey-level entropy (bits); above
``open_threshold`` the view is "open". The failsafe reads the scan in the same bearing span:
"open" when the ranges there reach ``scan_beyond_m`` beyond the farther post, else "closed".
An open view that the scan contradicts is reported closed (the failsafe vetoes traversal);
without a visual verdict the scan decides; with neither the state is "".
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np

from doorbench.camera import Camera
from doorbench.params import ElevationDeg, Margin, NonNegative, PositiveInt
from doorbench.records import Detection, Scan, Segment

Evidence = dict[str, float | str]


@dataclass(frozen=True)
class DoorStateParams:
    # Texture measure and the threshold above which the region counts as random texture, i.e.
    # an open door (Posada §3.2 gives neither: ours, to be tuned).
    texture_measure: Literal["gradient", "std", "entropy"] = "gradient"
    # Mean gradient in grey levels/px. On simulated approaches (206 detections) 2.0 keeps 97 %
    # of closed doors closed but calls only ~30 % of open ones open: the simulator's rooms are
    # plain, not the "random texture" §3.2 assumes; a false "open" is the costly error.
    open_threshold: NonNegative = 2.0
    bearing_margin: Margin = 0.15  # fraction of the post-to-post span left out at each side
    elevation_margin: Margin = 0.1  # fraction of the posts' elevation span left out, top/bottom
    # Elevation band (deg) used when the detection carries no post segments.
    fallback_elevation_deg: tuple[ElevationDeg, ElevationDeg] = (-25.0, 25.0)
    blur_sigma: NonNegative = 1.0  # Gaussian smoothing (px) before measuring, against sensor noise
    min_pixels: PositiveInt = 30  # fewer usable pixels in the region: no visual verdict
    entropy_bins: PositiveInt = 32
    # Range scan as failsafe (Posada §3.2, a sonar scan there).
    use_scan: bool = True
    # range between the posts beyond the farther post by this: open
    scan_beyond_m: NonNegative = 0.5
    # a post's range: nearest return within this of its bearing
    scan_post_window_deg: NonNegative = 3.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.bearing_margin < 0.5 or not 0.0 <= self.elevation_margin < 0.5:
            raise ValueError("bearing_margin and elevation_margin must be in [0, 0.5)")
        if self.fallback_elevation_deg[0] >= self.fallback_elevation_deg[1]:
            raise ValueError("fallback_elevation_deg must be (low, high) with low < high")
        if self.blur_sigma < 0 or self.min_pixels < 1 or self.entropy_bins < 2:
            raise ValueError("blur_sigma >= 0, min_pixels >= 1 and entropy_bins >= 2 required")
        if self.scan_beyond_m <= 0 or self.scan_post_window_deg <= 0:
            raise ValueError("scan_beyond_m and scan_post_window_deg must be positive")


def _span(detection: Detection) -> tuple[float, float]:
    """(start bearing, counter-clockwise width) from post 0 to post 1, whatever their order."""
    b0, b1 = detection.post_bearing
    width = math.remainder(b1 - b0, 2.0 * math.pi)
    return (b0, width) if width > 0 else (b1, -width)


def _elevation_band(
    camera: Camera, segments: tuple[Segment, Segment], params: DoorStateParams
) -> tuple[float, float]:
    """Elevations common to both posts (or spanned by them), shrunk by the margin."""
    ends = [seg.as_array() for seg in segments]
    if any(np.allclose(e[0], e[1]) for e in ends):  # no segments: the fallback band
        lo, hi = (math.radians(e) for e in params.fallback_elevation_deg)
    else:
        elev = [camera.elevation(e) for e in ends]
        lo, hi = max(float(e.min()) for e in elev), min(float(e.max()) for e in elev)
        if lo >= hi:  # no overlap (e.g. one post broken): use what either covers
            lo, hi = min(float(e.min()) for e in elev), max(float(e.max()) for e in elev)
    m = params.elevation_margin * (hi - lo)
    return lo + m, hi - m


@functools.lru_cache(maxsize=4)
def _angle_maps(camera: Camera) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bearing, elevation and radius of every pixel, computed once per camera."""
    grid = camera.pixel_grid()
    ray = camera.pixel_to_ray(grid)
    bearing = np.arctan2(ray[..., 1], ray[..., 0])
    elevation = np.arcsin(np.clip(ray[..., 2], -1.0, 1.0))
    radius = camera.radius_of(grid)
    for a in (bearing, elevation, radius):
        a.flags.writeable = False
    return bearing, elevation, radius


def region_mask(
    camera: Camera, detection: Detection, params: DoorStateParams
) -> tuple[tuple[slice, slice], np.ndarray]:
    """The wedge between the posts: (row/column slices of its bounding box, mask in the box)."""
    start, width = _span(detection)
    b_lo, b_hi = start + params.bearing_margin * width, start + (1 - params.bearing_margin) * width
    e_lo, e_hi = _elevation_band(camera, detection.post_segment, params)
    # the wedge's border, sampled in (bearing, elevation), gives its bounding box
    b, e = np.meshgrid(np.linspace(b_lo, b_hi, 33), np.linspace(e_lo, e_hi, 33))
    border = (b == b_lo) | (b == b_hi) | (e == e_lo) | (e == e_hi)
    uv = camera.pixel_of(b[border], e[border])
    pad = 2  # the sampled border may cut a little inside the curved wedge
    u0 = int(np.clip(np.floor(uv[:, 0].min()) - pad, 0, camera.width))
    u1 = int(np.clip(np.ceil(uv[:, 0].max()) + pad + 1, 0, camera.width))
    v0 = int(np.clip(np.floor(uv[:, 1].min()) - pad, 0, camera.height))
    v1 = int(np.clip(np.ceil(uv[:, 1].max()) + pad + 1, 0, camera.height))
    box = (slice(v0, v1), slice(u0, u1))
    bearing, elev, radius = (a[box] for a in _angle_maps(camera))
    rel = np.mod(bearing - b_lo, 2.0 * math.pi)
    mask = (
        (rel <= b_hi - b_lo)
        & (elev >= e_lo)
        & (elev <= e_hi)
        & (radius >= camera.blind_radius)
        & (radius <= camera.radius)
    )
    return box, mask


def texture(grey: np.ndarray, mask: np.ndarray, params: DoorStateParams) -> dict[str, float]:
    """Gradient magnitude, standard deviation and entropy of ``grey`` over ``mask``."""
    img: np.ndarray = grey.astype(np.float32)
    if params.blur_sigma > 0:
        img = cv2.GaussianBlur(img, (0, 0), params.blur_sigma)
    gx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=3) / 8.0  # /8: a unit ramp reads 1 per pixel
    gy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=3) / 8.0
    values = img[mask]
    hist, _ = np.histogram(values, bins=params.entropy_bins, range=(0.0, 256.0))
    p = hist[hist > 0] / values.size
    return {
        "gradient": float(np.hypot(gx, gy)[mask].mean()),
        "std": float(values.std()),
        "entropy": float(-(p * np.log2(p)).sum()),
    }


def scan_verdict(scan: Scan, detection: Detection, params: DoorStateParams) -> Evidence:
    """Failsafe: does the scan see noticeably beyond the posts between them?"""
    start, width = _span(detection)
    angles = scan.angles()
    ranges = np.asarray(scan.ranges, float)
    # no return (NaN, inf, beyond range_max) counts as far away
    ranges = np.where(np.isfinite(ranges) & (ranges <= scan.range_max), ranges, scan.range_max)
    rel = np.mod(angles - start, 2.0 * math.pi)
    m = params.bearing_margin * width
    inside = (rel >= m) & (rel <= width - m)
    post_ranges = []
    window = math.radians(params.scan_post_window_deg)
    for b in detection.post_bearing:
        off = np.abs(np.remainder(angles - b + math.pi, 2.0 * math.pi) - math.pi)
        near = off <= window
        post_ranges.append(
            float(ranges[near].min()) if near.any() else float(ranges[np.argmin(off)])
        )
    if not inside.any():
        return {"scan": ""}
    span_range = float(np.median(ranges[inside]))
    post_range = max(post_ranges)
    verdict = "open" if span_range >= post_range + params.scan_beyond_m else "closed"
    return {"scan": verdict, "scan_span_m": span_range, "scan_post_m": post_range}


def door_state(
    image: np.ndarray,
    camera: Camera,
    detection: Detection,
    scan: Scan | None,
    params: DoorStateParams | None = None,
) -> tuple[str, Evidence]:
    """("open" | "closed" | "", evidence) for a detection with both posts (§3.2)."""
    params = params or DoorStateParams()
    evidence: Evidence = {"visual": ""}
    if not all(detection.post_present):
        return "", evidence
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    box, mask = region_mask(camera, detection, params)
    evidence["pixels"] = float(mask.sum())
    if mask.sum() >= params.min_pixels:
        measures = texture(grey[box], mask, params)
        evidence.update(measures)
        evidence["visual"] = (
            "open" if measures[params.texture_measure] > params.open_threshold else "closed"
        )
    scan_says = ""
    if params.use_scan and scan is not None:
        evidence.update(scan_verdict(scan, detection, params))
        scan_says = str(evidence["scan"])
    visual = evidence["visual"]
    if visual == "open":
        return ("closed" if scan_says == "closed" else "open"), evidence
    return (str(visual) or scan_says), evidence
