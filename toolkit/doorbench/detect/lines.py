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
from typing import Literal

import numpy as np
from numba import njit

from doorbench.camera import OmniCamera
from doorbench.detect.extractors import split_segments
from doorbench.detect.linking import Contours
from doorbench.errors import DoorbenchError


@dataclass(frozen=True)
class LineParams:
    """Parameters of line processing (Posada §2.2)."""

    split_tolerance: float = 2.0  # px, Posada §2.2 ("less than 2 pixels")
    min_length: float = 6.0  # px, shortest segment kept (not in the paper)
    vertical_max_deg: float = 15.0  # Posada §2.2
    horizontal_min_deg: float = 45.0  # Posada §2.2
    lintel_length: tuple[float, float] = (0.05, 0.20)  # fraction of the radius, Posada §2.2
    lintel_band: Literal["radius", "elevation"] = "radius"
    lintel_radius: tuple[float, float] = (0.17, 0.28)  # fraction of the radius, Posada §2.2
    lintel_elevation_deg: tuple[float, float] = (15.69, 40.18)  # default rig at 28 %, 17 %
    # collinear: directions within this, or within what the shorter segment's length
    # resolves (atan(merge_offset / length)); not in the paper
    merge_angle_deg: float = 3.0
    merge_offset: float = 2.0  # px, collinear: end points within this of the other line
    merge_gap_ratio: float = 0.5  # gap at most this times the sum of the two lengths
    # parallel: directions within this (not in the paper); the two radial lines of a double
    # post differ in direction by their bearing difference, several degrees at 1-2 m
    double_angle_deg: float = 10.0
    double_distance: tuple[float, float] = (2.0, 12.0)  # px, separation of a double line
    double_length_ratio: float = 0.5  # similar length: shorter / longer at least this
    double_overlap: float = 0.5  # the pair overlaps along its direction by this of the shorter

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
        return math.hypot(self.p1[0] - self.p0[0], self.p1[1] - self.p0[1])


@dataclass(frozen=True)
class LineStage:
    """Every line set of the stage. ``segments`` is (M, 4) (u0, v0, u1, v1) and ``angle`` its
    angle to the radial line (deg); ``vertical``, ``horizontal`` and ``selected`` index it.
    ``merged`` are the verticals after merging, ``doubles`` the final door-frame lines
    (merged verticals and selected horizontals, each single or double). The door-frame lines
    are also given as arrays, in the order of ``doubles``, for recognition (§2.3):
    ``door_lines`` (n, 4) float64 (u0, v0, u1, v1) = (p0, p1), ``door_vertical`` and
    ``door_double`` (n,) bool."""

    segments: np.ndarray
    angle: np.ndarray
    vertical: np.ndarray
    horizontal: np.ndarray
    selected: np.ndarray
    merged: list[Line]
    doubles: list[Line]
    door_lines: np.ndarray
    door_vertical: np.ndarray
    door_double: np.ndarray

    @classmethod
    def of_lines(cls, doubles: list[Line]) -> LineStage:
        """A stage holding only these door-frame lines (for recognition on lines built by
        hand: tests, or a user's own line extractor)."""
        empty = np.zeros(0, dtype=np.int64)
        return cls(
            np.zeros((0, 4)), np.zeros(0), empty, empty, empty, [], list(doubles),
            *_line_arrays(doubles),
        )  # fmt: skip


def radial_angle(segments: np.ndarray, camera: OmniCamera) -> np.ndarray:
    """Angle (deg, 0-90) between each segment and the radial line through its midpoint."""
    return _radial_angle(np.ascontiguousarray(segments, dtype=np.float64), camera.cx, camera.cy)


@njit(cache=True)
def _radial_angle(seg: np.ndarray, cx: float, cy: float) -> np.ndarray:
    out = np.empty(seg.shape[0])
    for i in range(seg.shape[0]):
        dx, dy = seg[i, 2] - seg[i, 0], seg[i, 3] - seg[i, 1]
        mx, my = 0.5 * (seg[i, 0] + seg[i, 2]) - cx, 0.5 * (seg[i, 1] + seg[i, 3]) - cy
        norm = np.hypot(dx, dy) * np.hypot(mx, my)
        cos = min(abs(dx * mx + dy * my) / norm, 1.0) if norm > 0 else 1.0
        out[i] = np.rad2deg(np.arccos(cos))
    return out


def _radius(p: np.ndarray, camera: OmniCamera) -> np.ndarray:
    return np.hypot(p[..., 0] - camera.cx, p[..., 1] - camera.cy)


