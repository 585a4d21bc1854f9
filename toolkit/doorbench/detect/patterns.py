"""Door-frame recognition of Posada §2.3 (Fig. 2i) against the pattern table a-j.

The paper's Fig. 3 is not in its text; the table follows the design notes' reconstruction
of its words: a frame is two vertical posts and a horizontal lintel "which endpoints
coincide"; two-line configurations cover occlusion; double-line patterns are matched first;
only a-h are used. ``D`` is a double line, ``S`` a single one, and a double line may fill a
single slot. The table is data (``PatternParams.table``), so users may define their own.

Reconstruction of the geometry (the paper gives no tolerances):

* a post is a vertical line of at least ``min_post_length`` of the radius; its bearing is
  the bearing of its midpoint's ray; its top end is ``Line.p0``;
* a post "coincides" with a lintel end when the lintel's end lies within ``corner_distance``
  (a fraction of the image radius) of the post's line, across it, and the post's top is not
  beyond the end by more than that nor short of it by more than ``corner_gap``, along it.
  Image distances, not bearings: near the centre a pixel is many degrees of bearing. The
  two are separate because they fail differently: a post's top is where its line breaks up
  (Canny's smoothing rounds the corner and the corner's junctions cut the chain: on the
  default dataset one true corner in five has the post's top 10-20 px short of the lintel's
  end but only 2-3 px across it), so ``corner_gap`` is the one to loosen for recall;
* without a lintel both post tops must lie in ``post_top_radius`` (the lintel band widened
  by the corner distance: the tops of posts are the ends of a lintel);
* the door must be plausibly wide: its two top corners, cut at ``door_height_m`` above the
  floor, must be ``door_width_m`` apart (camera mount height from the camera). A corner is
  seen along its post's bearing at the elevation of the lintel's end when there is a
  lintel (the lintel is at door height wherever it ends; a post's top is not, when the post
  stops short), else at the elevation of the post's top.

Within a pattern all admissible combinations are ranked by their corner residual (in units
of the tolerance) and accepted greedily; a line used by an accepted door is not used again,
and doors do not overlap: a candidate covering more than ``max_overlap`` of an accepted
door's bearing span (or it of the candidate's) is dropped (two lintel fragments and one post
each would otherwise report one door twice);
patterns are tried in ``PatternParams.order`` (:func:`matching_order`), skipping those not in
``patterns_enabled``. Post 0 is the
clockwise one: the door spans counter-clockwise from post 0 to post 1 (less than 180 deg).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal, NamedTuple

import numpy as np
from numba import njit

from doorbench.camera import Camera
from doorbench.detect.lines import LineStage
from doorbench.errors import DoorbenchError
from doorbench.frame_patterns import PATTERN_TABLE, PatternSpec
from doorbench.nanops import maximum
from doorbench.params import Fraction, NonNegative, Positive, PositiveOrInf
from doorbench.records import Detection, Segment


def matching_order(
    table: tuple[PatternSpec, ...], order: Literal["reconstructed", "doubles_first"]
) -> tuple[PatternSpec, ...]:
    """The table in the order patterns are matched (Posada §2.3). "reconstructed": table
    order (a before j; d, three single lines, before e-h). "doubles_first": every pattern
    with a double line first, the rest after, each group in table order, as §2.3 words it:
    "the patterns containing double lines are more meaningful and are therefore matched
    first"."""
    if order == "reconstructed":
        return table
    return tuple(sorted(table, key=lambda s: "D" not in s.posts + s.lintel))  # stable


# Slot kinds as the kernel reads them.
NO_SLOT, SINGLE, DOUBLE = -1, 0, 1
_KIND = {"D": DOUBLE, "S": SINGLE, "": NO_SLOT}

# The kernel's records are of numpy's record type, whose items have their fields as
# attributes both in numba and in plain Python (NUMBA_DISABLE_JIT=1; a plain structured
# dtype's items, numpy.void, have none).
# An enabled pattern as the kernel reads it: its number of posts and the kinds of its post
# slots 0 and 1 (alike when it has one post) and of its lintel slot.
PATTERN_ROW = np.dtype(
    (
        np.record,
        [("posts", np.int64), ("post0", np.int64), ("post1", np.int64), ("lintel", np.int64)],
    )
)
# A combination of lines: the lintel's and the posts' indices among the frame's lintels and
# posts, -1 where a part is absent.
COMBINATION = np.dtype(
    (np.record, [("lintel", np.int64), ("post0", np.int64), ("post1", np.int64)])
)
# An accepted door: its pattern's row, its lines (indices into the door-frame lines, -1
# where absent), its residual and the bearings of its posts (a missing post's is the
# bearing of the lintel's end).
DOOR = np.dtype(
    (
        np.record,
        [
            ("pattern", np.int64),
            ("post0", np.int64),
            ("post1", np.int64),
            ("lintel", np.int64),
            ("residual", np.float64),
            ("bearing0", np.float64),
            ("bearing1", np.float64),
        ],
    )
)


