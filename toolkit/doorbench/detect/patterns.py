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
patterns are tried in table order, skipping those not in ``patterns_enabled``. Post 0 is the
clockwise one: the door spans counter-clockwise from post 0 to post 1 (less than 180 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from doorbench.camera import OmniCamera
from doorbench.detect.lines import LineStage
from doorbench.errors import DoorbenchError
from doorbench.records import Detection, Segment


@dataclass(frozen=True)
class PatternSpec:
    """One door-frame pattern: its posts ("DD", "SS", "D", "S" or "") and lintel ("D", "S", "")."""

    name: str
    posts: str
    lintel: str

    def __post_init__(self) -> None:
        if (
            len(self.posts) > 2
            or set(self.posts + self.lintel) - {"D", "S"}
            or len(self.lintel) > 1
        ):
            raise DoorbenchError(
                f"patterns.table: pattern {self.name!r}: posts must be up to two of D/S and "
                f"lintel one of D, S or empty, got posts={self.posts!r} lintel={self.lintel!r}"
            )
        if len(self.posts) + len(self.lintel) < 2:
            raise DoorbenchError(f"patterns.table: pattern {self.name!r} needs at least two parts")


# Posada §2.3 / Fig. 3 as reconstructed in the design notes, in priority order.
PATTERN_TABLE: tuple[PatternSpec, ...] = (
    PatternSpec("a", "DD", "D"),
    PatternSpec("b", "DD", "S"),
    PatternSpec("c", "SS", "D"),
    PatternSpec("d", "SS", "S"),
    PatternSpec("e", "DD", ""),
    PatternSpec("f", "D", "D"),
    PatternSpec("g", "D", "S"),
    PatternSpec("h", "S", "D"),
    PatternSpec("i", "SS", ""),
    PatternSpec("j", "S", "S"),
)


@dataclass(frozen=True)
class PatternParams:
    """Parameters of door-frame recognition (Posada §2.3; tolerances are not in the paper)."""

    patterns_enabled: str = "abcdefgh"  # Posada §2.3: i and j are ambiguous
    table: tuple[PatternSpec, ...] = PATTERN_TABLE  # Posada Fig. 3 (design notes)
    corner_distance: float = 0.05  # lintel end off the post's line, fraction of the radius
    corner_gap: float = 0.05  # post top short of the lintel end, fraction of the radius
    min_post_length: float = 0.08  # fraction of the image radius
    post_top_radius: tuple[float, float] = (0.12, 0.33)  # lintel band (§2.2) +- corner_distance
    door_height_m: float = 2.05  # height of the top corners (design notes' lintel)
    # plausible widths: single doors 0.6-1.0 m, double doors to 1.8 m, with a margin for
    # the measurement (not in the paper)
    door_width_m: tuple[float, float] = (0.5, 2.0)
    max_overlap: float = 0.5  # a door may cover at most this of an accepted door's bearings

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


@dataclass(frozen=True)
class DoorMatch:
    """A recognised door and the lines it used (indices into ``LineStage.doubles``)."""

    detection: Detection
    lines: tuple[int, ...]


# Slot kinds as the kernel sees them: 1 a double line, 0 a single one, -1 no slot.
_KIND = {"D": 1, "S": 0, "": -1}
_TWO_PI = 2 * np.pi


class _Frame(NamedTuple):
    """Geometry of the posts and lintels of one frame, computed once with numpy (one camera
    lift; the transcendental functions as numpy computes them, vectorised, so that what the
    kernel compares and sorts keeps its bits whatever the machine's vector maths)."""

    v: np.ndarray  # posts: indices into the door-frame lines
    h: np.ndarray  # lintels: indices into the door-frame lines
    v_top: np.ndarray  # (nv, 2) a post's top end (p0)
    v_down: np.ndarray  # (nv, 2) unit vector from its top down the post
    v_bearing: np.ndarray  # (nv,) bearing of the post's midpoint's ray
    v_dir: np.ndarray  # (nv, 2) cos, sin of the bearing
    v_dist: np.ndarray  # (nv,) floor distance of the door-height point seen at its top
    v_top_r: np.ndarray  # (nv,) radius of the top, fraction of the image radius
    v_double: np.ndarray
    h_ends: np.ndarray  # (nh, 2, 2) a lintel's ends p0, p1
    h_bearing: np.ndarray  # (nh, 2) bearings of the ends' rays
    h_dir: np.ndarray  # (nh, 2, 2) cos, sin of those
    h_dist: np.ndarray  # (nh, 2) floor distance of the door-height point seen at each end
    h_double: np.ndarray

    @classmethod
    def of(cls, lines: LineStage, camera: OmniCamera, params: PatternParams) -> _Frame:
        ends, vertical = lines.door_lines, lines.door_vertical
        min_len = params.min_post_length * camera.radius
        length = np.hypot(ends[:, 2] - ends[:, 0], ends[:, 3] - ends[:, 1])
        post = vertical & (length >= min_len)
        # a post's length is Line.length (math.hypot), which may differ from numpy's in the
        # last bit: decide with it where that could matter
        for i in np.flatnonzero(vertical & (np.abs(length - min_len) <= 1e-12 * min_len)):
            post[i] = math.hypot(ends[i, 2] - ends[i, 0], ends[i, 3] - ends[i, 1]) >= min_len
        v, h = np.flatnonzero(post), np.flatnonzero(~vertical)
        p0, p1 = ends[v, :2], ends[v, 2:]
        nv = len(v)
        # bearings and elevations of post midpoints, post tops and lintel ends: one lift
        ray = camera.pixel_to_ray(np.concatenate([0.5 * (p0 + p1), p0, ends[h].reshape(-1, 2)]))
        bearing = np.arctan2(ray[:, 1], ray[:, 0])
        elevation = np.arcsin(np.clip(ray[:, 2], -1.0, 1.0))[nv:]
        # the point at door height seen at an elevation: its floor distance; NaN where that
        # ray does not rise (or fall) to door height
        rise = params.door_height_m - camera.mount_height_m
        with np.errstate(divide="ignore", invalid="ignore"):
            dist = np.where(np.sin(elevation) * rise > 0, rise / np.tan(elevation), np.nan)
        direction = np.stack([np.cos(bearing), np.sin(bearing)], axis=-1)
        down = p1 - p0
        return cls(
            v=v,
            h=h,
            v_top=p0,
            v_down=down / np.maximum(np.hypot(down[:, 0], down[:, 1]), 1e-12)[:, None],
            v_bearing=bearing[:nv],
            v_dir=direction[:nv],
            v_dist=dist[:nv],
            v_top_r=np.hypot(p0[:, 0] - camera.cx, p0[:, 1] - camera.cy) / camera.radius,
            v_double=lines.door_double[v],
            h_ends=ends[h].reshape(-1, 2, 2),
            h_bearing=bearing[2 * nv :].reshape(-1, 2),
            h_dir=direction[2 * nv :].reshape(-1, 2, 2),
            h_dist=dist[nv:].reshape(-1, 2),
            h_double=lines.door_double[h],
        )


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * a))


