"""Line processing of Posada §2.2 (Fig. 2 d-h): split, classify, select, merge, double lines.

1. Split segmentation (eq. 1-2, :func:`doorbench.detect.extractors.split_segments`).
2. Classification by the angle between a segment and the radial line through the principal
   point and the segment's midpoint: vertical (a post candidate: vertical world lines image
   as radial lines) within 15 deg, horizontal beyond 45 deg, the rest discarded.
3. Selection of horizontal candidates (lintels): length 5-20 % of the image radius, distance
   to the centre (mean over the end points, see :func:`select_lintels`) 17-28 % of the
   radius; or, with ``lintel_band="elevation"``, the same band as elevation angles (defaults:
   the default rig's elevations at 28 % and 17 %), so other rigs keep the band's meaning.
4. Merging of collinear vertical segments whose gap is small against their length.
5. Double lines: parallel, nearby lines of similar length, paired and represented by their
   centre line.

The paper gives no numbers for steps 4-5 nor a minimal segment length; the defaults below
are chosen for the default rig and marked so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numba import njit

from doorbench.camera import Camera
from doorbench.detect.extractors import split_segments
from doorbench.detect.linking import Contours
from doorbench.errors import DoorbenchError
from doorbench.params import Degrees90, ElevationDeg, Fraction, NonNegative, Positive


@dataclass(frozen=True)
class LineParams:
    """Parameters of line processing (Posada §2.2)."""

    split_tolerance: Positive = 2.0  # px, Posada §2.2 ("less than 2 pixels")
    min_length: NonNegative = 6.0  # px, shortest segment kept (not in the paper)
    vertical_max_deg: Degrees90 = 15.0  # Posada §2.2
    horizontal_min_deg: Degrees90 = 45.0  # Posada §2.2
    lintel_length: tuple[Fraction, Fraction] = (0.05, 0.20)  # fraction of the radius, Posada §2.2
    lintel_band: Literal["radius", "elevation"] = "radius"
    lintel_radius: tuple[Fraction, Fraction] = (0.17, 0.28)  # fraction of the radius, Posada §2.2
    # default rig at 28 %, 17 %
    lintel_elevation_deg: tuple[ElevationDeg, ElevationDeg] = (15.69, 40.18)
    # collinear: directions within this, or within what the shorter segment's length
    # resolves (atan(merge_offset / length)); not in the paper
    merge_angle_deg: Degrees90 = 3.0
    merge_offset: NonNegative = 2.0  # px, collinear: end points within this of the other line
    merge_gap_ratio: NonNegative = 0.5  # gap at most this times the sum of the two lengths
    # parallel: directions within this (not in the paper); the two radial lines of a double
    # post differ in direction by their bearing difference, several degrees at 1-2 m
    double_angle_deg: Degrees90 = 10.0
    # px, separation of a double line
    double_distance: tuple[NonNegative, NonNegative] = (2.0, 12.0)
    double_length_ratio: Fraction = 0.5  # similar length: shorter / longer at least this
    double_overlap: Fraction = 0.5  # the pair overlaps along its direction by this of the shorter

    def __post_init__(self) -> None:
        for name in ("lintel_length", "lintel_radius", "lintel_elevation_deg", "double_distance"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise DoorbenchError(f"lines.{name}: expected (low, high), got ({lo}, {hi})")
        if not 0 <= self.vertical_max_deg <= self.horizontal_min_deg <= 90:
            raise DoorbenchError(
                "lines: expected 0 <= vertical_max_deg <= horizontal_min_deg <= 90, got "
                f"{self.vertical_max_deg}, {self.horizontal_min_deg}"
            )


@dataclass(frozen=True)
class Line:
    """A door-frame line candidate. A vertical's ``p0`` is its top end (the end whose ray is
    higher); a horizontal runs counter-clockwise in bearing from ``p0`` to ``p1``.
    ``members`` are the indices of the split segments it is made of."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    kind: Literal["vertical", "horizontal"]
    double: bool = False
    members: tuple[int, ...] = ()

    @property
    def length(self) -> float:
        """libm's hypot (numpy's, as the numba kernels compute lengths)."""
        return float(np.hypot(self.p1[0] - self.p0[0], self.p1[1] - self.p0[1]))