class Tolerances(NamedTuple):
    """The tolerances of recognition for one camera, as the kernel reads them."""

    corner_distance: float  # px
    corner_gap: float  # px
    width_min: float  # m
    width_max: float  # m
    max_overlap: float
    rise: float  # m, door height above the camera


@dataclass(frozen=True)
class PatternParams:
    """Parameters of door-frame recognition (Posada §2.3; tolerances are not in the paper)."""

    patterns_enabled: str = "abcdefgh"  # Posada §2.3: i and j are ambiguous
    table: tuple[PatternSpec, ...] = PATTERN_TABLE  # Posada Fig. 3 (design notes)
    # Matching order (matching_order). Posada §2.3 says both "double lines ... matched first"
    # ("doubles_first", the paper's words) and "from a) to j)" (the table order, which in the
    # reconstruction puts d before e-h). Default: the paper's words.
    order: Literal["reconstructed", "doubles_first"] = "doubles_first"
    corner_distance: NonNegative = 0.05  # lintel end off the post's line, fraction of the radius
    corner_gap: NonNegative = 0.05  # post top short of the lintel end, fraction of the radius
    min_post_length: Fraction = 0.08  # fraction of the image radius; not in the paper, 0: off
    # lintel band (§2.2) +- corner_distance
    post_top_radius: tuple[Fraction, Fraction] = (0.12, 0.33)
    door_height_m: Positive = 2.05  # height of the top corners (design notes' lintel)
    # plausible widths: single doors 0.6-1.0 m, double doors to 1.8 m, with a margin for
    # the measurement (not in the paper; (0, .inf): off, a top corner must still be above
    # the camera's horizon)
    door_width_m: tuple[NonNegative, PositiveOrInf] = (0.5, 2.0)
    # a door may cover at most this of an accepted door's bearings (not in the paper; 1: off)
    max_overlap: Fraction = 0.5

    def __post_init__(self) -> None:
        names = [p.name for p in self.table]
        if len(set(names)) != len(names):
            raise DoorbenchError(f"patterns.table: pattern names must be unique, got {names}")
        missing = [c for c in self.patterns_enabled if c not in names]
        if missing:
            raise DoorbenchError(
                f"patterns.patterns_enabled: unknown pattern(s) {''.join(missing)} "
                f"(the table has {''.join(names)})"
            )

    @cached_property
    def _for_kernel(self) -> tuple[tuple[str, ...], np.ndarray, int]:
        """The enabled patterns in matching order as the kernel reads them: their names, their
        rows (``PATTERN_ROW``), and the slot kind a post standing without a lintel must fit
        (``NO_SLOT`` when no enabled pattern has posts alone)."""
        ordered = matching_order(self.table, self.order)
        specs = [s for s in ordered if s.name in self.patterns_enabled]
        rows = np.array(
            [(len(s.posts), _KIND[s.posts[0]], _KIND[s.posts[-1]], _KIND[s.lintel]) for s in specs],
            dtype=PATTERN_ROW,
        )
        alone = min((_KIND[c] for s in specs if not s.lintel for c in s.posts), default=NO_SLOT)
        return tuple(s.name for s in specs), rows, alone

    def tolerances(self, camera: Camera) -> Tolerances:
        """The tolerances in the camera's pixels and heights."""
        return Tolerances(
            self.corner_distance * camera.radius,
            self.corner_gap * camera.radius,
            self.door_width_m[0],
            self.door_width_m[1],
            self.max_overlap,
            self.door_height_m - camera.mount_height_m,
        )


@dataclass(frozen=True)
class DoorMatch:
    """A recognised door and the lines it used (indices into ``LineStage.doubles``)."""

    detection: Detection
    lines: tuple[int, ...]


_TWO_PI = 2 * np.pi


