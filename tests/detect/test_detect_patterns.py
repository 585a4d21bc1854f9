"""Door-frame recognition (Posada §2.3) on line sets built from 3-D door geometry."""

import numpy as np
import pytest
from detect_scenes import Door

from doorbench.camera import OmniCamera
from doorbench.detect.lines import Line, LineStage
from doorbench.detect.patterns import (
    PATTERN_TABLE,
    DoorMatch,
    PatternParams,
    PatternSpec,
    matching_order,
    recognise_matches,
)
from doorbench.errors import DoorbenchError
from doorbench.records import Detection, Segment

CAM = OmniCamera()
ALL = PatternParams(patterns_enabled="abcdefghij")


def _px(p: np.ndarray) -> tuple[float, float]:
    u, v = CAM.point_to_pixel(p)
    return float(u), float(v)


def _post(top: np.ndarray, double: bool) -> Line:
    bottom = top.copy()
    bottom[2] = 0.5
    return Line(_px(top), _px(bottom), "vertical", double)


def door_lines(door: Door, post0: str, post1: str, lintel: str) -> list[Line]:
    """Lines a perfect extractor would give: '' absent, 'S' single, 'D' double."""
    c = door.corners()
    lines = []
    for kind, top in ((post0, c[1]), (post1, c[2])):
        if kind:
            lines.append(_post(top, kind == "D"))
    if lintel:
        lines.append(Line(_px(c[1]), _px(c[2]), "horizontal", lintel == "D"))
    return lines


def _stage(lines: list[Line]) -> LineStage:
    return LineStage.of_lines(lines)


def _parts(spec: PatternSpec) -> tuple[str, str, str]:
    posts = [*spec.posts, "", ""]
    return posts[0], posts[1], spec.lintel


@pytest.mark.parametrize("spec", PATTERN_TABLE, ids=[p.name for p in PATTERN_TABLE])
def test_each_pattern_is_recognised_with_the_true_post_bearings(spec: PatternSpec) -> None:
    door = Door(bearing_deg=40.0, distance_m=1.8)
    matches = recognise_matches(_stage(door_lines(door, *_parts(spec))), CAM, ALL)
    assert [m.detection.pattern for m in matches] == [spec.name]
    det = matches[0].detection
    truth = door.post_bearings()
    assert det.post_present == (True, len(spec.posts) == 2)
    assert det.has_lintel == bool(spec.lintel)
    for k in range(2):
        if det.post_present[k] or det.has_lintel:
            assert abs(np.rad2deg(det.post_bearing[k] - truth[k])) < 0.5
    assert det.post_double[0] == (spec.posts[0] == "D")
    assert det.lintel_double == (spec.lintel == "D")


def test_missing_post_on_the_other_side_is_post_one() -> None:
    door = Door(bearing_deg=-120.0, distance_m=2.2)
    (m,) = recognise_matches(_stage(door_lines(door, "", "D", "D")), CAM, ALL)
    assert m.detection.pattern == "f" and m.detection.post_present == (False, True)
    assert all(
        abs(np.rad2deg(b - t)) < 0.5
        for b, t in zip(m.detection.post_bearing, door.post_bearings(), strict=True)
    )


def test_priority_order_and_enabled_patterns() -> None:
    lines = door_lines(Door(10.0, 2.0), "D", "D", "D")
    (m,) = recognise_matches(_stage(lines), CAM, ALL)
    assert m.detection.pattern == "a" and m.lines == (0, 1, 2)
    singles = door_lines(Door(10.0, 2.0), "S", "S", "S")
    (m,) = recognise_matches(_stage(singles), CAM, ALL)
    assert m.detection.pattern == "d"
    # i and j are off by default (Posada §2.3): two single posts alone are no door
    assert recognise_matches(_stage(singles[:2]), CAM, PatternParams()) == []
    # a user's table in another order: j (one post + lintel) before d
    table = (PatternSpec("j", "S", "S"), PatternSpec("d", "SS", "S"))
    (m,) = recognise_matches(
        _stage(singles), CAM, PatternParams(patterns_enabled="dj", table=table)
    )
    assert m.detection.pattern == "j"