@dataclass(frozen=True)
class LineSet:
    """Lines as arrays: line k runs from ``ends[k, :2]`` to ``ends[k, 2:]`` (n, 4) float64, is a
    vertical if ``vertical[k]``, double if ``double[k]``, and is made of the split segments
    ``members[offsets[k]:offsets[k + 1]]`` (ascending). Members of different lines are
    disjoint, so lines ordered by their members tuples are ordered by their first member."""

    ends: np.ndarray
    vertical: np.ndarray
    double: np.ndarray
    offsets: np.ndarray
    members: np.ndarray

    def __len__(self) -> int:
        return len(self.ends)

    def lines(self) -> list[Line]:
        ends, off, mem = self.ends.tolist(), self.offsets.tolist(), self.members.tolist()
        return [
            Line((e[0], e[1]), (e[2], e[3]), "vertical" if v else "horizontal", d,
                 tuple(mem[off[k] : off[k + 1]]))
            for k, (e, v, d) in enumerate(
                zip(ends, self.vertical.tolist(), self.double.tolist(), strict=True)
            )
        ]  # fmt: skip

    @classmethod
    def of(cls, lines: list[Line]) -> LineSet:
        return cls(
            np.array([[*ln.p0, *ln.p1] for ln in lines], dtype=np.float64).reshape(-1, 4),
            np.array([ln.kind == "vertical" for ln in lines], dtype=bool),
            np.array([ln.double for ln in lines], dtype=bool),
            np.cumsum([0] + [len(ln.members) for ln in lines], dtype=np.int64),
            np.array([m for ln in lines for m in ln.members], dtype=np.int64),
        )


@dataclass(frozen=True)
class LineStage:
    """Every line set of the stage. ``segments`` is (M, 4) (u0, v0, u1, v1) and ``angle`` its
    angle to the radial line (deg); ``vertical``, ``horizontal`` and ``selected`` index it.
    ``merged`` are the verticals after merging, ``doubles`` the final door-frame lines
    (merged verticals and selected horizontals, each single or double), as :class:`Line`
    objects built when asked for from the arrays ``merged_set`` and ``door_set``. The
    door-frame lines are also given as arrays, in the order of ``doubles``, for recognition
    (§2.3): ``door_lines`` (n, 4) float64 (u0, v0, u1, v1) = (p0, p1), ``door_vertical`` and
    ``door_double`` (n,) bool."""

    segments: np.ndarray
    angle: np.ndarray
    vertical: np.ndarray
    horizontal: np.ndarray
    selected: np.ndarray
    merged_set: LineSet
    door_set: LineSet

    @cached_property
    def merged(self) -> list[Line]:
        return self.merged_set.lines()

    @cached_property
    def doubles(self) -> list[Line]:
        return self.door_set.lines()

    @property
    def door_lines(self) -> np.ndarray:
        return self.door_set.ends

    @property
    def door_vertical(self) -> np.ndarray:
        return self.door_set.vertical

    @property
    def door_double(self) -> np.ndarray:
        return self.door_set.double

    @classmethod
    def of_lines(cls, doubles: list[Line]) -> LineStage:
        """A stage holding only these door-frame lines (for recognition on lines built by
        hand: tests, or a user's own line extractor)."""
        empty = np.zeros(0, dtype=np.int64)
        return cls(
            np.zeros((0, 4)), np.zeros(0), empty, empty, empty, LineSet.of([]),
            LineSet.of(doubles),
        )  # fmt: skip


def classify(seg: np.ndarray, camera: Camera, params: LineParams) -> tuple[np.ndarray, ...]:
    """(angle to radial, length, vertical indices, horizontal indices) of the segments; the
    vertical and horizontal ones are long enough."""
    p, (cx, cy) = params, camera.centre
    return _classify(
        np.ascontiguousarray(seg, dtype=np.float64), cx, cy, p.min_length,
        p.vertical_max_deg, p.horizontal_min_deg,
    )  # fmt: skip


