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

from dataclasses import dataclass

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.detect.lines import Line, LineStage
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


def _wrap(a: np.ndarray | float) -> np.ndarray:
    return np.angle(np.exp(1j * np.asarray(a, dtype=float)))


def _fits(slot: str, double: np.ndarray) -> np.ndarray:
    """A double line fills any slot, a single one only an S slot."""
    return double if slot == "D" else np.ones_like(double)


def _segment(line: Line) -> Segment:
    return Segment(line.p0[0], line.p0[1], line.p1[0], line.p1[1])


class _Candidates:
    """Geometry of the posts and lintels of one frame, computed once."""

    def __init__(self, lines: list[Line], camera: OmniCamera, params: PatternParams):
        self.camera, self.params, self.lines = camera, params, lines
        min_len = params.min_post_length * camera.radius
        v = [i for i, ln in enumerate(lines) if ln.kind == "vertical" and ln.length >= min_len]
        h = [i for i, ln in enumerate(lines) if ln.kind == "horizontal"]
        self.v, self.h = np.array(v, dtype=int), np.array(h, dtype=int)
        p0 = np.array([lines[i].p0 for i in v]).reshape(-1, 2)
        p1 = np.array([lines[i].p1 for i in v]).reshape(-1, 2)
        self.v_top = p0
        down = p1 - p0
        self.v_down = down / np.maximum(np.hypot(down[:, 0], down[:, 1]), 1e-12)[:, None]
        ends = np.array([[lines[i].p0, lines[i].p1] for i in h]).reshape(-1, 2, 2)
        # bearings and elevations of post midpoints, post tops and lintel ends: one lift
        nv = len(p0)
        ray = camera.pixel_to_ray(np.concatenate([0.5 * (p0 + p1), p0, ends.reshape(-1, 2)]))
        bearing = np.arctan2(ray[:, 1], ray[:, 0])
        elevation = np.arcsin(np.clip(ray[:, 2], -1.0, 1.0))
        self.v_bearing = bearing[:nv]
        self.v_plane = self.on_door_plane(self.v_bearing, elevation[nv : 2 * nv])
        self.v_top_r = np.hypot(p0[:, 0] - camera.cx, p0[:, 1] - camera.cy) / camera.radius
        self.v_double = np.array([lines[i].double for i in v], dtype=bool)
        self.h_ends = ends
        self.h_bearing = bearing[2 * nv :].reshape(-1, 2)
        self.h_elevation = elevation[2 * nv :].reshape(-1, 2)
        self.h_plane = self.on_door_plane(self.h_bearing, self.h_elevation)
        # corners[h, end, v]: the top corner of post v closing end ``end`` of lintel h, seen
        # along the post's bearing at the lintel end's elevation
        self.corners = self.on_door_plane(self.v_bearing, self.h_elevation[..., None])
        self.h_double = np.array([lines[i].double for i in h], dtype=bool)
        self._corner: np.ndarray | None = None
        self._triples: tuple[np.ndarray, ...] | None = None
        self._pairs: tuple[np.ndarray, ...] | None = None

    def on_door_plane(self, bearing: np.ndarray, elevation: np.ndarray) -> np.ndarray:
        """Floor-plane position (..., 2) of the point at door height seen along ``bearing``
        at ``elevation``; NaN where that ray does not rise (or fall) to door height."""
        rise = self.params.door_height_m - self.camera.mount_height_m
        with np.errstate(divide="ignore", invalid="ignore"):
            dist = np.where(np.sin(elevation) * rise > 0, rise / np.tan(elevation), np.nan)
        return np.stack([dist * np.cos(bearing), dist * np.sin(bearing)], axis=-1)

    def width_ok(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Do top corners at door-plane positions a and b (..., 2) make a plausible door?"""
        lo, hi = self.params.door_width_m
        with np.errstate(invalid="ignore"):
            w = np.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])
            return (w >= lo) & (w <= hi)

    def corner_error(self) -> np.ndarray:
        """(n_lintels, 2, n_posts) how far every post misses each end of every lintel, in
        units of the tolerances (<= 1: the corner closes): across the post's line and beyond
        its top in units of ``corner_distance``, short of its top in units of ``corner_gap``."""
        if self._corner is not None:
            return self._corner
        p, r = self.params, self.camera.radius
        rel = self.h_ends[:, :, None, :] - self.v_top[None, None, :, :]
        ux, uy = self.v_down[:, 0], self.v_down[:, 1]
        along = rel[..., 0] * ux + rel[..., 1] * uy  # > 0: the post passes the end
        across = np.abs(rel[..., 0] * uy - rel[..., 1] * ux)
        self._corner = np.maximum(
            np.maximum(across, np.maximum(along, 0.0)) / (p.corner_distance * r),
            np.maximum(-along, 0.0) / (p.corner_gap * r),
        )
        return self._corner

    def closed_frames(self) -> tuple[np.ndarray, ...]:
        """Every (lintel h, post a at its end 0, post b at its end 1) whose corners close and
        whose width is plausible, with its residual (the mean corner error): (h, a, b, res).
        Computed once per frame; patterns then pick the triples whose lines fit their slots."""
        if self._triples is None:
            err = self.corner_error()
            h, a, b = np.nonzero((err[:, 0, :, None] <= 1.0) & (err[:, 1, None, :] <= 1.0))
            ok = (a != b) & self.width_ok(self.corners[h, 0, a], self.corners[h, 1, b])
            h, a, b = h[ok], a[ok], b[ok]
            self._triples = (h, a, b, 0.5 * (err[h, 0, a] + err[h, 1, b]))
        return self._triples

    def closed_corners(self) -> tuple[np.ndarray, ...]:
        """Every (lintel h, end, post a) whose corner closes, the door from post a to the
        lintel's other end being plausibly wide, with its corner error: (h, end, a, res)."""
        if self._pairs is None:
            err = self.corner_error()
            h, end, a = np.nonzero(err <= 1.0)
            ok = self.width_ok(self.corners[h, end, a], self.h_plane[h, 1 - end])
            h, end, a = h[ok], end[ok], a[ok]
            self._pairs = (h, end, a, err[h, end, a])
        return self._pairs


def _detection(
    spec: PatternSpec, c: _Candidates, posts: tuple[int, int], h: int, residual: float
) -> Detection:
    """posts: indices into c.v for post 0 and post 1 (-1 when absent); h into c.h (-1)."""
    lines = c.lines
    bearing = [0.0, 0.0]
    segs = [Segment(), Segment()]
    double = [False, False]
    for k, v in enumerate(posts):
        if v >= 0:
            bearing[k] = float(c.v_bearing[v])
            segs[k] = _segment(lines[c.v[v]])
            double[k] = bool(c.v_double[v])
        else:  # the missing post stands at the lintel's end
            bearing[k] = float(c.h_bearing[h, k])
    lintel = lines[c.h[h]] if h >= 0 else None
    return Detection(
        pattern=spec.name,
        post_present=(posts[0] >= 0, posts[1] >= 0),
        post_bearing=(bearing[0], bearing[1]),
        post_segment=(segs[0], segs[1]),
        post_double=(double[0], double[1]),
        has_lintel=lintel is not None,
        lintel_segment=_segment(lintel) if lintel is not None else Segment(),
        lintel_double=lintel.double if lintel is not None else False,
        score=float(1.0 - 0.5 * min(residual, 1.0)),
    )


def _with_lintel(
    spec: PatternSpec, c: _Candidates, free_v: np.ndarray, free_h: np.ndarray
) -> list[tuple]:
    """Admissible (residual, h, post0, post1) combinations of a pattern with a lintel."""
    closed = c.closed_frames() if len(spec.posts) == 2 else c.closed_corners()
    if not len(closed[0]):  # no corner closes: nothing to rank
        return []
    fits = [free_v & _fits(slot, c.v_double) for slot in spec.posts]
    lintel_ok = free_h & _fits(spec.lintel, c.h_double)
    if len(spec.posts) == 2:
        h, a, b, res = closed
        ok = lintel_ok[h] & ((fits[0][a] & fits[1][b]) | (fits[1][a] & fits[0][b]))
        cols = (res[ok].tolist(), h[ok].tolist(), a[ok].tolist(), b[ok].tolist())
        return list(zip(*cols, strict=True))
    h, end, a, res = closed
    ok = lintel_ok[h] & fits[0][a]
    post0 = np.where(end == 0, a, -1)[ok].tolist()
    post1 = np.where(end == 1, a, -1)[ok].tolist()
    return list(zip(res[ok].tolist(), h[ok].tolist(), post0, post1, strict=True))


def _posts_only(spec: PatternSpec, c: _Candidates, free_v: np.ndarray) -> list[tuple]:
    """Admissible (residual, -1, post0, post1) pairs of posts without a lintel."""
    p = c.params
    fits = [free_v & _fits(slot, c.v_double) for slot in spec.posts]
    ok = np.logical_or.reduce(fits)
    ok &= (c.v_top_r >= p.post_top_radius[0]) & (c.v_top_r <= p.post_top_radius[1])
    idx = np.flatnonzero(ok)
    if len(idx) < 2 or len(spec.posts) < 2:
        return []
    a, b = idx[:, None], idx[None, :]  # every (post a, post b), by broadcasting
    span = _wrap(c.v_bearing[b] - c.v_bearing[a])
    slots = (fits[0][a] & fits[1][b]) | (fits[1][a] & fits[0][b])
    pair = (span > 0) & slots & c.width_ok(c.v_plane[a], c.v_plane[b])
    # residual: the angular span, so that neighbouring posts pair first (in [0, 1))
    i, j = np.nonzero(pair)
    post0, post1 = idx[i].tolist(), idx[j].tolist()
    return list(zip((span[i, j] / np.pi).tolist(), [-1] * len(post0), post0, post1, strict=True))


def recognise_matches(
    lines: LineStage, camera: OmniCamera, params: PatternParams
) -> list[DoorMatch]:
    """Match the frame's lines with the enabled patterns in priority order (Posada §2.3)."""
    c = _Candidates(lines.doubles, camera, params)
    used_v = np.zeros(len(c.v), dtype=bool)
    used_h = np.zeros(len(c.h), dtype=bool)
    out: list[DoorMatch] = []
    for spec in params.table:
        if spec.name not in params.patterns_enabled or (len(c.v) == 0 and spec.posts):
            continue
        if spec.lintel:
            combos = _with_lintel(spec, c, ~used_v, ~used_h)
        else:
            combos = _posts_only(spec, c, ~used_v)
        for residual, h, a, b in sorted(combos):
            posts = [v for v in (a, b) if v >= 0]
            if any(used_v[posts]) or (h >= 0 and used_h[h]):
                continue
            det = _detection(spec, c, (a, b), h, residual)
            if any(_overlap(det, m.detection) > params.max_overlap for m in out):
                continue
            used_v[posts] = True
            if h >= 0:
                used_h[h] = True
            used = tuple(sorted([int(c.v[v]) for v in posts] + ([int(c.h[h])] if h >= 0 else [])))
            out.append(DoorMatch(det, used))
    return out


def _overlap(a: Detection, b: Detection) -> float:
    """Fraction of the narrower door's bearing span that the other door covers."""

    def span(d: Detection) -> tuple[float, float]:
        return d.post_bearing[0], float(np.mod(d.post_bearing[1] - d.post_bearing[0], 2 * np.pi))

    (a0, wa), (b0, wb) = span(a), span(b)
    start = float(np.mod(b0 - a0, 2 * np.pi))  # b's start, counter-clockwise from a's
    if start > wa and start + wb < 2 * np.pi:  # b starts after a ends and ends before a
        return 0.0
    # b starts inside a, or b wraps over a's start
    inter = min(wa - start, wb) if start <= wa else min(start + wb - 2 * np.pi, wa)
    return inter / max(min(wa, wb), 1e-9)


def recognise(lines: LineStage, camera: OmniCamera, params: PatternParams) -> list[Detection]:
    """Detections of :func:`recognise_matches` (without the lines they used)."""
    return [m.detection for m in recognise_matches(lines, camera, params)]