def test_a_line_is_never_used_by_two_doors() -> None:
    """Two doors side by side share a post: one gets the post, the other falls back."""
    x = 1.8
    tops = [np.array([x, y, 2.05]) for y in (-0.9, 0.0, 0.9)]
    lines = [_post(t, False) for t in tops]
    lines += [
        Line(_px(tops[0]), _px(tops[1]), "horizontal"),
        Line(_px(tops[1]), _px(tops[2]), "horizontal"),
    ]
    matches = recognise_matches(_stage(lines), CAM, ALL)
    assert sorted(m.detection.pattern for m in matches) == ["d", "j"]
    used = [i for m in matches for i in m.lines]
    assert len(used) == len(set(used)) == 5
    assert len(recognise_matches(_stage(lines), CAM, PatternParams())) == 1


def test_geometry_must_be_consistent() -> None:
    door = Door(30.0, 2.0)
    lines = door_lines(door, "S", "S", "")
    # a lintel whose ends are far from the posts' tops does not close the frame
    c = door.corners()
    low = [p + np.array([0.0, 0.0, -0.6]) for p in (c[1], c[2])]
    stray = Line(_px(low[0]), _px(low[1]), "horizontal")
    assert [m.detection.pattern for m in recognise_matches(_stage([*lines, stray]), CAM, ALL)] == [
        "i"
    ]
    # posts 3 m apart are no door
    wide = door_lines(Door(30.0, 2.0, width_m=3.0), "S", "S", "S")
    assert recognise_matches(_stage(wide), CAM, ALL) == []


def test_bad_pattern_tables_are_refused() -> None:
    with pytest.raises(DoorbenchError, match="unknown pattern"):
        PatternParams(patterns_enabled="abz")
    with pytest.raises(DoorbenchError, match="posts must be"):
        PatternSpec("x", "DX", "")
    with pytest.raises(DoorbenchError, match="two parts"):
        PatternSpec("x", "D", "")


def test_overlapping_doors_are_reported_once() -> None:
    """Two overlapping lintel fragments, each closing on one post, are one door, not two."""
    door = Door(bearing_deg=20.0, distance_m=1.8, width_m=1.4)
    c = door.corners()
    at = [c[1] + t * (c[2] - c[1]) for t in (0.3, 0.7)]
    lines = [
        _post(c[1], False),
        _post(c[2], False),
        Line(_px(c[1]), _px(at[1]), "horizontal", True),  # 0 .. 70 %
        Line(_px(at[0]), _px(c[2]), "horizontal", True),  # 30 .. 100 %
    ]
    both = recognise_matches(_stage(lines), CAM, PatternParams(max_overlap=1.0))
    assert [m.detection.pattern for m in both] == ["h", "h"]
    (one,) = recognise_matches(_stage(lines), CAM, PatternParams())
    assert one.detection.pattern == "h"


def _shorten(line: Line, px: float) -> Line:
    """The post with its top moved ``px`` down its own line (a post that stops short)."""
    top, bottom = np.array(line.p0), np.array(line.p1)
    u = (bottom - top) / np.linalg.norm(bottom - top)
    return Line(_px_tuple(top + px * u), line.p1, line.kind, line.double)


def _px_tuple(p: np.ndarray) -> tuple[float, float]:
    return float(p[0]), float(p[1])