@njit(cache=True)
def _classify(seg, cx, cy, min_length, vertical_max, horizontal_min):  # type: ignore[no-untyped-def]
    """Angle (deg, 0-90) between each segment and the radial line through its midpoint, the
    length, and the indices of the segments at least ``min_length`` long within
    ``vertical_max`` of it and beyond ``horizontal_min``."""
    m = seg.shape[0]
    angle, lengths = np.empty(m), np.empty(m)
    vertical = np.empty(m, dtype=np.int64)
    horizontal = np.empty(m, dtype=np.int64)
    nv = nh = 0
    for i in range(m):
        dx, dy = seg[i, 2] - seg[i, 0], seg[i, 3] - seg[i, 1]
        mx, my = 0.5 * (seg[i, 0] + seg[i, 2]) - cx, 0.5 * (seg[i, 1] + seg[i, 3]) - cy
        length = np.hypot(dx, dy)
        norm = length * np.hypot(mx, my)
        cos = min(abs(dx * mx + dy * my) / norm, 1.0) if norm > 0 else 1.0
        a = np.rad2deg(np.arccos(cos))
        angle[i], lengths[i] = a, length
        if length >= min_length:
            if a <= vertical_max:
                vertical[nv] = i
                nv += 1
            if a >= horizontal_min:
                horizontal[nh] = i
                nh += 1
    return angle, lengths, vertical[:nv].copy(), horizontal[:nh].copy()


def select_lintels(
    seg: np.ndarray,
    length: np.ndarray,
    horizontal: np.ndarray,
    camera: Camera,
    params: LineParams,
) -> np.ndarray:
    """The horizontal segments (indices into ``seg``, whose lengths are ``length``) in the
    lintel band with a lintel's length (Posada §2.2).

    A segment's distance to the centre is the mean distance of its two end points, which
    lie on the imaged lintel. Its midpoint does not: a lintel images as an arc about the
    centre and its chord's midpoint lies inside the arc by the sagitta (a broadside lintel of
    a door 1 m away has every point at >= 17 % of the radius but its chord's midpoint at 16 %).
    The elevation band likewise uses the mean elevation of the end points."""
    if params.lintel_band == "radius":
        band = _mean_radius(seg, horizontal, *camera.centre, camera.radius)
        lo, hi = params.lintel_radius
    else:
        ends = seg[horizontal].reshape(-1, 2, 2)
        band = np.rad2deg(camera.elevation(ends)).mean(axis=1)
        lo, hi = params.lintel_elevation_deg
    return _in_band(length, horizontal, camera.radius, *params.lintel_length, band, lo, hi)


@njit(cache=True)
def _mean_radius(seg, idx, cx, cy, radius):  # type: ignore[no-untyped-def]
    """Mean distance of the end points of segments ``idx`` to the centre, over ``radius``."""
    out = np.empty(idx.size)
    for k in range(idx.size):
        i = idx[k]
        ra = np.hypot(seg[i, 0] - cx, seg[i, 1] - cy)
        rb = np.hypot(seg[i, 2] - cx, seg[i, 3] - cy)
        out[k] = (ra + rb) / 2.0 / radius
    return out


@njit(cache=True)
def _in_band(length, idx, radius, len_lo, len_hi, band, lo, hi):  # type: ignore[no-untyped-def]
    """Segments ``idx`` whose length over ``radius`` and ``band`` value lie in the bounds."""
    out = np.empty(idx.size, dtype=np.int64)
    n = 0
    for k in range(idx.size):
        i = idx[k]
        if len_lo <= length[i] / radius <= len_hi and lo <= band[k] <= hi:
            out[n] = i
            n += 1
    return out[:n].copy()


def _orient_lintels(hor: np.ndarray, camera: Camera) -> np.ndarray:
    """Horizontals counter-clockwise in bearing (numpy's arctan2 of the rays, as
    :meth:`Camera.bearing` gives them: the sign of a bearing difference decides, and
    numba's arctan2 may differ from numpy's in the last bit)."""
    if not len(hor):
        return hor.copy()
    ba, bb = camera.bearing(hor.reshape(-1, 2, 2)).T  # one lift for both ends
    swap = np.angle(np.exp(1j * (bb - ba))) < 0
    return np.where(swap[:, None], hor[:, [2, 3, 0, 1]], hor)


@njit(cache=True, inline="always")
def _axis(seg: np.ndarray, i: int) -> tuple[float, float, float]:
    """Unit direction and length of segment i."""
    dx, dy = seg[i, 2] - seg[i, 0], seg[i, 3] - seg[i, 1]
    length = np.hypot(dx, dy)
    if length < 1e-12:
        return 0.0, 0.0, 0.0
    return dx / length, dy / length, length


@njit(cache=True, inline="always")
def _on_axis(
    seg: np.ndarray, i: int, ux: float, uy: float, x: float, y: float
) -> tuple[float, float]:
    """(along, across) coordinates of point (x, y) in segment i's frame (origin its p0)."""
    rx, ry = x - seg[i, 0], y - seg[i, 1]
    return rx * ux + ry * uy, abs(-rx * uy + ry * ux)