def _orient(segments: np.ndarray, kind: str, camera: OmniCamera) -> np.ndarray:
    """Verticals top end first; horizontals counter-clockwise in bearing."""
    a, b = segments[:, :2], segments[:, 2:]
    if not len(segments):
        return segments.copy()
    if kind == "vertical":
        ra, rb = _radius(a, camera), _radius(b, camera)
        swap = rb < ra if camera.centre_up else rb > ra
    else:
        ba, bb = camera.bearing(segments.reshape(-1, 2, 2)).T  # one lift for both ends
        swap = np.angle(np.exp(1j * (bb - ba))) < 0
    out = segments.copy()
    out[swap] = np.concatenate([b[swap], a[swap]], axis=1)
    return out


def _pt(p: np.ndarray) -> tuple[float, float]:
    return float(p[0]), float(p[1])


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
            # offset: the farther end of one from the other's line, the smaller of the two ways
            # gap: along one's axis, between its extent and the other's ends
            off = 1e300
            gap = -1e300
            for a, b, uxa, uya, la in ((i, j, uxi, uyi, li), (j, i, uxj, uyj, lj)):
                s0, d0 = _on_axis(seg, a, uxa, uya, seg[b, 0], seg[b, 1])
                s1, d1 = _on_axis(seg, a, uxa, uya, seg[b, 2], seg[b, 3])
                off = min(off, max(d0, d1))
                gap = max(gap, max(min(s0, s1) - la, -max(s0, s1)))
            if off <= max_offset and gap <= gap_ratio * (li + lj):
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
            d = 0.0
            ov = 1e300
            for a, b, uxa, uya, la in ((i, j, uxi, uyi, li), (j, i, uxj, uyj, lj)):
                mx, my = 0.5 * (seg[b, 0] + seg[b, 2]), 0.5 * (seg[b, 1] + seg[b, 3])
                d += 0.5 * _on_axis(seg, a, uxa, uya, mx, my)[1]
                s0 = _on_axis(seg, a, uxa, uya, seg[b, 0], seg[b, 1])[0]
                s1 = _on_axis(seg, a, uxa, uya, seg[b, 2], seg[b, 3])[0]
                ov = min(ov, min(max(s0, s1), la) - max(min(s0, s1), 0.0))
            if lo <= d <= hi and ov >= overlap * shorter:
                ii.append(i)
                jj.append(j)
                sep.append(d)
    return np.array(ii, dtype=np.int64), np.array(jj, dtype=np.int64), np.array(sep)


def merge_verticals(
    vert: np.ndarray, members: list[tuple[int, ...]], camera: OmniCamera, params: LineParams
) -> list[Line]:
    """Merge collinear verticals (oriented top first) whose gap is small against their length.
    ``members[i]`` are the (sorted) segment indices of vertical i."""
    n = len(vert)
    if n == 0:
        return []
    ends = vert.reshape(n, 2, 2)
    p = params
    pairs = _collinear_pairs(vert, p.merge_angle_deg, p.merge_offset, p.merge_gap_ratio)
    group = _components(n, *pairs)
    rows = vert.tolist()
    out = []
    for idx in group:
        if len(idx) == 1:  # most verticals merge with nothing: already oriented
            r = rows[idx[0]]
            out.append(Line((r[0], r[1]), (r[2], r[3]), "vertical", False, members[idx[0]]))
            continue
        mem = tuple(sorted(m for i in idx for m in members[i]))
        pts = ends[idx].reshape(-1, 2)
        rr = _radius(pts, camera)
        top, bottom = (rr.argmin(), rr.argmax()) if camera.centre_up else (rr.argmax(), rr.argmin())
        out.append(Line(_pt(pts[top]), _pt(pts[bottom]), "vertical", False, mem))
    out.sort(key=lambda line: line.members)
    return out


def _components(n: int, ii: np.ndarray, jj: np.ndarray) -> list[list[int]]:
    """Connected groups of 0..n-1 joined by the pairs (ii, jj), each in ascending order,
    ordered by their smallest member."""
    if not len(ii):
        return [[i] for i in range(n)]
    groups: dict[int, list[int]] = {}
    for i, r in enumerate(_roots(n, ii, jj).tolist()):
        groups.setdefault(r, []).append(i)
    return list(groups.values())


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


def _centre_line(a: list[float], b: list[float]) -> tuple[tuple[float, float], tuple[float, float]]:
    """Centre line of two parallel segments (u0, v0, u1, v1) oriented alike: the line
    half-way between them, spanning both (a pair's top is the higher of the two tops, so a
    double whose one edge stops short keeps the other's extent)."""
    x0, y0 = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])
    dx, dy = 0.5 * (a[2] + b[2]) - x0, 0.5 * (a[3] + b[3]) - y0
    n = max(math.hypot(dx, dy), 1e-12)
    ux, uy = dx / n, dy / n
    s = [
        (x - x0) * ux + (y - y0) * uy
        for x, y in ((a[0], a[1]), (a[2], a[3]), (b[0], b[1]), (b[2], b[3]))
    ]
    lo, hi = min(s), max(s)
    return (x0 + lo * ux, y0 + lo * uy), (x0 + hi * ux, y0 + hi * uy)