def recognise_matches(
    lines: LineStage, camera: OmniCamera, params: PatternParams
) -> list[DoorMatch]:
    """Match the frame's lines with the enabled patterns in priority order (Posada §2.3)."""
    specs = [s for s in params.table if s.name in params.patterns_enabled]
    f = _Frame.of(lines, camera, params)
    if not len(f.v) or not specs:  # every pattern has a post
        return []
    code = np.array(
        [[len(s.posts), _KIND[s.posts[0]], _KIND[s.posts[-1]], _KIND[s.lintel]]
         for s in specs],
        dtype=np.int64,
    )  # fmt: skip
    p = params
    top = (f.v_top_r >= p.post_top_radius[0]) & (f.v_top_r <= p.post_top_radius[1])
    band = np.flatnonzero(top) if (code[:, 3] < 0).any() else np.zeros(0, dtype=np.int64)
    b = f.v_bearing[band]
    # angular span from post a to post b (every pair of posts that may stand without a lintel)
    span = _wrap(b[None, :] - b[:, None])
    r = camera.radius
    tol = np.array(
        [p.corner_distance * r, p.corner_gap * r, *p.door_width_m, p.max_overlap], dtype=float
    )
    found = _recognise(
        code, tol, f.v_top, f.v_down, f.v_bearing, f.v_dir, f.v_dist, f.v_double,
        f.h_ends, f.h_bearing, f.h_dir, f.h_dist, f.h_double, band, span,
    )  # fmt: skip
    out = []
    for k, h, a, b_, residual in zip(*(x.tolist() for x in found), strict=True):
        posts = [v for v in (a, b_) if v >= 0]
        used = [int(f.v[v]) for v in posts] + ([int(f.h[h])] if h >= 0 else [])
        det = _detection(specs[k].name, f, lines, (a, b_), h, residual)
        out.append(DoorMatch(det, tuple(sorted(used))))
    return out