def test_width_is_measured_at_the_lintel_when_posts_stop_short() -> None:
    """Posts whose tops stop short of the corners (within the tolerance) see the door at the
    lintel's height through the lintel's ends: a 0.9 m door measures 0.9 m, not wider."""
    door = Door(bearing_deg=-35.0, distance_m=1.6, width_m=0.9)
    post0, post1, lintel = door_lines(door, "S", "S", "S")
    short = 0.04 * CAM.radius  # within corner_gap
    lines = [_shorten(post0, short), _shorten(post1, short), lintel]
    tight = PatternParams(door_width_m=(0.85, 0.95))
    assert [m.detection.pattern for m in recognise_matches(_stage(lines), CAM, tight)] == ["d"]
    # cut at door height from the shortened tops, the same posts would be wider than 0.95 m
    tops = [_at_door_height(ln.p0, tight.door_height_m) for ln in lines[:2]]
    assert np.hypot(*(tops[0] - tops[1])) > 0.95


def _at_door_height(px: tuple[float, float], height_m: float) -> np.ndarray:
    """Floor-plane position of the point at ``height_m`` seen at pixel ``px``."""
    ray = CAM.pixel_to_ray(np.array(px))
    return ray[:2] * (height_m - CAM.mount_height_m) / ray[2]


def test_a_post_may_stop_short_of_the_corner_by_corner_gap_only() -> None:
    door = Door(bearing_deg=60.0, distance_m=2.0)
    post0, post1, lintel = door_lines(door, "S", "S", "S")
    lines = [_shorten(post0, 0.08 * CAM.radius), post1, lintel]
    assert [m.detection.pattern for m in recognise_matches(_stage(lines), CAM, ALL)] != ["d"]
    loose = PatternParams(patterns_enabled="abcdefghij", corner_gap=0.10)
    assert [m.detection.pattern for m in recognise_matches(_stage(lines), CAM, loose)] == ["d"]
    # but across the post's line the tolerance stays corner_distance: a post shifted
    # sideways by 0.08 of the radius does not close the corner even with the loose gap
    top, bottom = np.array(post0.p0), np.array(post0.p1)
    u = (bottom - top) / np.linalg.norm(bottom - top)
    side = 0.08 * CAM.radius * np.array([-u[1], u[0]])
    shifted = Line(_px_tuple(top + side), _px_tuple(bottom + side), "vertical")
    found = recognise_matches(_stage([shifted, post1, lintel]), CAM, loose)
    assert "d" not in [m.detection.pattern for m in found]


@pytest.mark.parametrize("scale", [1.0 + 1e-9, 1.0 - 1e-9])
def test_a_post_is_at_least_min_post_length_long(scale: float) -> None:
    door = Door(bearing_deg=25.0, distance_m=1.8)
    post0, post1, lintel = door_lines(door, "S", "S", "S")
    length = scale * ALL.min_post_length * CAM.radius
    top = np.array(post0.p0)
    down = np.array(post0.p1) - top
    post = Line(post0.p0, _px_tuple(top + length * down / np.linalg.norm(down)), "vertical")
    (m,) = recognise_matches(_stage([post, post1, lintel]), CAM, ALL)
    if scale > 1:  # long enough: both posts and the lintel
        assert m.detection.pattern == "d" and m.lines == (0, 1, 2)
    else:  # too short to be a post: one post and the lintel
        assert m.detection.pattern == "j" and m.lines == (1, 2)