def recognise_matches(lines: LineStage, camera: Camera, params: PatternParams) -> list[DoorMatch]:
    """Match the frame's lines with the enabled patterns in priority order (Posada §2.3).

    The frame's geometry is computed once: the points (post midpoints and tops, lintel ends;
    every line's ends and midpoint, so without first picking) are lifted in one call and
    their transcendental functions taken with numpy, vectorised, before the kernel: what it
    compares and sorts then keeps its bits whatever the machine's vector maths. One numba
    kernel enumerates, ranks and accepts the combinations of all enabled patterns; only the
    accepted doors become objects."""
    names, rows, alone = params._for_kernel
    ends = lines.door_lines
    n = len(ends)
    min_len = params.min_post_length * camera.radius
    lo, hi = params.post_top_radius
    cx, cy = camera.centre
    pts, post, lone, n_post = _points(
        ends, lines.door_vertical, lines.door_double, min_len, cx, cy,
        camera.radius, lo, hi, alone,
    )  # fmt: skip
    if not n_post or not len(names):  # every pattern has a post
        return []
    ray = camera.pixel_to_ray(pts)
    bearing = np.arctan2(ray[:, 1], ray[:, 0])
    elevation = np.arcsin(np.clip(ray[:, 2], -1.0, 1.0))
    # the posts that may stand without a lintel, and the angular span between every two of
    # them: span[k, i] counter-clockwise from post band[i] to post band[k]
    band = np.flatnonzero(post & lone)
    b = bearing[3 * band + MID]
    span = np.angle(np.exp(1j * np.subtract.outer(b, b)))
    # the values at each line's p0, p1 and midpoint: (n, 3) arrays, columns P0, P1, MID
    sight = [x.reshape(n, 3) for x in (bearing, np.cos(bearing), np.sin(bearing),
                                       np.sin(elevation), np.tan(elevation))]  # fmt: skip
    found = _recognise(
        rows, params.tolerances(camera), ends, lines.door_vertical, lines.door_double, post,
        sight[0], sight[1], sight[2], sight[3], sight[4], band, span,
    )  # fmt: skip
    ends_l, double = ends.tolist(), lines.door_double.tolist()
    out = []
    for k, post0, post1, lintel, residual, bearing0, bearing1 in found.tolist():
        parts = (post0, post1, lintel)
        seg = [Segment(*ends_l[ln]) if ln >= 0 else Segment() for ln in parts]
        dbl = [ln >= 0 and double[ln] for ln in parts]
        det = Detection(
            pattern=names[k],
            post_present=(post0 >= 0, post1 >= 0),
            post_bearing=(bearing0, bearing1),
            post_segment=(seg[0], seg[1]),
            post_double=(dbl[0], dbl[1]),
            has_lintel=lintel >= 0,
            lintel_segment=seg[2],
            lintel_double=dbl[2],
            score=1.0 - 0.5 * min(residual, 1.0),
        )
        out.append(DoorMatch(det, tuple(sorted(ln for ln in parts if ln >= 0))))
    return out


# A line's points, as the columns of the kernel's (n, 3) arrays; a post's top is its p0.
P0, P1, MID = 0, 1, 2


