"""The wall divided into areas by vertical lines (Lee §2), located with the range scan.

Each vertical line of the omni image gives a bearing. The scan gives the wall: a line fitted
(robustly, OpenCV's Huber M-estimator) to the scan points of each side of the robot, and each
vertical line's point on the wall is the scan hit at its bearing, taking the nearer of the two
bracketing samples, which is the occluding corner the camera sees at a depth step. An area
lies between two adjacent lines of a side:

- ends: its two line points projected onto the wall line, so an area is a stretch of the wall
  plane like a ``WallArea``: a recessed door seen from either side (front corner one side,
  back corner the other) is the same opening, and a recess's side wall seen obliquely has
  no width (lines less than ``min_area_width_m`` apart bound no area);
- width: the distance between its ends, along the wall;
- depth: median distance of the scan hits inside the area behind the wall line (+ deeper,
  the sign of ``WallArea.depth``).

Areas are kept in the world frame (the pose puts them there) by :class:`AreaMap`: an area seen
again in a later frame is the one whose two ends are both within ``association_distance_m``,
paired by minimum cost (scipy's assignment solver); across passes and with the truth areas
they are paired by overlap along the wall (:func:`match_by_overlap`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy.optimize import linear_sum_assignment

from doorbench.bayes.params import BayesParams
from doorbench.records import Pose2D, Scan

SIDES = {"left": np.pi / 2, "right": -np.pi / 2}  # sector centres, robot frame


def wrap(angle: np.ndarray | float) -> np.ndarray:
    """Angle(s) wrapped to (-pi, pi]."""
    a = np.asarray(angle, dtype=float)
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def to_world(points: np.ndarray, pose: Pose2D) -> np.ndarray:
    """Robot-frame 2-D points (..., 2) into the world frame of ``pose``."""
    c, s = np.cos(pose.theta), np.sin(pose.theta)
    x, y = points[..., 0], points[..., 1]
    return np.stack([pose.x + c * x - s * y, pose.y + s * x + c * y], axis=-1)


def to_robot(points: np.ndarray, pose: Pose2D) -> np.ndarray:
    """World 2-D points (..., 2) into the robot frame at ``pose``."""
    c, s = np.cos(pose.theta), np.sin(pose.theta)
    dx, dy = points[..., 0] - pose.x, points[..., 1] - pose.y
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


@dataclass(frozen=True)
class WallLine:
    """A wall line in the robot frame: a point on it, its direction, its normal (away)."""

    point: np.ndarray
    direction: np.ndarray
    normal: np.ndarray

    def depth(self, points: np.ndarray) -> np.ndarray:
        """Signed distance behind the wall line (+ away from the robot) of points (..., 2)."""
        return (points - self.point) @ self.normal

    def along(self, points: np.ndarray) -> np.ndarray:
        """Position of points (..., 2) along the wall line."""
        return (points - self.point) @ self.direction


def fit_wall_line(points: np.ndarray, band_m: float, refits: int = 3) -> WallLine | None:
    """The wall line through robot-frame points, None under 3 points.

    cv2.fitLine with the Huber M-estimator, then refitted (least squares) to the points
    within ``band_m`` of it, so recesses and open doors do not pull the wall towards them.
    """
    if len(points) < 3:
        return None
    pts = points.astype(np.float32)
    line = _line(cv2.fitLine(pts, cv2.DIST_HUBER, 0, 0.01, 0.01)[:, 0])
    for _ in range(refits):
        inliers = pts[np.abs(line.depth(pts)) <= band_m]
        if len(inliers) < 3:
            break
        line = _line(cv2.fitLine(inliers, cv2.DIST_L2, 0, 0.01, 0.01)[:, 0])
    return line


def _line(fit: np.ndarray) -> WallLine:
    vx, vy, x0, y0 = (float(v) for v in fit)
    direction = np.array([vx, vy])
    point = np.array([x0, y0])
    normal = np.array([-vy, vx])
    if normal @ point < 0:  # the robot (origin) is in front of the wall
        normal = -normal
    return WallLine(point, direction, normal)


def scan_points(scan: Scan, max_range_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Bearings and ranges of the scan's valid returns within ``max_range_m``."""
    r = np.asarray(scan.ranges, dtype=float)
    a = wrap(scan.angles())
    ok = np.isfinite(r) & (r >= scan.range_min) & (r <= min(scan.range_max, max_range_m))
    return a[ok], r[ok]


def range_at(bearings: np.ndarray, ranges: np.ndarray, b: float) -> float:
    """Range at bearing ``b``: the nearer of the two samples bracketing it (the occluder).

    ``bearings`` must be sorted; NaN when ``b`` lies outside them or in a gap wider than two
    sample steps (no return there).
    """
    i = int(np.searchsorted(bearings, b))
    if i == 0 or i == len(bearings):
        return float("nan")
    step = np.median(np.diff(bearings)) if len(bearings) > 2 else np.inf
    if bearings[i] - bearings[i - 1] > 2.5 * step:
        return float("nan")
    return float(min(ranges[i - 1], ranges[i]))