@njit(cache=True, inline="always")
def _offset(seg: np.ndarray, a: int, b: int, ux: float, uy: float) -> float:
    """Segment b's offset from segment a (direction (ux, uy)): its farther end's distance
    from a's line."""
    d0 = _on_axis(seg, a, ux, uy, seg[b, 0], seg[b, 1])[1]
    d1 = _on_axis(seg, a, ux, uy, seg[b, 2], seg[b, 3])[1]
    return max(d0, d1)


@njit(cache=True, inline="always")
def _gap(seg: np.ndarray, a: int, b: int, ux: float, uy: float, la: float) -> float:
    """Segment b's gap from segment a (direction (ux, uy), length la) along a's axis."""
    s0 = _on_axis(seg, a, ux, uy, seg[b, 0], seg[b, 1])[0]
    s1 = _on_axis(seg, a, ux, uy, seg[b, 2], seg[b, 3])[0]
    return max(min(s0, s1) - la, -max(s0, s1))


@njit(cache=True, inline="always")
def _across(seg: np.ndarray, a: int, b: int, ux: float, uy: float) -> float:
    """Segment b's midpoint's distance from segment a's line (direction (ux, uy))."""
    mx, my = 0.5 * (seg[b, 0] + seg[b, 2]), 0.5 * (seg[b, 1] + seg[b, 3])
    return _on_axis(seg, a, ux, uy, mx, my)[1]


@njit(cache=True, inline="always")
def _overlap(seg: np.ndarray, a: int, b: int, ux: float, uy: float, la: float) -> float:
    """The length along segment a's axis (direction (ux, uy), length la) that b shares."""
    s0 = _on_axis(seg, a, ux, uy, seg[b, 0], seg[b, 1])[0]
    s1 = _on_axis(seg, a, ux, uy, seg[b, 2], seg[b, 3])[0]
    return min(max(s0, s1), la) - max(min(s0, s1), 0.0)