@njit(cache=True)
def _points(
    ends: np.ndarray,
    vertical: np.ndarray,
    double: np.ndarray,
    min_len: float,
    cx: float,
    cy: float,
    radius: float,
    top_lo: float,
    top_hi: float,
    alone: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The points to lift, (3n, 2): every line's ends p0, p1 and its midpoint; which
    lines are posts (vertical and at least ``min_len`` long); which may stand without a
    lintel if they are posts (their top, p0, at ``top_lo``-``top_hi`` of ``radius`` from
    the centre: in the lintel band widened by the corner distance, for the tops of posts
    are the ends of a lintel; and fitting the slot kind ``alone``, none if it is
    ``NO_SLOT``); how many posts. A line's length is :attr:`Line.length`'s (the same
    hypot)."""
    n = ends.shape[0]
    pts = np.empty((3 * n, 2))
    post, lone = np.zeros(n, np.bool_), np.zeros(n, np.bool_)
    n_post = 0
    for i in range(n):
        pts[3 * i + P0, 0], pts[3 * i + P0, 1] = ends[i, 0], ends[i, 1]
        pts[3 * i + P1, 0], pts[3 * i + P1, 1] = ends[i, 2], ends[i, 3]
        pts[3 * i + MID, 0] = 0.5 * (ends[i, 0] + ends[i, 2])
        pts[3 * i + MID, 1] = 0.5 * (ends[i, 1] + ends[i, 3])
        length = np.hypot(ends[i, 2] - ends[i, 0], ends[i, 3] - ends[i, 1])
        post[i] = vertical[i] and length >= min_len
        n_post += post[i]
        top_r = np.hypot(ends[i, 0] - cx, ends[i, 1] - cy) / radius
        in_band = top_r >= top_lo and top_r <= top_hi
        lone[i] = in_band and alone != NO_SLOT and _fits(alone, double[i])
    return pts, post, lone, n_post


@njit(cache=True)
def _fits(kind: int, double: bool) -> bool:
    """A double line fills any slot, a single one only an S slot."""
    return double or kind == 0


@njit(cache=True)
def _width_ok(ax: float, ay: float, bx: float, by: float, lo: float, hi: float) -> bool:
    """Do top corners at door-plane positions a and b make a plausibly wide door?"""
    w = np.hypot(ax - bx, ay - by)
    return w >= lo and w <= hi


@njit(cache=True)
def _mod_2pi(x: float) -> float:
    """np.mod(x, 2 pi): the floor modulo, +0.0 for a multiple."""
    m = np.fmod(x, _TWO_PI)
    if m == 0.0:
        return 0.0
    return m + _TWO_PI if m < 0.0 else m


@njit(cache=True, error_model="numpy")
def _overlap(a0: float, a1: float, b0: float, b1: float) -> float:
    """Fraction of the narrower door's bearing span that the other door covers; a door
    spans counter-clockwise from its post 0's bearing to its post 1's."""
    wa, wb = _mod_2pi(a1 - a0), _mod_2pi(b1 - b0)
    start = _mod_2pi(b0 - a0)  # b's start, counter-clockwise from a's
    if start > wa and start + wb < _TWO_PI:  # b starts after a ends and ends before a
        return 0.0
    # b starts inside a, or b wraps over a's start
    inter = min(wa - start, wb) if start <= wa else min(start + wb - _TWO_PI, wa)
    return inter / max(min(wa, wb), 1e-9)


@njit(cache=True, error_model="numpy")
def _door_plane(rise: float, sin_e: float, tan_e: float) -> float:
    """Floor distance of the point at door height (``rise`` above the camera) seen at an
    elevation; NaN where that ray does not rise (or fall) to door height."""
    return rise / tan_e if sin_e * rise > 0 else np.nan


@njit(cache=True, error_model="numpy")
def _corner_errors(
    ends: np.ndarray, v: np.ndarray, h: np.ndarray, corner_d: float, corner_g: float
) -> np.ndarray:
    """(n_lintels, 2, n_posts) how far every post misses each end of every lintel, in units
    of the tolerances (<= 1: the corner closes): across the post's line and beyond its top
    in units of ``corner_d``, short of its top in units of ``corner_g`` (both in px)."""
    err = np.empty((h.shape[0], 2, v.shape[0]))
    for i in range(v.shape[0]):
        top_x, top_y = ends[v[i], 0], ends[v[i], 1]
        dx, dy = ends[v[i], 2] - top_x, ends[v[i], 3] - top_y
        norm = max(np.hypot(dx, dy), 1e-12)
        ux, uy = dx / norm, dy / norm  # down the post
        for j in range(h.shape[0]):
            for e in range(2):
                rx, ry = ends[h[j], 2 * e] - top_x, ends[h[j], 2 * e + 1] - top_y
                along = rx * ux + ry * uy  # > 0: the post passes the end
                across = abs(rx * uy - ry * ux)
                err[j, e, i] = maximum(
                    maximum(across, maximum(along, 0.0)) / corner_d, maximum(-along, 0.0) / corner_g
                )
    return err


@njit(cache=True)
def _closed_frames(
    err: np.ndarray, corner: np.ndarray, lo: float, hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every (lintel h, post a at its end 0, post b at its end 1) whose corners close and
    whose width is plausible, in that order, with its residual (the mean corner error).
    ``corner[h, end, a]`` is the door-plane position of the top corner of post a there."""
    nh, nv = err.shape[0], err.shape[2]
    n = 0
    for j in range(nh):
        c0, c1 = 0, 0
        for i in range(nv):
            c0 += err[j, 0, i] <= 1.0
            c1 += err[j, 1, i] <= 1.0
        n += c0 * c1
    res, combos = np.empty(n), np.empty(n, COMBINATION)
    n = 0
    for j in range(nh):
        for a in range(nv):
            if not err[j, 0, a] <= 1.0:
                continue
            for b in range(nv):
                if not err[j, 1, b] <= 1.0 or a == b:
                    continue
                if _width_ok(corner[j, 0, a, 0], corner[j, 0, a, 1], corner[j, 1, b, 0],
                             corner[j, 1, b, 1], lo, hi):  # fmt: skip
                    res[n] = 0.5 * (err[j, 0, a] + err[j, 1, b])
                    combos[n].lintel, combos[n].post0, combos[n].post1 = j, a, b
                    n += 1
    return res[:n], combos[:n]


@njit(cache=True)
def _closed_corners(
    err: np.ndarray, corner: np.ndarray, h_plane: np.ndarray, lo: float, hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every (lintel h, post 0, post 1) of one post whose corner closes at an end of h (the
    other post absent), the door from the post to the lintel's other end (``h_plane``)
    being plausibly wide, with its residual (the corner error). In that order a post at
    end 1, (h, -1, a), comes before one at end 0, (h, a, -1)."""
    nh, nv = err.shape[0], err.shape[2]
    n = 2 * nh * nv
    res, combos = np.empty(n), np.empty(n, COMBINATION)
    n = 0
    for j in range(nh):
        for e in (1, 0):
            ox, oy = h_plane[j, 1 - e, 0], h_plane[j, 1 - e, 1]
            for a in range(nv):
                cx, cy = corner[j, e, a, 0], corner[j, e, a, 1]
                if err[j, e, a] <= 1.0 and _width_ok(cx, cy, ox, oy, lo, hi):
                    res[n] = err[j, e, a]
                    combos[n].lintel = j
                    combos[n].post0, combos[n].post1 = (a, -1) if e == 0 else (-1, a)
                    n += 1
    return res[:n], combos[:n]


@njit(cache=True)
def _post_pairs(
    band: np.ndarray, span: np.ndarray, v_plane: np.ndarray, lo: float, hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every (no lintel, post a, post b) of posts in ``band`` without a lintel, b
    counter-clockwise of a (``span[k, i]`` from band[i] to band[k]) and plausibly wide at
    the posts' tops, in that order, with its residual: the angular span, so that
    neighbouring posts pair first (in [0, 1))."""
    nb = band.shape[0]
    res, combos = np.empty(nb * nb), np.empty(nb * nb, COMBINATION)
    n = 0
    for i in range(nb):
        a = band[i]
        for k in range(nb):
            b = band[k]
            if span[k, i] > 0 and _width_ok(
                v_plane[a, 0], v_plane[a, 1], v_plane[b, 0], v_plane[b, 1], lo, hi
            ):
                res[n] = span[k, i] / np.pi
                combos[n].lintel, combos[n].post0, combos[n].post1 = -1, a, b
                n += 1
    return res[:n], combos[:n]


@njit(cache=True)
def _fit_and_free(pattern, c, used_v, used_h, v_double, h_double):  # type: ignore[no-untyped-def]
    """Are the lines of combination ``c`` (a ``COMBINATION`` record) unused, and do they fit
    the slots of ``pattern`` (a ``PATTERN_ROW`` record; two posts in either order)?"""
    j, a, b = c.lintel, c.post0, c.post1
    if j >= 0 and (used_h[j] or not _fits(pattern.lintel, h_double[j])):
        return False
    if pattern.posts == 1:
        one = max(a, b)
        return not used_v[one] and _fits(pattern.post0, v_double[one])
    if used_v[a] or used_v[b]:
        return False
    in_order = _fits(pattern.post0, v_double[a]) and _fits(pattern.post1, v_double[b])
    swapped = _fits(pattern.post1, v_double[a]) and _fits(pattern.post0, v_double[b])
    return in_order or swapped


@njit(cache=True)
def _clashes(doors: np.ndarray, n_doors: int, b0: float, b1: float, max_overlap: float) -> bool:
    """Does a door spanning bearings b0 to b1 overlap an accepted one by more than allowed?"""
    for o in range(n_doors):
        if _overlap(b0, b1, doors[o].bearing0, doors[o].bearing1) > max_overlap:
            return True
    return False


@njit(cache=True, error_model="numpy")
def _recognise(
    patterns: np.ndarray,
    tol: Tolerances,
    ends: np.ndarray,
    vertical: np.ndarray,
    double: np.ndarray,
    post: np.ndarray,
    bearing: np.ndarray,
    cos_b: np.ndarray,
    sin_b: np.ndarray,
    sin_e: np.ndarray,
    tan_e: np.ndarray,
    band: np.ndarray,
    span: np.ndarray,
) -> np.ndarray:
    """The accepted doors (``DOOR`` records) of the enabled ``patterns`` (``PATTERN_ROW``
    records), tried in order, among the door-frame lines ``ends`` (n, 4) (p0, p1), which are
    vertical, double, posts (vertical and long enough). ``bearing`` to ``tan_e`` are how the
    camera sees each line's p0, p1 and midpoint (columns ``P0``, ``P1``, ``MID``): bearing,
    its cosine and sine, the elevation's sine and tangent. ``band`` are the lines of the
    posts that may stand without a lintel and ``span`` the angular spans between them."""
    v, h_line = np.flatnonzero(post), np.flatnonzero(~vertical)
    nv, nh = v.shape[0], h_line.shape[0]
    lo, hi = tol.width_min, tol.width_max
    # a post's bearing is its midpoint's; a top corner is seen along the post's bearing at
    # the elevation of the lintel's end, else of the post's top; cut at door height
    v_bearing = bearing[v, MID]
    v_plane, corner = np.empty((nv, 2)), np.empty((nh, 2, nv, 2))
    h_plane = np.empty((nh, 2, 2))
    for i in range(nv):
        d = _door_plane(tol.rise, sin_e[v[i], P0], tan_e[v[i], P0])
        v_plane[i, 0], v_plane[i, 1] = d * cos_b[v[i], MID], d * sin_b[v[i], MID]
    for j in range(nh):
        for e in range(2):
            q = h_line[j]
            d = _door_plane(tol.rise, sin_e[q, e], tan_e[q, e])
            h_plane[j, e, 0], h_plane[j, e, 1] = d * cos_b[q, e], d * sin_b[q, e]
            for i in range(nv):
                corner[j, e, i, 0] = d * cos_b[v[i], MID]
                corner[j, e, i, 1] = d * sin_b[v[i], MID]
    err = _corner_errors(ends, v, h_line, tol.corner_distance, tol.corner_gap)
    local = np.full(ends.shape[0], -1)
    local[v] = np.arange(nv)
    # Each pattern's combinations are those of one of these lists whose lines are free and
    # fit its slots. Each list is ranked once as sorted() ranks the tuples (residual,
    # lintel, post 0, post 1): the stable sort keeps ties in (lintel, post 0, post 1)
    # order, and a sub-list keeps that ranking.
    f_res, f_combos = _closed_frames(err, corner, lo, hi)
    c_res, c_combos = _closed_corners(err, corner, h_plane, lo, hi)
    p_res, p_combos = _post_pairs(local[band], span, v_plane, lo, hi)
    f_order = np.argsort(f_res, kind="mergesort")
    c_order = np.argsort(c_res, kind="mergesort")
    p_order = np.argsort(p_res, kind="mergesort")
    v_double, h_double = double[v], double[h_line]
    used_v, used_h = np.zeros(nv, np.bool_), np.zeros(nh, np.bool_)
    doors = np.empty(nv, DOOR)  # a door has a post
    n_doors = 0
    for k in range(patterns.shape[0]):
        pattern = patterns[k]
        if pattern.lintel != NO_SLOT and pattern.posts == 2:
            res, combos, order = f_res, f_combos, f_order
        elif pattern.lintel != NO_SLOT:
            res, combos, order = c_res, c_combos, c_order
        else:
            res, combos, order = p_res, p_combos, p_order
        for i in order:  # greedily by rank
            c = combos[i]
            j, a, b = c.lintel, c.post0, c.post1
            if not _fit_and_free(pattern, c, used_v, used_h, v_double, h_double):
                continue
            # the missing post stands at the lintel's end
            b0 = v_bearing[a] if a >= 0 else bearing[h_line[j], P0]
            b1 = v_bearing[b] if b >= 0 else bearing[h_line[j], P1]
            if _clashes(doors, n_doors, b0, b1, tol.max_overlap):
                continue
            door = doors[n_doors]
            door.pattern, door.residual, door.bearing0, door.bearing1 = k, res[i], b0, b1
            door.post0 = v[a] if a >= 0 else -1
            door.post1 = v[b] if b >= 0 else -1
            door.lintel = h_line[j] if j >= 0 else -1
            n_doors += 1
            if a >= 0:
                used_v[a] = True
            if b >= 0:
                used_v[b] = True
            if j >= 0:
                used_h[j] = True
    return doors[:n_doors]