def pair_doubles(lines: list[Line], params: LineParams) -> list[Line]:
    """Group parallel, nearby lines of similar length into double lines (their centre line)."""
    n = len(lines)
    if n < 2:
        return list(lines)
    seg = np.array([[*ln.p0, *ln.p1] for ln in lines], dtype=float)
    p = params
    ii, jj, sep = _parallel_pairs(
        seg, p.double_angle_deg, *p.double_distance, p.double_length_ratio, p.double_overlap
    )
    used = np.zeros(n, dtype=bool)
    out: list[Line] = []
    rows = seg.tolist()
    for k in np.lexsort((jj, ii, sep)):  # nearest pairs first, ties by index
        i, j = ii[k], jj[k]
        if used[i] or used[j]:
            continue
        used[i] = used[j] = True
        a, b = lines[i], lines[j]
        p0, p1 = _centre_line(rows[i], rows[j])
        out.append(Line(p0, p1, a.kind, True, tuple(sorted(a.members + b.members))))
    out.extend(ln for ln, u_ in zip(lines, used, strict=True) if not u_)
    out.sort(key=lambda line: line.members)
    return out


def select_lintels(seg: np.ndarray, camera: OmniCamera, params: LineParams) -> np.ndarray:
    """Mask of horizontal segments in the lintel band with a lintel's length (Posada §2.2).

    A segment's distance to the centre is the mean distance of its two end points, which
    lie on the imaged lintel. Its midpoint does not: a lintel images as an arc about the
    centre and its chord's midpoint lies inside the arc by the sagitta (a broadside lintel of
    a door 1 m away has every point at >= 17 % of the radius but its chord's midpoint at 16 %).
    The elevation band likewise uses the mean elevation of the end points."""
    length = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]) / camera.radius
    ends = seg.reshape(-1, 2, 2)
    keep = (length >= params.lintel_length[0]) & (length <= params.lintel_length[1])
    if params.lintel_band == "radius":
        r = _radius(ends, camera).mean(axis=1) / camera.radius
        return keep & (r >= params.lintel_radius[0]) & (r <= params.lintel_radius[1])
    e = np.rad2deg(camera.elevation(ends)).mean(axis=1)
    return keep & (e >= params.lintel_elevation_deg[0]) & (e <= params.lintel_elevation_deg[1])


def classify(seg: np.ndarray, camera: OmniCamera, params: LineParams) -> tuple[np.ndarray, ...]:
    """(angle to radial, vertical indices, horizontal indices) of segments long enough."""
    angle = radial_angle(seg, camera)
    long_enough = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1]) >= params.min_length
    vertical = np.flatnonzero(long_enough & (angle <= params.vertical_max_deg))
    horizontal = np.flatnonzero(long_enough & (angle >= params.horizontal_min_deg))
    return angle, vertical, horizontal


def line_stage(contours: Contours, camera: OmniCamera, params: LineParams) -> LineStage:
    """Posada §2.2 on linked contours (or two-point contours from a baseline extractor)."""
    seg = split_segments(contours, params.split_tolerance)
    angle, vertical, horizontal = classify(seg, camera, params)
    selected = horizontal[select_lintels(seg[horizontal], camera, params)]
    vert = _orient(seg[vertical], "vertical", camera)
    merged = merge_verticals(vert, [(i,) for i in vertical.tolist()], camera, params)
    hor = _orient(seg[selected], "horizontal", camera)
    lintels = [
        Line((r[0], r[1]), (r[2], r[3]), "horizontal", False, (int(i),))
        for r, i in zip(hor.tolist(), selected, strict=True)
    ]
    doubles = pair_doubles(merged, params) + pair_doubles(lintels, params)
    return LineStage(
        seg, angle, vertical, horizontal, selected, merged, doubles, *_line_arrays(doubles)
    )


def _line_arrays(lines: list[Line]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ends (n, 4), vertical (n,), double (n,)) of the lines, for ``LineStage``."""
    ends = np.array([[*ln.p0, *ln.p1] for ln in lines], dtype=np.float64).reshape(-1, 4)
    vertical = np.array([ln.kind == "vertical" for ln in lines], dtype=bool)
    return ends, vertical, np.array([ln.double for ln in lines], dtype=bool)