@dataclass(frozen=True)
class AreaObservation:
    """One area between two adjacent vertical lines seen in one frame."""

    side: str
    bearings: tuple[float, float]  # robot frame, in the order along the side's sector
    ends_world: np.ndarray  # (2, 2) the two line points on the wall line, world frame
    width_m: float  # along the wall line
    depth_m: float  # median depth of the interior behind the wall line, + deeper
    interior_bearings: np.ndarray  # scan hits inside the area (robot frame), for DK
    interior_ranges: np.ndarray


def merge_bearings(bearings: np.ndarray, merge_rad: float) -> np.ndarray:
    """Sorted bearings with runs closer than ``merge_rad`` replaced by their mean."""
    b = np.sort(np.asarray(bearings, dtype=float))
    if len(b) == 0:
        return b
    groups = np.concatenate([[0], np.cumsum(np.diff(b) > merge_rad)])
    return np.array([b[groups == g].mean() for g in range(groups[-1] + 1)])


def segment_areas(
    bearings: np.ndarray, scan: Scan, pose: Pose2D, params: BayesParams
) -> list[AreaObservation]:
    """Areas between adjacent vertical lines on each side wall, located with the scan."""
    scan_b, scan_r = scan_points(scan, params.max_range_m)
    half = np.radians(params.sector_half_width_deg)
    inset = np.radians(params.edge_inset_deg)
    lines = wrap(np.asarray(bearings, dtype=float))
    out: list[AreaObservation] = []
    for side, centre in SIDES.items():
        # work in angles relative to the sector centre, so a sector never wraps
        rel_scan = wrap(scan_b - centre)
        keep = np.abs(rel_scan) <= half
        order = np.argsort(rel_scan[keep])
        rb, rr = rel_scan[keep][order], scan_r[keep][order]
        xy = np.stack([rr * np.cos(rb + centre), rr * np.sin(rb + centre)], axis=-1)
        wall = fit_wall_line(xy, params.depth_tolerance_m)
        if wall is None:
            continue
        rel_lines = wrap(lines - centre)
        rel_lines = merge_bearings(
            rel_lines[np.abs(rel_lines) <= half], np.radians(params.merge_bearing_deg)
        )
        ends = []
        for b in rel_lines:
            r = range_at(rb, rr, b)
            if np.isfinite(r):
                ends.append((b, np.array([r * np.cos(b + centre), r * np.sin(b + centre)])))
        for (b0, e0), (b1, e1) in zip(ends[:-1], ends[1:], strict=True):
            s0, s1 = float(wall.along(e0)), float(wall.along(e1))
            if abs(s1 - s0) < params.min_area_width_m:
                continue
            span = b1 - b0
            pad = min(inset, 0.25 * span)
            inside = (rb > b0 + pad) & (rb < b1 - pad)
            depth = (
                float(np.median(wall.depth(xy[inside])))
                if inside.any()
                else float(np.mean(wall.depth(np.stack([e0, e1]))))
            )
            on_wall = wall.point + np.outer([s0, s1], wall.direction)
            out.append(
                AreaObservation(
                    side=side,
                    bearings=(float(wrap(b0 + centre)), float(wrap(b1 + centre))),
                    ends_world=to_world(on_wall, pose),
                    width_m=abs(s1 - s0),
                    depth_m=depth,
                    interior_bearings=wrap(rb[inside] + centre),
                    interior_ranges=rr[inside],
                )
            )
    return out


def _ordered_distance(a: np.ndarray, b: np.ndarray) -> float:
    return max(math.dist(a[0], b[0]), math.dist(a[1], b[1]))


