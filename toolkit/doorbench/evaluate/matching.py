"""Pair one frame's detections with its labelled doors (design notes, Metrics: Match).

Cost of a pair = the largest bearing error over the posts both have. Posts are paired
order-free (a single-post detection cannot know which post of the door it saw), so the
cost is the smallest, over injective pairings of the detection's posts with the label's
visible posts, of the largest wrapped bearing difference. Pairs are chosen by minimum cost
with scipy's ``linear_sum_assignment`` (not needed when no two pairs within the tolerance
share a detection or a door); a pair counts only within the tolerance, and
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
from numba import njit
from scipy.optimize import linear_sum_assignment

from doorbench.nanops import maximum, minimum
from doorbench.params import Fraction, NonNegative, OpenFraction, Positive, digest
from doorbench.records import Detection, DoorLabel


@dataclass(frozen=True)
class MatchParams:
    """How detections are matched and how results are binned (design notes, Metrics)."""

    bearing_tolerance_deg: Positive = 3.0  # design notes, Metrics: "default 3°"
    confidence: OpenFraction = 0.95  # level of the Wilson intervals on every rate
    # Posada §3.2 "detected ... for the first time at ... about two to three meters"; §4 the
    # robot is guided to the vicinity of the door: doors farther away are not counted.
    max_distance_m: NonNegative = 3.0
    distance_bins_m: tuple[NonNegative, ...] = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0)  # last bin open
    # False negatives by cause (first rule that applies; evaluation choices, not paper values)
    occlusion_cause: Fraction = 0.25  # occluded fraction of the door's span from which it counts
    # farther than this: "distance" (Posada §3.2: first seen at 2-3 m)
    far_cause_m: NonNegative = 2.0
    contrast_cause: Fraction = 0.15  # case/wall contrast below this: "contrast"
    # a false door this close to a distractor's span is blamed on it
    distractor_margin_deg: NonNegative = 3.0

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

    @property
    def key(self) -> str:
        """What a frame's match outcome depends on besides its doors and detections: the key
        under which tuning caches prepared doors and outcomes."""
        return digest(self)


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
    return float(FrameDoors.of([door], MatchParams()).costs([det])[0, 0])


@dataclass(frozen=True)
class FrameDoors:
    """A frame's labelled doors as matching needs them, prepared once (a sweep matches the
    same frame again and again): post bearings and visibility as arrays, and which doors
    are counted under the match parameters."""

    doors: Sequence[DoorLabel]
    bearing: np.ndarray  # (m, 2) rad
    visible: np.ndarray  # (m, 2) bool
    real: list[int]  # counted doors
    hidden: list[int]  # the others

    @classmethod
    def of(cls, doors: Sequence[DoorLabel], params: MatchParams) -> FrameDoors:
        return cls(
            doors,
            np.array([door.post_bearing for door in doors], float).reshape(-1, 2),
            np.array([door.post_visible for door in doors], bool).reshape(-1, 2),
            [j for j, lab in enumerate(doors) if counted(lab, params)],
            [j for j, lab in enumerate(doors) if not counted(lab, params)],
        )

    def costs(self, detections: Sequence[Detection]) -> np.ndarray:
        """:func:`pair_cost` of every detection (rows) with every door (columns).

        The wrapped post errors are numpy's (its SIMD sin, cos and arctan2); the choice
        among them is :func:`_pair_costs`.
        """
        n, m = len(detections), len(self.doors)
        if not n or not m:
            return np.zeros((n, m))
        d = np.array([det.post_bearing for det in detections], float)
        d_has = np.array([det.post_present for det in detections], bool)
        diff = d[:, None, :, None] - self.bearing[None, :, None, :]  # (n, m, det post, door post)
        return _pair_costs(np.abs(np.arctan2(np.sin(diff), np.cos(diff))), d_has, self.visible)


@njit(cache=True)
def _pair_costs(err, d_has, lab_has):  # type: ignore[no-untyped-def]
    """Costs from the post errors ``err[i, j, k, l]`` (detection i's post k, door j's post l).

    A detection and a door have at most two posts each: with two each, the cost is the
    better of the two pairings (each the larger of its two errors); when either has one,
    the smallest error of that post to the other's; with none, infinite. A door with no
    visible post counts both (only used for ignoring).
    """
    n, m = err.shape[0], err.shape[1]
    out = np.empty((n, m))
    for j in range(m):
        both_hidden = not lab_has[j, 0] and not lab_has[j, 1]
        has0, has1 = lab_has[j, 0] or both_hidden, lab_has[j, 1] or both_hidden
        for i in range(n):
            e = err[i, j]
            if d_has[i, 0] and d_has[i, 1] and has0 and has1:
                out[i, j] = minimum(maximum(e[0, 0], e[1, 1]), maximum(e[0, 1], e[1, 0]))
                continue
            best = np.inf
            for k in range(2):
                if d_has[i, k]:
                    if has0:
                        best = minimum(best, e[k, 0])
                    if has1:
                        best = minimum(best, e[k, 1])
            out[i, j] = best
    return out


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


def _assign(
    costs: np.ndarray,
    table: list[list[float]],
    rows: Sequence[int],
    cols: Sequence[int],
    tol: float,
) -> list[tuple[int, int, float]]:
    """Minimum-cost assignment of ``rows`` to ``cols`` of ``costs`` (``table`` is
    ``costs.tolist()``) that first maximises the number of pairs within tolerance; the
    (row, column, cost) of those pairs.

    Infeasible pairs cost more than any set of feasible ones, so every minimum-cost
    assignment holds as many feasible pairs as possible. When no two feasible pairs share a
    row or a column, that maximum is all of them, one set only: it is what the assignment
    keeps, whatever the costs, and no solver is needed (most frames: each detection near
    one door).
    """
    hits = [(i, j) for i in rows for j in cols if table[i][j] <= tol]
    if len({i for i, _ in hits}) == len(hits) == len({j for _, j in hits}):
        return [(i, j, table[i][j]) for i, j in hits]
    sub = costs[np.ix_(rows, cols)]
    feasible = sub <= tol
    big = tol * (min(sub.shape) + 1) + 1.0  # any infeasible pair costs more than all feasible
    r, c = linear_sum_assignment(np.where(feasible, sub, big))
    return [
        (rows[a], cols[b], float(sub[a, b])) for a, b in zip(r, c, strict=True) if feasible[a, b]
    ]


def match_frame(
    detections: Sequence[Detection], doors: Sequence[DoorLabel], params: MatchParams
) -> FrameMatch:
    """Match one frame (see the module docstring for the rules)."""
    return match_doors(detections, FrameDoors.of(doors, params), params)


def match_doors(
    detections: Sequence[Detection], doors: FrameDoors, params: MatchParams
) -> FrameMatch:
    """:func:`match_frame` on a frame's doors prepared once (a sweep matches the same frame
    again and again): pairs with counted doors (true positives) first, then the detections
    left with the doors not counted (ignored)."""
    tol = math.radians(params.bearing_tolerance_deg)
    costs = doors.costs(detections)
    table = costs.tolist()
    n = len(detections)
    tps = sorted(_assign(costs, table, range(n), doors.real, tol))
    taken = {i for i, _, _ in tps}
    left = [i for i in range(n) if i not in taken]
    ignored = sorted(_assign(costs, table, left, doors.hidden, tol))
    used = taken | {i for i, _, _ in ignored}
    found = {j for _, j, _ in tps} | {j for _, j, _ in ignored}
    return FrameMatch(
        true_positives=tuple(Pair(*p) for p in tps),
        false_positives=tuple(i for i in range(n) if i not in used),
        false_negatives=tuple(j for j in doors.real if j not in found),
        ignored=tuple(Pair(*p) for p in ignored),
        unseen=tuple(j for j in doors.hidden if doors.doors[j].detectable and j not in found),
    )


def counted(door: DoorLabel, params: MatchParams) -> bool:
    """Does finding or missing this door count (detectable and within range)? A door of
    unknown distance counts: a person saw it, nothing says it is beyond the range."""
    return door.detectable and (door.distance is None or door.distance <= params.max_distance_m)


def detection_bearing(det: Detection) -> float:
    """Where a detection points: the circular mean of its posts (rad)."""
    posts = detection_posts(det)
    return float(math.atan2(sum(math.sin(b) for b in posts), sum(math.cos(b) for b in posts)))


def in_span(bearing: float, span: tuple[float, float], margin: float) -> bool:
    """Is ``bearing`` within ``margin`` of the CCW span from ``span[0]`` to ``span[1]``?"""
    width = (span[1] - span[0]) % (2 * math.pi)
    offset = (bearing - span[0]) % (2 * math.pi)
    return offset <= width + margin or offset >= 2 * math.pi - margin