def _segment(lines: LineStage, i: int) -> Segment:
    return Segment(*lines.door_lines[i].tolist())


def _detection(
    name: str, f: _Frame, lines: LineStage, posts: tuple[int, int], h: int, residual: float
) -> Detection:
    """posts: indices into f.v for post 0 and post 1 (-1 when absent); h into f.h (-1)."""
    bearing = [0.0, 0.0]
    segs = [Segment(), Segment()]
    double = [False, False]
    for k, v in enumerate(posts):
        if v >= 0:
            bearing[k] = float(f.v_bearing[v])
            segs[k] = _segment(lines, int(f.v[v]))
            double[k] = bool(f.v_double[v])
        else:  # the missing post stands at the lintel's end
            bearing[k] = float(f.h_bearing[h, k])
    return Detection(
        pattern=name,
        post_present=(posts[0] >= 0, posts[1] >= 0),
        post_bearing=(bearing[0], bearing[1]),
        post_segment=(segs[0], segs[1]),
        post_double=(double[0], double[1]),
        has_lintel=h >= 0,
        lintel_segment=_segment(lines, int(f.h[h])) if h >= 0 else Segment(),
        lintel_double=bool(f.h_double[h]) if h >= 0 else False,
        score=float(1.0 - 0.5 * min(residual, 1.0)),
    )


@njit(cache=True)
def _max(a: float, b: float) -> float:
    """np.maximum of two floats (NaN wins)."""
    return a if a >= b or a != a else b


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


@njit(cache=True)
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


