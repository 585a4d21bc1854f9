"""Pair one frame's detections with its labelled doors (design notes, Metrics: Match).

Cost of a pair = the largest bearing error over the posts both have. Posts are paired
order-free (a single-post detection cannot know which post of the door it saw), so the
cost is the smallest, over injective pairings of the detection's posts with the label's
visible posts, of the largest wrapped bearing difference. Pairs are chosen by minimum cost
with scipy's ``linear_sum_assignment``; a pair counts only within the tolerance, and
infeasible pairs cost more than any set of feasible ones, so the number of counted pairs is
maximised first (a detection that could match two doors takes the one that frees the other
for a second detection).

Outcomes: a matched detection of a *counted* door is a true positive; unmatched counted
doors are false negatives; unmatched detections are false positives. A door is counted
when it is detectable (``label.pattern != ''``: a perfect extractor would see a pattern)
and within ``max_distance_m`` (Posada §3.2: doors are first detected at about 2-3 m; §4:
the robot is guided to the door's vicinity, remote doors need not be detected). Doors not
counted are matched in a second round against the detections left over: such a detection
is *ignored*, neither a true nor a false positive (the door is really there, but finding it
or not is not held for or against the detector); a detectable door beyond the range that
nobody found is *unseen* (not a miss; kept for the curve of recall against distance).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from doorbench.records import Detection, DoorLabel


@dataclass(frozen=True)
class MatchParams:
    """How detections are matched and how results are binned (design notes, Metrics)."""

    bearing_tolerance_deg: float = 3.0  # design notes, Metrics: "default 3°"
    confidence: float = 0.95  # level of the Wilson intervals on every rate
    # Posada §3.2 "detected ... for the first time at ... about two to three meters"; §4 the
    # robot is guided to the vicinity of the door: doors farther away are not counted.
    max_distance_m: float = 3.0
    distance_bins_m: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0)  # last bin open
    # False negatives by cause (first rule that applies; evaluation choices, not paper values)
    occlusion_cause: float = 0.25  # occluded fraction of the door's span from which it counts
    far_cause_m: float = 2.0  # farther than this: "distance" (Posada §3.2: first seen at 2-3 m)
    contrast_cause: float = 0.15  # case/wall contrast below this: "contrast"
    distractor_margin_deg: float = (
        3.0  # a false door this close to a distractor's span is blamed on it
    )

    def __post_init__(self) -> None:
        if self.bearing_tolerance_deg <= 0:
            raise ValueError("bearing_tolerance_deg must be positive")
        if self.max_distance_m <= 0:
            raise ValueError("max_distance_m must be positive")
        if not 0 < self.confidence < 1:
            raise ValueError("confidence must lie in (0, 1)")
        if (
            list(self.distance_bins_m) != sorted(self.distance_bins_m)
            or len(self.distance_bins_m) < 2
        ):
            raise ValueError("distance_bins_m must be at least two increasing edges")


def wrap(angle: float | np.ndarray) -> float | np.ndarray:
    """Angle wrapped into (-pi, pi]."""
    return np.arctan2(np.sin(angle), np.cos(angle))


def angle_error(a: float, b: float) -> float:
    """Absolute wrapped difference of two bearings (rad)."""
    return abs(math.atan2(math.sin(a - b), math.cos(a - b)))


def detection_posts(det: Detection) -> list[float]:
    return [b for b, present in zip(det.post_bearing, det.post_present, strict=True) if present]


def pair_cost(det: Detection, door: DoorLabel) -> float:
    """Largest bearing error over the posts both have, posts paired order-free (rad)."""
    return float(cost_matrix([det], [door])[0, 0])


def cost_matrix(detections: Sequence[Detection], doors: Sequence[DoorLabel]) -> np.ndarray:
    """:func:`pair_cost` of every detection (rows) with every door (columns), as arrays.

    A detection and a door have at most two posts each: with two each, the cost is the
    better of the two pairings (each the larger of its two errors); when either has one,
    the smallest error of that post to the other's; with none, infinite.
    """
    n, m = len(detections), len(doors)
    if not n or not m:
        return np.zeros((n, m))
    d = np.array([det.post_bearing for det in detections], float)
    d_has = np.array([det.post_present for det in detections], bool)
    lab = np.array([door.post_bearing for door in doors], float)
    lab_has = np.array([door.post_visible for door in doors], bool)
    lab_has[~lab_has.any(axis=1)] = True  # no visible post: both (only used for ignoring)
    diff = d[:, None, :, None] - lab[None, :, None, :]  # (n, m, detection post, door post)
    err = np.abs(np.arctan2(np.sin(diff), np.cos(diff)))
    shared = d_has[:, None, :, None] & lab_has[None, :, None, :]
    one = np.where(shared, err, np.inf).min(axis=(2, 3))
    paired = np.minimum(
        np.maximum(err[..., 0, 0], err[..., 1, 1]), np.maximum(err[..., 0, 1], err[..., 1, 0])
    )
    two = np.logical_and.outer(d_has.all(axis=1), lab_has.all(axis=1))
    return np.where(two, paired, one)


@dataclass(frozen=True)
class Pair:
    det: int  # index into the frame's detections
    door: int  # index into the frame's doors
    error: float  # pair cost, rad


@dataclass(frozen=True)
class FrameMatch:
    """Outcome of one frame: indices into the detections and doors handed to :func:`match_frame`."""

    true_positives: tuple[Pair, ...]
    false_positives: tuple[int, ...]
    false_negatives: tuple[int, ...]
    ignored: tuple[Pair, ...]  # detections of doors that are not counted
    unseen: tuple[int, ...] = ()  # detectable doors beyond the range that nobody found


def _assign(costs: np.ndarray, tolerance: float) -> list[tuple[int, int, float]]:
    """Minimum-cost assignment that first maximises the number of pairs within tolerance."""
    if costs.size == 0:
        return []
    feasible = costs <= tolerance
    big = (
        tolerance * (min(costs.shape) + 1) + 1.0
    )  # any infeasible pair costs more than all feasible
    rows, cols = linear_sum_assignment(np.where(feasible, costs, big))
    return [
        (int(r), int(c), float(costs[r, c]))
        for r, c in zip(rows, cols, strict=True)
        if feasible[r, c]
    ]


def match_frame(
    detections: Sequence[Detection], doors: Sequence[DoorLabel], params: MatchParams
) -> FrameMatch:
    """Match one frame (see the module docstring for the rules)."""
    tol = math.radians(params.bearing_tolerance_deg)
    costs = cost_matrix(detections, doors)
    real = [j for j, lab in enumerate(doors) if counted(lab, params)]
    hidden = [j for j, lab in enumerate(doors) if not counted(lab, params)]
    tps = [Pair(r, real[c], e) for r, c, e in _assign(costs[:, real], tol)]
    left = [i for i in range(len(detections)) if i not in {p.det for p in tps}]
    ignored = [Pair(left[r], hidden[c], e) for r, c, e in _assign(costs[np.ix_(left, hidden)], tol)]
    used = {p.det for p in tps} | {p.det for p in ignored}
    found = {p.door for p in tps} | {p.door for p in ignored}
    return FrameMatch(
        true_positives=tuple(sorted(tps, key=lambda p: p.det)),
        false_positives=tuple(i for i in range(len(detections)) if i not in used),
        false_negatives=tuple(j for j in real if j not in found),
        ignored=tuple(sorted(ignored, key=lambda p: p.det)),
        unseen=tuple(j for j in hidden if doors[j].detectable and j not in found),
    )


def counted(door: DoorLabel, params: MatchParams) -> bool:
    """Does finding or missing this door count (detectable and within range)?"""
    return door.detectable and door.distance <= params.max_distance_m


def detection_bearing(det: Detection) -> float:
    """Where a detection points: the circular mean of its posts (rad)."""
    posts = detection_posts(det)
    return float(math.atan2(sum(math.sin(b) for b in posts), sum(math.cos(b) for b in posts)))


def in_span(bearing: float, span: tuple[float, float], margin: float) -> bool:
    """Is ``bearing`` within ``margin`` of the CCW span from ``span[0]`` to ``span[1]``?"""
    width = (span[1] - span[0]) % (2 * math.pi)
    offset = (bearing - span[0]) % (2 * math.pi)
    return offset <= width + margin or offset >= 2 * math.pi - margin