@njit(cache=True)
def _axes(seg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_axis` of every segment (computed once, not once per pair)."""
    n = seg.shape[0]
    ux, uy, length = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        ux[i], uy[i], length[i] = _axis(seg, i)
    return ux, uy, length


@njit(cache=True)
def _collinear_pairs(seg: np.ndarray, max_angle: float, max_offset: float, gap_ratio: float):  # type: ignore[no-untyped-def]
    """Pairs i < j of collinear segments whose gap is small against their lengths.

    Directions must agree within ``max_angle``, or within the direction a segment's length
    can resolve, atan(max_offset / shorter length): its end points are edge pixels, each up
    to about half the offset off the true line, so a 6 px piece of a post (a post's top cut
    off by a corner's junction) may point 15 deg off it while lying on it. (The shorter
    segment sets the tolerance, so each segment's cosine bound is computed once.)"""
    n = seg.shape[0]
    ii = []
    jj = []
    max_rad = np.deg2rad(max_angle)
    ux, uy, length = _axes(seg)
    cos_tol = np.empty(n)
    for i in range(n):
        tol = max(max_rad, np.arctan2(max_offset, max(length[i], 1e-12)))
        cos_tol[i] = np.cos(min(tol, 0.5 * np.pi))
    for i in range(n):
        uxi, uyi, li = ux[i], uy[i], length[i]
        for j in range(i + 1, n):
            uxj, uyj, lj = ux[j], uy[j], length[j]
            if abs(uxi * uxj + uyi * uyj) < cos_tol[i if li <= lj else j]:
                continue
            # the smaller offset and the larger gap of the two ways
            off = min(min(1e300, _offset(seg, i, j, uxi, uyi)), _offset(seg, j, i, uxj, uyj))
            if not off <= max_offset:
                continue
            gap = max(max(-1e300, _gap(seg, i, j, uxi, uyi, li)), _gap(seg, j, i, uxj, uyj, lj))
            if gap <= gap_ratio * (li + lj):
                ii.append(i)
                jj.append(j)
    return np.array(ii, dtype=np.int64), np.array(jj, dtype=np.int64)


@njit(cache=True)
def _parallel_pairs(
    seg: np.ndarray, max_angle: float, lo: float, hi: float, ratio: float, overlap: float
):  # type: ignore[no-untyped-def]
    """Pairs i < j of parallel, nearby, overlapping segments of similar length, with their
    separation (mean distance of each midpoint from the other's line)."""
    n = seg.shape[0]
    ii = []
    jj = []
    sep = []
    cos_max = np.cos(np.deg2rad(max_angle))
    ux, uy, length = _axes(seg)
    for i in range(n):
        uxi, uyi, li = ux[i], uy[i], length[i]
        for j in range(i + 1, n):
            uxj, uyj, lj = ux[j], uy[j], length[j]
            if abs(uxi * uxj + uyi * uyj) < cos_max:
                continue
            shorter, longer = min(li, lj), max(li, lj)
            if shorter < ratio * longer:
                continue
            d = (0.0 + 0.5 * _across(seg, i, j, uxi, uyi)) + 0.5 * _across(seg, j, i, uxj, uyj)
            if not lo <= d <= hi:
                continue
            ov = min(
                min(1e300, _overlap(seg, i, j, uxi, uyi, li)), _overlap(seg, j, i, uxj, uyj, lj)
            )
            if ov >= overlap * shorter:
                ii.append(i)
                jj.append(j)
                sep.append(d)
    return np.array(ii, dtype=np.int64), np.array(jj, dtype=np.int64), np.array(sep)


def merge_verticals(
    seg: np.ndarray, vertical: np.ndarray, camera: Camera, params: LineParams
) -> LineSet:
    """Merge collinear verticals ``seg[vertical]`` (``vertical`` ascending), oriented top end
    first, whose gap is small against their length; ordered by their first member."""
    p, (cx, cy) = params, camera.centre
    ends, offsets, members = _merge(
        np.ascontiguousarray(seg, dtype=np.float64), vertical, cx, cy,
        camera.centre_up, p.merge_angle_deg, p.merge_offset, p.merge_gap_ratio,
    )  # fmt: skip
    n = len(ends)
    return LineSet(ends, np.ones(n, dtype=bool), np.zeros(n, dtype=bool), offsets, members)


@njit(cache=True)
def _merge(seg, vertical, cx, cy, centre_up, max_angle, max_offset, gap_ratio):  # type: ignore[no-untyped-def]
    """(ends, offsets, members) of the merged verticals. A group of collinear verticals
    (connected by :func:`_collinear_pairs`) spans from its end point whose ray is highest to
    the one lowest; groups come in the order of their smallest vertical."""
    n = vertical.size
    vert = np.empty((n, 4))
    for k in range(n):  # top end first
        i = vertical[k]
        ra = np.hypot(seg[i, 0] - cx, seg[i, 1] - cy)
        rb = np.hypot(seg[i, 2] - cx, seg[i, 3] - cy)
        a = 2 if (rb < ra if centre_up else rb > ra) else 0
        vert[k, 0], vert[k, 1] = seg[i, a], seg[i, a + 1]
        vert[k, 2], vert[k, 3] = seg[i, 2 - a], seg[i, 3 - a]
    roots = _roots(n, *_collinear_pairs(vert, max_angle, max_offset, gap_ratio))
    group = np.empty(n, dtype=np.int64)  # a group's number, at its root
    offsets = np.zeros(n + 1, dtype=np.int64)
    g = 0
    for k in range(n):
        if roots[k] == k:  # the root is the group's smallest index: groups in root order
            group[k] = g
            g += 1
        offsets[group[roots[k]] + 1] += 1
    offsets = np.cumsum(offsets[: g + 1])
    order = np.empty(n, dtype=np.int64)  # verticals grouped, ascending within a group
    fill = offsets[:-1].copy()
    for k in range(n):
        q = group[roots[k]]
        order[fill[q]] = k
        fill[q] += 1
    ends = np.empty((g, 4))
    for q in range(g):
        a, b = offsets[q], offsets[q + 1]
        if b - a == 1:
            ends[q] = vert[order[a]]
            continue
        # end points in member order, each vertical's top then bottom; first extremes win
        lo, hi = np.inf, -np.inf
        lo_x = lo_y = hi_x = hi_y = 0.0
        for t in range(a, b):
            for c in (0, 2):
                x, y = vert[order[t], c], vert[order[t], c + 1]
                r = np.hypot(x - cx, y - cy)
                if r < lo:
                    lo, lo_x, lo_y = r, x, y
                if r > hi:
                    hi, hi_x, hi_y = r, x, y
        if centre_up:
            ends[q, 0], ends[q, 1], ends[q, 2], ends[q, 3] = lo_x, lo_y, hi_x, hi_y
        else:
            ends[q, 0], ends[q, 1], ends[q, 2], ends[q, 3] = hi_x, hi_y, lo_x, lo_y
    return ends, offsets, vertical[order]


@njit(cache=True, inline="always")
def _find(parent: np.ndarray, a: int) -> int:
    """Root of a in the union-find forest ``parent`` (halving the path on the way)."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True)
def _roots(n: int, ii: np.ndarray, jj: np.ndarray) -> np.ndarray:
    """Union-find over the pairs: each element's root, the smallest index of its group."""
    parent = np.arange(n)
    for k in range(len(ii)):
        ri, rj = _find(parent, ii[k]), _find(parent, jj[k])
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    roots = np.empty(n, dtype=np.int64)
    for i in range(n):
        roots[i] = _find(parent, i)
    return roots


def pair_doubles(lines: LineSet, params: LineParams) -> LineSet:
    """Group parallel, nearby lines of similar length into double lines (their centre line),
    verticals with verticals and horizontals with horizontals: the verticals, then the
    horizontals, each ordered by their first member."""
    p = params
    ia, ib, dx, dy = _match(
        lines.ends, lines.vertical, p.double_angle_deg, *p.double_distance,
        p.double_length_ratio, p.double_overlap,
    )  # fmt: skip
    # Python's math.hypot (numba's is libm's, which differs from it in the last bit at times)
    norm = np.array([math.hypot(x, y) for x, y in zip(dx.tolist(), dy.tolist(), strict=True)])
    ln = lines
    return LineSet(
        *_paired(ln.ends, ln.vertical, ln.double, ln.offsets, ln.members, ia, ib, dx, dy, norm)
    )


@njit(cache=True)
def _match(ends, vertical, max_angle, lo, hi, ratio, overlap):  # type: ignore[no-untyped-def]
    """Pairs (a < b) of double lines, vertical pairs first, each kind's nearest pairs first
    (ties by index) and each line in one pair at most; with the direction (dx, dy) of each
    pair's centre line (see :func:`_paired`)."""
    n = ends.shape[0]
    pa, pb = np.empty(n // 2, dtype=np.int64), np.empty(n // 2, dtype=np.int64)
    dx, dy = np.empty(n // 2), np.empty(n // 2)
    p = 0
    for kind in (True, False):
        idx = np.flatnonzero(vertical == kind)
        if idx.size < 2:
            continue
        seg = ends[idx]
        ii, jj, sep = _parallel_pairs(seg, max_angle, lo, hi, ratio, overlap)
        used = np.zeros(idx.size, dtype=np.bool_)
        for k in np.argsort(sep, kind="mergesort"):  # pairs come in index order: ties so
            i, j = ii[k], jj[k]
            if used[i] or used[j]:
                continue
            used[i] = used[j] = True
            pa[p], pb[p] = idx[i], idx[j]
            x0, y0 = 0.5 * (seg[i, 0] + seg[j, 0]), 0.5 * (seg[i, 1] + seg[j, 1])
            dx[p] = 0.5 * (seg[i, 2] + seg[j, 2]) - x0
            dy[p] = 0.5 * (seg[i, 3] + seg[j, 3]) - y0
            p += 1
    return pa[:p].copy(), pb[:p].copy(), dx[:p].copy(), dy[:p].copy()


@njit(cache=True, inline="always")
def _first(offsets: np.ndarray, members: np.ndarray, k: int) -> int:
    """Line k's first member (-1 if it has none: it sorts first, as an empty tuple does)."""
    return members[offsets[k]] if offsets[k + 1] > offsets[k] else -1


@njit(cache=True, inline="always")
def _merge_sorted(
    src: np.ndarray, a0: int, a1: int, b0: int, b1: int, dst: np.ndarray, o: int
) -> int:
    """Merge the ascending runs src[a0:a1] and src[b0:b1] into dst from o; their length."""
    n = (a1 - a0) + (b1 - b0)
    for t in range(o, o + n):
        if b0 >= b1 or (a0 < a1 and src[a0] <= src[b0]):
            dst[t] = src[a0]
            a0 += 1
        else:
            dst[t] = src[b0]
            b0 += 1
    return n


@njit(cache=True, inline="always")
def _centre_line(
    ends: np.ndarray, a: int, b: int, dx: float, dy: float, norm: float
) -> tuple[float, float, float, float]:
    """The centre line of the pair of lines a and b, direction (dx, dy) of length ``norm``:
    half-way between their p0 ends and spanning the projections of all four end points."""
    x0, y0 = 0.5 * (ends[a, 0] + ends[b, 0]), 0.5 * (ends[a, 1] + ends[b, 1])
    nq = max(norm, 1e-12)
    ux, uy = dx / nq, dy / nq
    lo = hi = (ends[a, 0] - x0) * ux + (ends[a, 1] - y0) * uy
    for r, c in ((a, 2), (b, 0), (b, 2)):
        s = (ends[r, c] - x0) * ux + (ends[r, c + 1] - y0) * uy
        if s < lo:
            lo = s
        if s > hi:
            hi = s
    return x0 + lo * ux, y0 + lo * uy, x0 + hi * ux, y0 + hi * uy


@njit(cache=True)
def _paired(ends, vertical, double, offsets, members, ia, ib, dx, dy, norm):  # type: ignore[no-untyped-def]
    """The lines after pairing: each kind's pairs (as their centre line, in pairing order)
    and unpaired lines, ordered by their first member (a stable sort, so ties keep that
    order). A pair's centre line lies half-way between the two lines (oriented alike) and
    spans both: a double whose one edge stops short keeps the other's extent."""
    n, p = ends.shape[0], ia.size
    used = np.zeros(n, dtype=np.bool_)
    used[ia] = True
    used[ib] = True
    m = n - p
    out_ends = np.empty((m, 4))
    out_vertical = np.empty(m, dtype=np.bool_)
    out_double = np.empty(m, dtype=np.bool_)
    out_offsets = np.zeros(m + 1, dtype=np.int64)
    out_members = np.empty(members.size, dtype=np.int64)
    t = 0
    for kind in (True, False):
        # this kind's entries: its pairs (is_pair, index q into ia, ib) then its unpaired
        # lines (index k into the lines), each keyed by its first member
        is_pair = np.empty(m, dtype=np.bool_)
        index = np.empty(m, dtype=np.int64)
        key = np.empty(m, dtype=np.int64)
        e = 0
        for q in range(p):
            if vertical[ia[q]] == kind:
                fa, fb = _first(offsets, members, ia[q]), _first(offsets, members, ib[q])
                is_pair[e], index[e] = True, q
                key[e] = fb if fa < 0 else (fa if fb < 0 else min(fa, fb))
                e += 1
        for k in range(n):
            if vertical[k] == kind and not used[k]:
                is_pair[e], index[e] = False, k
                key[e] = _first(offsets, members, k)
                e += 1
        for x in np.argsort(key[:e], kind="mergesort"):  # stable: ties keep that order
            o = out_offsets[t]
            if is_pair[x]:
                q = index[x]
                a, b = ia[q], ib[q]
                out_ends[t, 0], out_ends[t, 1], out_ends[t, 2], out_ends[t, 3] = _centre_line(
                    ends, a, b, dx[q], dy[q], norm[q]
                )
                out_double[t] = True
                size = _merge_sorted(members, offsets[a], offsets[a + 1], offsets[b],
                                     offsets[b + 1], out_members, o)  # fmt: skip
            else:
                k = index[x]
                out_ends[t] = ends[k]
                out_double[t] = double[k]
                size = offsets[k + 1] - offsets[k]
                out_members[o : o + size] = members[offsets[k] : offsets[k + 1]]
            out_vertical[t] = kind
            out_offsets[t + 1] = o + size
            t += 1
    return out_ends, out_vertical, out_double, out_offsets, out_members


def line_stage(contours: Contours, camera: Camera, params: LineParams) -> LineStage:
    """Posada §2.2 on linked contours (or two-point contours from a baseline extractor)."""
    seg = split_segments(contours, params.split_tolerance)
    angle, length, vertical, horizontal = classify(seg, camera, params)
    selected = select_lintels(seg, length, horizontal, camera, params)
    merged = merge_verticals(seg, vertical, camera, params)
    n, k = len(merged), len(selected)
    candidates = LineSet(
        np.concatenate([merged.ends, _orient_lintels(seg[selected], camera)]),
        np.arange(n + k) < n,
        np.zeros(n + k, dtype=bool),
        np.concatenate([merged.offsets, merged.offsets[-1] + np.arange(1, k + 1)]),
        np.concatenate([merged.members, selected]),
    )
    return LineStage(
        seg, angle, vertical, horizontal, selected, merged, pair_doubles(candidates, params)
    )