@njit(cache=True)
def _recognise(
    code: np.ndarray,
    tol: np.ndarray,
    v_top: np.ndarray,
    v_down: np.ndarray,
    v_bearing: np.ndarray,
    v_dir: np.ndarray,
    v_dist: np.ndarray,
    v_double: np.ndarray,
    h_ends: np.ndarray,
    h_bearing: np.ndarray,
    h_dir: np.ndarray,
    h_dist: np.ndarray,
    h_double: np.ndarray,
    band: np.ndarray,
    span: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The doors of the enabled patterns ``code`` (rows: number of posts, kinds of post slots
    0 and 1, kind of the lintel slot), tried in order. Returns the accepted (pattern row,
    lintel, post 0, post 1, residual), -1 for an absent line."""
    corner_d, corner_g, lo, hi, max_overlap = tol[0], tol[1], tol[2], tol[3], tol[4]
    nv, nh, nb = v_top.shape[0], h_ends.shape[0], band.shape[0]
    # err[h, end, v]: how far post v misses end ``end`` of lintel h, in units of the
    # tolerances (<= 1: the corner closes): across the post's line and beyond its top in
    # units of corner_distance, short of its top in units of corner_gap
    err = np.empty((nh, 2, nv))
    for h in range(nh):
        for e in range(2):
            for v in range(nv):
                rx, ry = h_ends[h, e, 0] - v_top[v, 0], h_ends[h, e, 1] - v_top[v, 1]
                along = rx * v_down[v, 0] + ry * v_down[v, 1]  # > 0: the post passes the end
                across = abs(rx * v_down[v, 1] - ry * v_down[v, 0])
                err[h, e, v] = _max(
                    _max(across, _max(along, 0.0)) / corner_d, _max(-along, 0.0) / corner_g
                )
    # Every admissible combination of the frame, in (lintel, post 0, post 1) order, with its
    # residual; patterns then pick those whose lines fit their slots and are free.
    # Frames: (lintel h, post a at its end 0, post b at its end 1) whose corners close and
    # whose width is plausible (a corner seen along the post's bearing at the elevation of
    # the lintel's end); residual: the mean corner error.
    n3 = 0
    for h in range(nh):
        n3 += (err[h, 0] <= 1.0).sum() * (err[h, 1] <= 1.0).sum()
    f_res, f_h, f_a, f_b = (
        np.empty(n3),
        np.empty(n3, np.int64),
        np.empty(n3, np.int64),
        np.empty(n3, np.int64),
    )
    n3 = 0
    for h in range(nh):
        d0, d1 = h_dist[h, 0], h_dist[h, 1]
        for a in range(nv):
            if not err[h, 0, a] <= 1.0:
                continue
            for b in range(nv):
                if not err[h, 1, b] <= 1.0 or a == b:
                    continue
                ok = _width_ok(
                    d0 * v_dir[a, 0], d0 * v_dir[a, 1], d1 * v_dir[b, 0], d1 * v_dir[b, 1], lo, hi
                )
                if ok:
                    f_res[n3] = 0.5 * (err[h, 0, a] + err[h, 1, b])
                    f_h[n3], f_a[n3], f_b[n3] = h, a, b
                    n3 += 1
    # Corners: (lintel h, end, post a) whose corner closes, the door from post a to the
    # lintel's other end being plausibly wide; residual: the corner error. In (h, post 0,
    # post 1) order the posts at end 1, (h, -1, a), come before those at end 0, (h, a, -1).
    n2 = (err <= 1.0).sum()
    c_res, c_h, c_a, c_b = (
        np.empty(n2),
        np.empty(n2, np.int64),
        np.empty(n2, np.int64),
        np.empty(n2, np.int64),
    )
    n2 = 0
    for h in range(nh):
        for e in (1, 0):
            d, o = h_dist[h, e], h_dist[h, 1 - e]
            ox, oy = o * h_dir[h, 1 - e, 0], o * h_dir[h, 1 - e, 1]
            for a in range(nv):
                if err[h, e, a] <= 1.0 and _width_ok(
                    d * v_dir[a, 0], d * v_dir[a, 1], ox, oy, lo, hi
                ):
                    c_res[n2] = err[h, e, a]
                    c_h[n2] = h
                    c_a[n2], c_b[n2] = (a, -1) if e == 0 else (-1, a)
                    n2 += 1
    # Pairs of posts without a lintel, both tops in the lintel band: post b counter-clockwise
    # of post a, plausibly wide at the posts' tops; residual: the angular span, so that
    # neighbouring posts pair first (in [0, 1)).
    p_res, p_a, p_b = np.empty(nb * nb), np.empty(nb * nb, np.int64), np.empty(nb * nb, np.int64)
    n1 = 0
    for i in range(nb):
        a = band[i]
        for j in range(nb):
            b = band[j]
            ok = span[i, j] > 0 and _width_ok(
                v_dist[a] * v_dir[a, 0],
                v_dist[a] * v_dir[a, 1],
                v_dist[b] * v_dir[b, 0],
                v_dist[b] * v_dir[b, 1],
                lo,
                hi,
            )
            if ok:
                p_res[n1] = span[i, j] / np.pi
                p_a[n1], p_b[n1] = a, b
                n1 += 1
    used_v, used_h = np.zeros(nv, np.bool_), np.zeros(nh, np.bool_)
    out = np.empty((nv, 4), np.int64)  # (pattern, h, post 0, post 1): a door has a post
    out_f = np.empty((nv, 3))  # (residual, bearing of post 0, of post 1)
    n_out = 0
    for k in range(code.shape[0]):
        n_posts, s0, s1, lk = code[k, 0], code[k, 1], code[k, 2], code[k, 3]
        # the pattern's combinations: those whose lines are free and fit the slots
        if lk >= 0 and n_posts == 2:
            keep = np.zeros(n3, np.bool_)
            for i in range(n3):
                h, a, b = f_h[i], f_a[i], f_b[i]
                keep[i] = (
                    not used_h[h]
                    and _fits(lk, h_double[h])
                    and not used_v[a]
                    and not used_v[b]
                    and (
                        (_fits(s0, v_double[a]) and _fits(s1, v_double[b]))
                        or (_fits(s1, v_double[a]) and _fits(s0, v_double[b]))
                    )
                )
            res, hs, post0, post1 = f_res[:n3][keep], f_h[:n3][keep], f_a[:n3][keep], f_b[:n3][keep]
        elif lk >= 0:
            keep = np.zeros(n2, np.bool_)
            for i in range(n2):
                h, a = c_h[i], max(c_a[i], c_b[i])
                keep[i] = (
                    not used_h[h]
                    and _fits(lk, h_double[h])
                    and not used_v[a]
                    and _fits(s0, v_double[a])
                )
            res, hs, post0, post1 = c_res[:n2][keep], c_h[:n2][keep], c_a[:n2][keep], c_b[:n2][keep]
        else:
            keep = np.zeros(n1, np.bool_)
            for i in range(n1):
                a, b = p_a[i], p_b[i]
                keep[i] = (
                    not used_v[a]
                    and not used_v[b]
                    and (
                        (_fits(s0, v_double[a]) and _fits(s1, v_double[b]))
                        or (_fits(s1, v_double[a]) and _fits(s0, v_double[b]))
                    )
                )
            res, post0, post1 = p_res[:n1][keep], p_a[:n1][keep], p_b[:n1][keep]
            hs = np.full(len(res), -1, np.int64)
        # greedily by residual, as sorted() ranks the tuples (residual, lintel, post 0,
        # post 1): the stable sort keeps ties in (lintel, post 0, post 1) order
        for i in np.argsort(res, kind="mergesort"):
            h, a, b = hs[i], post0[i], post1[i]
            if (a >= 0 and used_v[a]) or (b >= 0 and used_v[b]) or (h >= 0 and used_h[h]):
                continue
            # the missing post stands at the lintel's end
            b0 = v_bearing[a] if a >= 0 else h_bearing[h, 0]
            b1 = v_bearing[b] if b >= 0 else h_bearing[h, 1]
            clash = False
            for j in range(n_out):
                if _overlap(b0, b1, out_f[j, 1], out_f[j, 2]) > max_overlap:
                    clash = True
                    break
            if clash:
                continue
            if a >= 0:
                used_v[a] = True
            if b >= 0:
                used_v[b] = True
            if h >= 0:
                used_h[h] = True
            out[n_out, 0], out[n_out, 1], out[n_out, 2], out[n_out, 3] = k, h, a, b
            out_f[n_out, 0], out_f[n_out, 1], out_f[n_out, 2] = res[i], b0, b1
            n_out += 1
    return out[:n_out, 0], out[:n_out, 1], out[:n_out, 2], out[:n_out, 3], out_f[:n_out, 0]