def _recognise_reference(stage: LineStage, params: PatternParams) -> list[DoorMatch]:
    """Plain-Python recognition (module docstring): every combination of each enabled
    pattern, ranked as ``sorted`` ranks (residual, lintel, post 0, post 1) (-1 absent),
    accepted greedily with free lines and no overlap. The points are lifted as
    :func:`recognise_matches` lifts them (the camera model's numpy, not the kernel)."""
    ends, vertical, double = stage.door_lines, stage.door_vertical, stage.door_double
    n, r = len(ends), CAM.radius
    cd, cg = params.corner_distance * r, params.corner_gap * r
    lo, hi = params.door_width_m
    rise = params.door_height_m - CAM.mount_height_m
    mid = 0.5 * (ends[:, :2] + ends[:, 2:])
    ray = CAM.pixel_to_ray(np.concatenate([ends.reshape(-1, 2), mid]))
    bearing = np.arctan2(ray[:, 1], ray[:, 0])
    sin_e = np.sin(np.arcsin(np.clip(ray[:, 2], -1.0, 1.0)))
    tan_e = np.tan(np.arcsin(np.clip(ray[:, 2], -1.0, 1.0)))
    cos_b, sin_b = np.cos(bearing), np.sin(bearing)
    length = [float(np.hypot(e[2] - e[0], e[3] - e[1])) for e in ends]
    posts = [i for i in range(n) if vertical[i] and length[i] >= params.min_post_length * r]
    lintels = [i for i in range(n) if not vertical[i]]
    ordered = matching_order(params.table, params.order)
    specs = [s for s in ordered if s.name in params.patterns_enabled]
    if not posts or not specs:
        return []

    def fits(kind: str, i: int) -> bool:
        return bool(double[i]) or kind == "S"

    def plane(q: int, at: int) -> tuple[float, float]:
        """Door-height point seen at point q's elevation along point ``at``'s bearing."""
        d = rise / tan_e[q] if sin_e[q] * rise > 0 else np.nan
        return d * cos_b[at], d * sin_b[at]

    def wide(a: tuple[float, float], b: tuple[float, float]) -> bool:
        return bool(lo <= np.hypot(a[0] - b[0], a[1] - b[1]) <= hi)

    def err(v: int, h: int, e: int) -> float:
        top = ends[v, :2]
        d = ends[v, 2:] - top
        norm = max(np.hypot(d[0], d[1]), 1e-12)
        ux, uy = d[0] / norm, d[1] / norm
        rx, ry = ends[h, 2 * e] - top[0], ends[h, 2 * e + 1] - top[1]
        along, across = rx * ux + ry * uy, abs(rx * uy - ry * ux)
        return float(np.maximum(np.maximum(across, max(along, 0.0)) / cd, max(-along, 0.0) / cg))

    frames, corners, pairs = [], [], []
    for h in lintels:
        for a in posts:
            for b in posts:
                closes = a != b and err(a, h, 0) <= 1 and err(b, h, 1) <= 1
                if closes and wide(plane(2 * h, 2 * n + a), plane(2 * h + 1, 2 * n + b)):
                    frames.append((0.5 * (err(a, h, 0) + err(b, h, 1)), h, a, b))
        for e in (1, 0):
            for a in posts:
                if err(a, h, e) <= 1 and wide(plane(2 * h + e, 2 * n + a),
                                              plane(2 * h + 1 - e, 2 * h + 1 - e)):  # fmt: skip
                    corners.append((err(a, h, e), h, a if e == 0 else -1, a if e == 1 else -1))
    alone = min(({"D": 1, "S": 0}[c] for s in specs if not s.lintel for c in s.posts), default=-1)
    top_r = {i: np.hypot(ends[i, 0] - CAM.cx, ends[i, 1] - CAM.cy) / r for i in posts}
    band = [
        i for i in posts
        if params.post_top_radius[0] <= top_r[i] <= params.post_top_radius[1]
        and (alone == 0 or (alone == 1 and double[i]))
    ]  # fmt: skip
    b = bearing[2 * n + np.array(band, dtype=int)]
    span = np.angle(np.exp(1j * np.subtract.outer(b, b)))
    for i, a in enumerate(band):
        for k, c in enumerate(band):
            if span[k, i] > 0 and wide(plane(2 * a, 2 * n + a), plane(2 * c, 2 * n + c)):
                pairs.append((span[k, i] / np.pi, -1, a, c))

    def overlap(a0: float, a1: float, b0: float, b1: float) -> float:
        wa, wb, start = (float(np.mod(x, 2 * np.pi)) for x in (a1 - a0, b1 - b0, b0 - a0))
        if start > wa and start + wb < 2 * np.pi:
            return 0.0
        inter = min(wa - start, wb) if start <= wa else min(start + wb - 2 * np.pi, wa)
        return inter / max(min(wa, wb), 1e-9)

    used: set[int] = set()
    out: list[DoorMatch] = []
    for spec in specs:
        combos = (
            frames if spec.lintel and len(spec.posts) == 2 else corners if spec.lintel else pairs
        )
        for res, h, a, b in sorted(combos):
            lines = [x for x in (a, b, h) if x >= 0]
            if used & set(lines) or (h >= 0 and not fits(spec.lintel, h)):
                continue
            if len(spec.posts) == 1 and not fits(spec.posts[0], max(a, b)):
                continue
            s0, s1 = spec.posts[0], spec.posts[-1]
            if len(spec.posts) == 2 and not (
                (fits(s0, a) and fits(s1, b)) or (fits(s1, a) and fits(s0, b))
            ):
                continue
            b0 = bearing[2 * n + a] if a >= 0 else bearing[2 * h]
            b1 = bearing[2 * n + b] if b >= 0 else bearing[2 * h + 1]
            if any(overlap(b0, b1, *m.detection.post_bearing) > params.max_overlap for m in out):
                continue
            seg = [Segment(*ends[x].tolist()) if x >= 0 else Segment() for x in (a, b, h)]
            det = Detection(
                pattern=spec.name,
                post_present=(a >= 0, b >= 0),
                post_bearing=(float(b0), float(b1)),
                post_segment=(seg[0], seg[1]),
                post_double=(a >= 0 and bool(double[a]), b >= 0 and bool(double[b])),
                has_lintel=h >= 0,
                lintel_segment=seg[2],
                lintel_double=h >= 0 and bool(double[h]),
                score=1.0 - 0.5 * min(float(res), 1.0),
            )
            out.append(DoorMatch(det, tuple(sorted(lines))))
            used |= set(lines)
    return out


