"""Geometric verification of Posada's door candidates (beyond the paper): the detector
variant ``posada+geometry``.

With the mount height known, a post whose lower end is its foot on the floor gives its
distance (the floor point seen at that elevation below the horizon), so a candidate has a
metric width, a lintel height and post feet. What no door can be is rejected, each for one
reason (:data:`REASONS`):

* ``posts off the floor``: a post's lower end above the horizon, or, taken as its foot, one
  that puts the lintel above any room (``max_room_height_m``): windows, pictures, shelves;
* ``lintel height``: the lintel (or the posts' tops) outside ``lintel_height_m`` above the
  floor: wall-ceiling edges with room corners as posts, furniture tops;
* ``width``: post to post outside the single and the double door widths;
* ``ambiguous, unmeasured``: a candidate of the patterns Posada §2.3 leaves out as ambiguous
  (i: two single posts, j: one post and a single lintel) with no post foot seen. Measured in
  metres they are not ambiguous, so ``posada+geometry`` finds and is scored on i and j too.

A post whose lower end is cut by the ring the detector sees (within ``foot_margin_deg`` of
its lowest elevation: the rim, or the blind disc, less ``edges.mask_margin``) has no foot:
its distance is taken from its top at the nominal door height (``patterns.door_height_m``)
and only the width is checked with it. A post whose top is cut by that ring (on a low mount
a near door's top is inside the blind disc) gives a lower bound of the height only. The rest
are scored by how near their lintel is to the nominal height. Parameters:
:class:`~doorbench.detect.rig.DoorGeometry` (``detector.rig``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from doorbench.camera import Camera
from doorbench.detect.pipeline import DetectorParams, downstream_matches, upstream
from doorbench.detect.registry import (
    Detector,
    DetectorOutput,
    Rejection,
    register_detector,
    scored_patterns,
)
from doorbench.detect.rig import DoorGeometry, effective_params
from doorbench.records import Detection, Frame

REASONS = ("posts off the floor", "lintel height", "width", "ambiguous, unmeasured")
AMBIGUOUS = "ij"  # Posada §2.3 leaves i and j out as ambiguous; measured in metres they are not


@dataclass(frozen=True)
class DoorMeasure:
    """A candidate in metres: its width (post to post at the top corners; NaN when a post's
    distance cannot be had), its lintel height above the floor (NaN when no post foot is
    seen; a lower bound when ``top_cut``), and which posts had their foot seen."""

    width_m: float
    lintel_height_m: float
    feet: tuple[bool, bool]
    off_floor: bool  # a post's lower end is above the horizon
    top_cut: bool = False  # a top corner at the edge of the ring the detector sees


def ring_elevations(camera: Camera, margin_px: float = 0.0) -> tuple[float, float]:
    """Lowest and highest elevation (rad) of the ring the edge stage keeps: the usable ring
    shrunk by ``margin_px`` (``edges.mask_margin``) at the rim and at the blind disc. A line
    ending there was cut by the ring, not by the object."""
    r = np.array([camera.blind_radius + margin_px, camera.radius - margin_px])
    e = camera.elevation_of_radius(np.maximum(r, 0.0))
    return float(e.min()), float(e.max())


def _corner_elevations(d: Detection, camera: Camera) -> np.ndarray:
    """Elevation (rad) of each top corner: the lintel's end on that side (the lintel runs
    counter-clockwise from post 0's side), else the post's top."""
    if d.has_lintel:
        return np.asarray(camera.elevation(d.lintel_segment.as_array()))
    tops = np.array([d.post_segment[k].as_array()[0] for k in range(2)])
    return np.asarray(camera.elevation(tops))


def measure(
    d: Detection,
    camera: Camera,
    geo: DoorGeometry,
    door_height_m: float,
    ring: tuple[float, float] | None = None,
) -> DoorMeasure:
    """The candidate's metric width and lintel height (see the module docstring); ``ring``:
    :func:`ring_elevations` of the detector (default: the whole usable ring)."""
    m = camera.mount_height_m
    lowest, highest = ring or camera.elevation_range()
    margin = math.radians(geo.foot_margin_deg)
    corner = _corner_elevations(d, camera)
    dist = [math.nan, math.nan]
    feet = [False, False]
    off_floor = False
    cut = [False, False]
    heights = []
    for k in range(2):
        if not d.post_present[k]:
            continue
        cut[k] = float(corner[k]) > highest - margin
        foot = float(camera.elevation(d.post_segment[k].as_array()[1]))
        if foot >= 0.0:
            off_floor = True
        elif foot - lowest > margin:
            feet[k] = True
            dist[k] = m / math.tan(-foot)
            heights.append(m + dist[k] * math.tan(float(corner[k])))
    height = float(np.mean(heights)) if heights else math.nan
    # the corners' height, for posts without a foot: the measured one unless cut
    at = height if heights and not any(cut) else door_height_m
    for k in range(2):
        if math.isnan(dist[k]) and not cut[k]:
            rise = math.tan(float(corner[k]))
            dist[k] = (at - m) / rise if rise * (at - m) > 0 else math.nan
    b = d.post_bearing
    p = [(dist[k] * math.cos(b[k]), dist[k] * math.sin(b[k])) for k in range(2)]
    width = math.hypot(p[0][0] - p[1][0], p[0][1] - p[1][1])
    return DoorMeasure(width, height, (feet[0], feet[1]), off_floor, any(cut))


def verdict(mm: DoorMeasure, geo: DoorGeometry, pattern: str = "") -> str | None:
    """Why no door can be this (one of :data:`REASONS`), or None; a candidate of an
    ambiguous ``pattern`` (i, j) must have been measured (a post foot seen) to be a door."""
    h = mm.lintel_height_m
    if mm.off_floor or (not math.isnan(h) and h > geo.max_room_height_m):
        return REASONS[0]
    lo, hi = geo.lintel_height_m
    low_ok = mm.top_cut or lo <= h  # a cut top bounds the height from below only
    if not math.isnan(h) and not (low_ok and h <= hi):
        return REASONS[1]
    w = mm.width_m
    (s0, s1), (d0, d1) = geo.single_width_m, geo.double_width_m
    if not (math.isnan(w) and mm.top_cut) and (
        math.isnan(w) or not (s0 <= w <= s1 or d0 <= w <= d1)
    ):  # a post with its top cut and no foot has nothing to measure the width by
        return REASONS[2]
    if pattern and pattern in AMBIGUOUS and math.isnan(h):
        return REASONS[3]
    return None


def fit(mm: DoorMeasure, geo: DoorGeometry, door_height_m: float) -> float:
    """How well an accepted door fits: 1 at the nominal lintel height, 0.5 at the range's
    end; 0.75 when no foot was seen to measure it."""
    if math.isnan(mm.lintel_height_m):
        return 0.75
    lo, hi = geo.lintel_height_m
    half = max(hi - door_height_m, door_height_m - lo, 1e-9)
    return 1.0 - 0.5 * min(1.0, abs(mm.lintel_height_m - door_height_m) / half)


def verify(
    detections: tuple[Detection, ...], camera: Camera, params: DetectorParams
) -> tuple[tuple[Detection, ...], tuple[Rejection, ...]]:
    """The candidates a door can be (scored by fit), and the others with their reason."""
    geo, h0 = params.rig, params.patterns.door_height_m
    ring = ring_elevations(camera, params.edges.mask_margin)
    kept, rejected = [], []
    for d in detections:
        mm = measure(d, camera, geo, h0, ring)
        reason = verdict(mm, geo, d.pattern)
        if reason is None:
            kept.append(dataclasses.replace(d, score=d.score * fit(mm, geo, h0)))
        else:
            rejected.append(Rejection(d, reason))
    return tuple(kept), tuple(rejected)


@functools.lru_cache(maxsize=16)
def candidate_params(params: DetectorParams, camera: Camera) -> DetectorParams:
    """The concrete split parameters of ``posada+geometry`` on ``camera``, the ambiguous
    patterns enabled beside the configured ones (computed once, not per frame)."""
    p = effective_params(dataclasses.replace(params, extractor="split"), camera)
    known = {spec.name for spec in p.patterns.table}
    enabled = "".join(c for c in scored_patterns(NAME, p.patterns.patterns_enabled) if c in known)
    patterns = dataclasses.replace(p.patterns, patterns_enabled=enabled)
    return dataclasses.replace(p, patterns=patterns)


def _detect(frame: Frame, camera: Camera, params: DetectorParams, shared: dict) -> DetectorOutput:
    p = candidate_params(params, camera)
    edges, contours = upstream(frame.image, camera, p, shared.get("edges"))
    lines, matches = downstream_matches(contours, camera, p)
    kept, rejected = verify(tuple(m.detection for m in matches), camera, p)
    return DetectorOutput(kept, lines, rejected)


NAME = "posada+geometry"
register_detector(
    Detector(
        NAME,
        "split + geometric check (metric width, lintel, feet; patterns i, j verified)",
        _detect,
        reasons=REASONS,
        also_scored=AMBIGUOUS,
    )
)