def end_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest end-to-end distance of each pair of segments ``a`` (n, 2, 2) and ``b``
    (m, 2, 2), whichever way round they are: (n, m), in one array operation (association
    runs on every frame of a pass)."""
    d = a[:, None, :, None, :] - b[None, :, None, :, :]  # (n, m, end of a, end of b, xy)
    e = np.sqrt((d * d).sum(axis=-1))
    same = np.maximum(e[..., 0, 0], e[..., 1, 1])
    swapped = np.maximum(e[..., 0, 1], e[..., 1, 0])
    return np.minimum(same, swapped)


def associate(
    existing: list[np.ndarray], new: list[np.ndarray], gate: float
) -> list[tuple[int, int]]:
    """Pairs (existing index, new index) by minimum total end distance, each within ``gate``."""
    if not existing or not new:
        return []
    cost = end_distances(np.asarray(existing, float), np.asarray(new, float))
    rows, cols = linear_sum_assignment(np.where(cost <= gate, cost, 1e6))
    return [(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if cost[r, c] <= gate]


@dataclass
class TrackedArea:
    """An area kept in the world frame through a pass, with every observation of it."""

    id: int
    ends: list[np.ndarray] = field(default_factory=list)  # (2, 2) each, first's orientation
    widths: list[float] = field(default_factory=list)
    depths: list[float] = field(default_factory=list)
    knobs: list[bool] = field(default_factory=list)

    _mean: np.ndarray | None = field(default=None, repr=False, compare=False)

    def mean_ends(self) -> np.ndarray:
        if self._mean is None:  # association asks on every frame: computed once per change
            self._mean = np.mean(self.ends, axis=0)
        return self._mean

    def width(self) -> float:
        return float(np.median(self.widths))

    def depth(self) -> float:
        return float(np.median(self.depths))

    def knob_share(self) -> float:
        return float(np.mean(self.knobs))

    def merge(self, other: TrackedArea) -> None:
        """Take over another record's observations (the same area seen twice over)."""
        for e, w, d, k in zip(other.ends, other.widths, other.depths, other.knobs, strict=True):
            self._append(e, w, d, k)

    def add(self, obs: AreaObservation, knob: bool) -> None:
        self._append(obs.ends_world, obs.width_m, obs.depth_m, knob)

    def _append(self, e: np.ndarray, width: float, depth: float, knob: bool) -> None:
        if self.ends and _ordered_distance(e, self.ends[0]) > _ordered_distance(
            e[::-1], self.ends[0]
        ):
            e = e[::-1]  # keep every observation's ends in the first one's order
        self.ends.append(e)
        self._mean = None
        self.widths.append(width)
        self.depths.append(depth)
        self.knobs.append(knob)


class AreaMap:
    """The areas of one pass in the world frame, built frame by frame."""

    def __init__(self, params: BayesParams) -> None:
        self.params = params
        self.areas: list[TrackedArea] = []

    def add(self, observations: list[AreaObservation], knobs: list[bool]) -> None:
        """Fold one frame's areas in: the same area again, or a new one."""
        pairs = associate(
            [a.mean_ends() for a in self.areas],
            [o.ends_world for o in observations],
            self.params.association_distance_m,
        )
        matched = {j: i for i, j in pairs}
        for j, (obs, knob) in enumerate(zip(observations, knobs, strict=True)):
            if j in matched:
                self.areas[matched[j]].add(obs, knob)
            else:
                area = TrackedArea(id=len(self.areas))
                area.add(obs, knob)
                self.areas.append(area)

    def kept(self) -> list[TrackedArea]:
        """The pass's areas: each seen at least ``min_observations`` times, duplicates merged.

        An area seen from far off may not pass the end gate and start a second record; a
        record overlapping a better-seen one by ``min_overlap_iou`` is folded into it.
        """
        kept: list[TrackedArea] = []
        for a in sorted(self.areas, key=lambda t: (-len(t.widths), t.id)):
            if len(a.widths) < self.params.min_observations:
                continue
            mine = a.mean_ends()
            same = next(
                (
                    k
                    for k in kept
                    if overlap_iou(mine, k.mean_ends(), self.params.max_lateral_m)
                    >= self.params.min_overlap_iou
                ),
                None,
            )
            if same is None:
                kept.append(a)
            else:
                same.merge(a)
        return kept


def overlap_iou(a: np.ndarray, b: np.ndarray, max_lateral_m: float) -> float:
    """Overlap (IoU) of segment ``a`` with ``b`` along ``b``'s line; 0 if ``a`` lies off it."""
    d = b[1] - b[0]
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        return 0.0
    u = d / length
    normal = np.array([-u[1], u[0]])
    if abs((a.mean(axis=0) - b[0]) @ normal) > max_lateral_m:
        return 0.0
    s0, s1 = np.sort((a - b[0]) @ u)
    inter = max(0.0, min(s1, length) - max(s0, 0.0))
    union = max(s1, length) - min(s0, 0.0)
    return inter / union if union > 0 else 0.0


def match_by_overlap(
    areas: list[np.ndarray], others: list[np.ndarray], params: BayesParams
) -> list[int | None]:
    """For each area, the index of the ``others`` segment it overlaps most (one to one)."""
    out: list[int | None] = [None] * len(areas)
    if not areas or not others:
        return out
    iou = np.array([[overlap_iou(a, b, params.max_lateral_m) for b in others] for a in areas])
    rows, cols = linear_sum_assignment(-iou)
    for r, c in zip(rows, cols, strict=True):
        if iou[r, c] >= params.min_overlap_iou:
            out[int(r)] = int(c)
    return out