def _cluttered(seed: int) -> list[Line]:
    """The lines of a few doors (random parts, single or double, posts shortened or
    shifted a little) and stray lines, in random order."""
    rng = np.random.default_rng(seed)
    lines: list[Line] = []
    for _ in range(int(rng.integers(2, 5))):
        door = Door(float(rng.uniform(-180, 180)), float(rng.uniform(1.2, 3.0)),
                    width_m=float(rng.uniform(0.6, 1.6)))  # fmt: skip
        parts = [str(rng.choice(["", "S", "D"])) for _ in range(3)]
        for ln in door_lines(door, *parts):
            jitter = rng.normal(0.0, 1.5, 4)
            if ln.kind == "vertical" and rng.random() < 0.3:
                ln = _shorten(ln, float(rng.uniform(0, 0.08)) * CAM.radius)
            p = np.array([*ln.p0, *ln.p1]) + jitter
            lines.append(Line((p[0], p[1]), (p[2], p[3]), ln.kind, ln.double))
    for _ in range(int(rng.integers(2, 8))):
        p = rng.uniform(40, 350, 4)
        lines.append(Line((p[0], p[1]), (p[2], p[3]), str(rng.choice(["vertical", "horizontal"])),
                          bool(rng.random() < 0.3)))  # type: ignore[arg-type]  # fmt: skip
    return [lines[i] for i in rng.permutation(len(lines))]


@pytest.mark.parametrize("seed", range(40))
def test_recognition_equals_the_plain_python_reference(seed: int) -> None:
    stage = _stage(_cluttered(seed))
    for params in (
        PatternParams(),
        ALL,
        PatternParams(patterns_enabled="abcdefghij", corner_gap=0.12, max_overlap=1.0),
        PatternParams(patterns_enabled="ejid", door_width_m=(0.3, 3.0), corner_distance=0.08),
    ):
        assert recognise_matches(stage, CAM, params) == _recognise_reference(stage, params)
