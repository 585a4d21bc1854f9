"""Line processing (Posada §2.2) on contours drawn from geometry the tests build."""

import math

import cv2
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from doorbench.camera import OmniCamera
from doorbench.detect.extractors import split_segments
from doorbench.detect.lines import (
    Line,
    LineParams,
    LineSet,
    LineStage,
    classify,
    line_stage,
    merge_verticals,
    pair_doubles,
)
from doorbench.detect.linking import Contours, link_contours

CAM = OmniCamera()
P = LineParams()


def _polar(r: float, deg: float) -> tuple[int, int]:
    t = np.deg2rad(deg)
    return round(CAM.cx + r * np.cos(t)), round(CAM.cy + r * np.sin(t))


def _canvas() -> np.ndarray:
    return np.zeros((CAM.height, CAM.width), np.uint8)


def _stage(img: np.ndarray, params: LineParams = P):
    return line_stage(link_contours(img), CAM, params)


def test_radial_line_is_vertical_and_keeps_its_bearing() -> None:
    img = _canvas()
    cv2.line(img, _polar(45, 37), _polar(170, 37), 1, 1)
    stage = _stage(img)
    assert len(stage.vertical) >= 1 and len(stage.horizontal) == 0
    (post,) = [ln for ln in stage.doubles if ln.kind == "vertical"]
    assert post.length == pytest.approx(125, abs=2)
    truth = CAM.bearing(np.array(_polar(100, 37), float))
    mid = np.array([(post.p0[0] + post.p1[0]) / 2, (post.p0[1] + post.p1[1]) / 2])
    assert abs(np.rad2deg(CAM.bearing(mid) - truth)) < 1.0
    # the top end is the one nearer the centre (the centre sees up)
    assert np.hypot(post.p0[0] - CAM.cx, post.p0[1] - CAM.cy) < 50


def test_arc_around_the_centre_is_horizontal_and_selected_in_the_band() -> None:
    img = _canvas()
    r = 0.22 * CAM.radius
    cv2.ellipse(img, (round(CAM.cx), round(CAM.cy)), (round(r), round(r)), 0, 100, 125, 1, 1)
    stage = _stage(img)
    assert len(stage.horizontal) >= 1 and len(stage.vertical) == 0
    assert len(stage.selected) >= 1
    # the same arc nearer the centre than 17 % of the radius is not a lintel
    near = _canvas()
    r = 0.13 * CAM.radius
    cv2.ellipse(near, (round(CAM.cx), round(CAM.cy)), (round(r), round(r)), 0, 100, 150, 1, 1)
    assert len(_stage(near).selected) == 0


def test_lintel_band_as_elevation_matches_the_radius_band_on_the_default_rig() -> None:
    rng = np.random.default_rng(3)
    seg = []
    for _ in range(200):
        r, a, length = rng.uniform(20, 80), rng.uniform(0, 360), rng.uniform(10, 30)
        t = np.deg2rad(a)
        mid = np.array([CAM.cx + r * np.cos(t), CAM.cy + r * np.sin(t)])
        d = np.array([-np.sin(t), np.cos(t)]) * length / 2
        seg.append([*(mid - d), *(mid + d)])
    contours = Contours(np.array(seg).reshape(-1, 2), np.arange(0, 2 * len(seg) + 1, 2))
    by_r = line_stage(contours, CAM, P).selected
    by_e = line_stage(contours, CAM, LineParams(lintel_band="elevation")).selected
    # identical up to the 0.01 deg rounding of the default elevations
    assert len(set(by_r) ^ set(by_e)) <= 2 and len(by_r) > 20


def test_polyline_is_split_at_its_corners() -> None:
    corners = np.array([[20, 20], [120, 40], [150, 140], [60, 170]], float)
    pts = []
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        n = int(np.ceil(np.abs(b - a).max()))
        t = np.arange(n)[:, None] / n
        pts.append(np.rint(a + t * (b - a)))
    pts.append(corners[-1:])
    chain = np.concatenate(pts)
    seg = split_segments(Contours.from_list([chain]), 2.0)
    assert len(seg) == 3
    ends = np.concatenate([seg[:, :2], seg[-1:, 2:]])
    assert np.abs(ends - corners).max() <= 1.0


def test_split_stops_only_when_every_pixel_is_within_tolerance() -> None:
    t = np.linspace(0, np.pi, 200)
    arc = np.stack([100 + 60 * np.cos(t), 100 + 60 * np.sin(t)], axis=1)
    seg = split_segments(Contours.from_list([arc]), 2.0)
    for u0, v0, u1, v1 in seg:
        a, b = np.array([u0, v0]), np.array([u1, v1])
        i0 = int(np.argmin(np.linalg.norm(arc - a, axis=1)))
        i1 = int(np.argmin(np.linalg.norm(arc - b, axis=1)))
        p = arc[i0 : i1 + 1]
        e = b - a
        d = np.abs(e[0] * (p[:, 1] - a[1]) - e[1] * (p[:, 0] - a[0])) / np.linalg.norm(e)
        assert d.max() < 2.0
    # fewer segments than a 1 px tolerance gives
    assert len(seg) < len(split_segments(Contours.from_list([arc]), 1.0))


def test_two_parallel_edges_become_one_double_line_at_their_centre() -> None:
    img = _canvas()
    for deg in (60.0, 62.5):  # about 4-7 px apart along the line
        cv2.line(img, _polar(80, deg), _polar(165, deg), 1, 1)
    stage = _stage(img)
    verts = [ln for ln in stage.doubles if ln.kind == "vertical"]
    assert len(verts) == 1 and verts[0].double
    mid = np.array([(verts[0].p0[0] + verts[0].p1[0]) / 2, (verts[0].p0[1] + verts[0].p1[1]) / 2])
    centre = np.array(_polar(122.5, 61.25), float)
    assert np.linalg.norm(mid - centre) < 2.0
    # far apart they stay two single lines
    far = _canvas()
    for deg in (60.0, 75.0):
        cv2.line(far, _polar(80, deg), _polar(165, deg), 1, 1)
    verts = [ln for ln in _stage(far).doubles if ln.kind == "vertical"]
    assert len(verts) == 2 and not any(ln.double for ln in verts)


def test_lines_of_very_different_length_are_not_a_double() -> None:
    a = Line((100.0, 100.0), (100.0, 200.0), "vertical", members=(0,))
    b = Line((105.0, 100.0), (105.0, 200.0), "vertical", members=(1,))
    c = Line((105.0, 100.0), (105.0, 130.0), "vertical", members=(1,))
    assert pair_doubles(LineSet.of([a, b]), P).double.tolist() == [True]
    assert pair_doubles(LineSet.of([a, c]), P).double.tolist() == [False, False]


def test_collinear_verticals_with_a_small_gap_are_merged() -> None:
    img = _canvas()
    cv2.line(img, _polar(40, 200), _polar(100, 200), 1, 1)
    cv2.line(img, _polar(108, 200), _polar(175, 200), 1, 1)  # 8 px gap
    cv2.line(img, _polar(40, 120), _polar(60, 120), 1, 1)
    cv2.line(img, _polar(140, 120), _polar(160, 120), 1, 1)  # 80 px gap: not merged
    stage = _stage(img)
    lengths = sorted(round(ln.length) for ln in stage.merged)
    assert len(stage.merged) == 3
    assert lengths[-1] == pytest.approx(135, abs=2)


def test_verticals_on_opposite_sides_of_the_centre_are_not_merged() -> None:
    """Radial lines at bearings 180 deg apart are collinear through the centre, not one post."""
    img = _canvas()
    cv2.line(img, _polar(40, 30), _polar(150, 30), 1, 1)
    cv2.line(img, _polar(40, 210), _polar(150, 210), 1, 1)
    assert len(_stage(img).merged) == 2


def test_lintel_band_is_measured_on_the_lintel_not_inside_its_arc() -> None:
    """A broadside lintel of a door 1.05 m away: all its points lie at >= 17 % of the radius
    (Posada §2.2's band), its chord's midpoint inside the arc below 17 %; it is selected."""
    rise = 2.05
    xs = np.linspace(-0.45, 0.45, 41)
    arc = CAM.point_to_pixel(np.stack([np.full_like(xs, 1.05), xs, np.full_like(xs, rise)], 1))
    r_arc = np.hypot(arc[:, 0] - CAM.cx, arc[:, 1] - CAM.cy) / CAM.radius
    chord = np.array([[*arc[0], *arc[-1]]])
    mid = 0.5 * (chord[0, :2] + chord[0, 2:])
    r_mid = np.hypot(mid[0] - CAM.cx, mid[1] - CAM.cy) / CAM.radius
    assert r_arc.min() >= 0.17 > r_mid  # the premise: the midpoint is off the lintel
    contours = Contours(chord.reshape(-1, 2), np.array([0, 2]))
    for params in (P, LineParams(lintel_band="elevation")):
        assert list(line_stage(contours, CAM, params).selected) == [0]
    # the same door 0.8 m away is nearer than the band: not selected
    arc = CAM.point_to_pixel(np.stack([np.full_like(xs, 0.8), xs, np.full_like(xs, rise)], 1))
    near = Contours(np.array([arc[0], arc[-1]]), np.array([0, 2]))
    assert len(line_stage(near, CAM, P).selected) == 0


def test_a_double_line_spans_both_of_its_edges() -> None:
    """A double post whose inner edge stops short at the top keeps the outer edge's top:
    the centre line lies half-way between the edges and spans them both."""
    a = Line((100.0, 100.0), (100.0, 200.0), "vertical", members=(0,))
    b = Line((106.0, 130.0), (106.0, 200.0), "vertical", members=(1,))  # 30 px short on top
    (d,) = pair_doubles(LineSet.of([a, b]), P).lines()
    assert d.double and d.members == (0, 1)
    assert d.p0 == pytest.approx((103.0, 100.0)) and d.p1 == pytest.approx((103.0, 200.0))


def test_a_short_top_piece_of_a_post_is_merged_though_its_direction_is_coarse() -> None:
    """A post's top often breaks off at the lintel's corner as a 6 px piece whose pixel end
    points make it point 9.5 deg off the post while both lie within 1 px of the post's line:
    it is collinear (a 6 px segment cannot resolve 3 deg). A piece turning off the post
    into a lintel leaves the post's line by 3 px and stays apart."""
    cx, cy = CAM.cx, CAM.cy
    post = [cx + 52, cy, cx + 120, cy]  # a radial post along +u, top end first
    piece = [cx + 44, cy + 1, cx + 50, cy]  # 2 px above the post's top, 9.5 deg off it
    merged = merge_verticals(np.array([post, piece]), np.arange(2), CAM, P).lines()
    assert len(merged) == 1 and merged[0].members == (0, 1)
    assert merged[0].p0 == (cx + 44, cy + 1) and merged[0].p1 == (cx + 120, cy)
    turning = [cx + 46.8, cy + 3, cx + 51, cy + 0.6]  # 30 deg off: 3 px off the post's line
    assert len(merge_verticals(np.array([post, turning]), np.arange(2), CAM, P)) == 2


@pytest.mark.parametrize(
    "cam",
    [CAM, OmniCamera(yaw=0.7, centre_up=False), OmniCamera(xi=0.8, fx=80.0, fy=71.0, yaw=-2.1)],
)
def test_lintels_run_counter_clockwise_in_bearing_on_any_rig(cam: OmniCamera) -> None:
    """Chords about the centre in the lintel band, drawn either way round, come out running
    counter-clockwise in bearing as the camera gives it."""
    rng = np.random.default_rng(7)
    seg = []
    for _ in range(40):
        t, dt = rng.uniform(0, 2 * np.pi), rng.choice([-1, 1]) * 0.45
        r = 0.22 * cam.radius
        seg.append([cam.cx + r * np.cos(t), cam.cy + r * np.sin(t)])
        seg.append([cam.cx + r * np.cos(t + dt), cam.cy + r * np.sin(t + dt)])
    contours = Contours(np.array(seg), np.arange(0, len(seg) + 1, 2))
    stage = line_stage(contours, cam, P)
    lintels = [ln for ln in stage.doubles if ln.kind == "horizontal"]
    assert len(stage.selected) == 40 and len(lintels) >= 20
    for ln in lintels:
        b0, b1 = cam.bearing(np.array([ln.p0, ln.p1]))
        assert 0 < np.angle(np.exp(1j * (b1 - b0))) < np.pi


def test_line_sets_give_back_the_lines_they_hold() -> None:
    lines = [
        Line((1.0, 2.0), (3.0, 4.0), "vertical", False, (0, 4)),
        Line((5.0, 6.0), (7.5, 8.0), "horizontal", True, (2,)),
        Line((0.0, 0.0), (1.0, 1.0), "vertical", True, ()),
    ]
    assert LineSet.of(lines).lines() == lines
    stage = LineStage.of_lines(lines)
    assert stage.doubles == lines and stage.merged == []
    assert stage.door_lines.tolist() == [[*ln.p0, *ln.p1] for ln in lines]
    assert stage.door_vertical.tolist() == [True, False, True]
    assert stage.door_double.tolist() == [False, True, True]


# ---- plain-Python references of the line kernels ---------------------------------------------


def _classify_reference(seg: np.ndarray, params: LineParams):  # type: ignore[no-untyped-def]
    angle, length, vertical, horizontal = [], [], [], []
    for i, (u0, v0, u1, v1) in enumerate(seg.tolist()):
        dx, dy = u1 - u0, v1 - v0
        mx, my = 0.5 * (u0 + u1) - CAM.cx, 0.5 * (v0 + v1) - CAM.cy
        n = float(np.hypot(dx, dy))
        norm = n * float(np.hypot(mx, my))
        a = math.degrees(math.acos(min(abs(dx * mx + dy * my) / norm, 1.0) if norm > 0 else 1.0))
        angle.append(a)
        length.append(n)
        if n >= params.min_length and a <= params.vertical_max_deg:
            vertical.append(i)
        if n >= params.min_length and a >= params.horizontal_min_deg:
            horizontal.append(i)
    return angle, length, vertical, horizontal


def _axis(s: list[float]) -> tuple[float, float, float]:
    dx, dy = s[2] - s[0], s[3] - s[1]
    n = float(np.hypot(dx, dy))
    return (0.0, 0.0, 0.0) if n < 1e-12 else (dx / n, dy / n, n)


def _frame(s: list[float], x: float, y: float) -> tuple[float, float]:
    """(along, across) of point (x, y) in segment s's frame (origin its p0)."""
    ux, uy, _ = _axis(s)
    rx, ry = x - s[0], y - s[1]
    return rx * ux + ry * uy, abs(-rx * uy + ry * ux)


def _merge_reference(seg: np.ndarray, vertical: list[int], params: LineParams) -> list[Line]:
    """Orient each vertical top first; join collinear ones (scipy's connected components);
    a group spans from its end point nearest the centre to the farthest (centre up)."""
    r = lambda x, y: float(np.hypot(x - CAM.cx, y - CAM.cy))  # noqa: E731
    vert = []
    for i in vertical:
        u0, v0, u1, v1 = seg[i].tolist()
        vert.append([u1, v1, u0, v0] if r(u1, v1) < r(u0, v0) else [u0, v0, u1, v1])

    def collinear(a: list[float], b: list[float]) -> bool:
        (ua, va, la), (ub, vb, lb) = _axis(a), _axis(b)
        shorter = min((la, a), (lb, b), key=lambda t: t[0])[0]
        tol = max(
            math.radians(params.merge_angle_deg),
            math.atan2(params.merge_offset, max(shorter, 1e-12)),
        )
        if abs(ua * ub + va * vb) < math.cos(min(tol, 0.5 * math.pi)):
            return False
        offset = min(max(_frame(a, b[0], b[1])[1], _frame(a, b[2], b[3])[1]),
                     max(_frame(b, a[0], a[1])[1], _frame(b, a[2], a[3])[1]))  # fmt: skip

        def gap(p: list[float], q: list[float], lp: float) -> float:
            s0, s1 = _frame(p, q[0], q[1])[0], _frame(p, q[2], q[3])[0]
            return max(min(s0, s1) - lp, -max(s0, s1))

        return offset <= params.merge_offset and max(gap(a, b, la), gap(b, a, lb)) <= (
            params.merge_gap_ratio * (la + lb)
        )

    n = len(vert)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n) if collinear(vert[i], vert[j])]
    graph = coo_matrix(
        (np.ones(len(pairs)), ([i for i, _ in pairs], [j for _, j in pairs])), (n, n)
    )
    labels = connected_components(graph, directed=False)[1] if n else np.zeros(0, int)
    groups = sorted(([k for k in range(n) if labels[k] == g] for g in set(labels)), key=min)
    out = []
    for g in groups:
        if len(g) == 1:
            e = vert[g[0]]
        else:
            pts = [(vert[k][c], vert[k][c + 1]) for k in g for c in (0, 2)]
            near = min(pts, key=lambda p: r(*p))  # the first of equals, as min gives
            far = max(pts, key=lambda p: r(*p))
            e = [*near, *far]
        out.append(
            Line((e[0], e[1]), (e[2], e[3]), "vertical", False, tuple(vertical[k] for k in g))
        )
    return out


def _pair_reference(lines: list[Line], params: LineParams) -> list[Line]:
    """Per kind (verticals first): parallel pairs, nearest first (ties by index), each line
    in one pair at most, become their centre line; then pairs and unpaired lines are ordered
    by their first member (stably)."""
    lo, hi = params.double_distance
    out: list[Line] = []
    for kind in ("vertical", "horizontal"):
        idx = [k for k, ln in enumerate(lines) if ln.kind == kind]
        seg = [[*lines[k].p0, *lines[k].p1] for k in idx]
        cands = []
        for i in range(len(idx)):
            for j in range(i + 1, len(idx)):
                a, b = seg[i], seg[j]
                (ua, va, la), (ub, vb, lb) = _axis(a), _axis(b)
                if abs(ua * ub + va * vb) < math.cos(math.radians(params.double_angle_deg)):
                    continue
                if min(la, lb) < params.double_length_ratio * max(la, lb):
                    continue
                mid = lambda s: (0.5 * (s[0] + s[2]), 0.5 * (s[1] + s[3]))  # noqa: E731
                d = (0.0 + 0.5 * _frame(a, *mid(b))[1]) + 0.5 * _frame(b, *mid(a))[1]
                if not lo <= d <= hi:
                    continue

                def shared(p: list[float], q: list[float], lp: float) -> float:
                    s0, s1 = _frame(p, q[0], q[1])[0], _frame(p, q[2], q[3])[0]
                    return min(max(s0, s1), lp) - max(min(s0, s1), 0.0)

                if min(shared(a, b, la), shared(b, a, lb)) >= params.double_overlap * min(la, lb):
                    cands.append((d, i, j))
        used: set[int] = set()
        entries = []  # (first member, line)
        for _, i, j in sorted(cands):
            if used & {i, j}:
                continue
            used |= {i, j}
            a, b = seg[i], seg[j]
            x0, y0 = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])
            dx, dy = 0.5 * (a[2] + b[2]) - x0, 0.5 * (a[3] + b[3]) - y0
            nq = max(math.hypot(dx, dy), 1e-12)
            ux, uy = dx / nq, dy / nq
            s = [(p[0] - x0) * ux + (p[1] - y0) * uy for p in (a[:2], a[2:], b[:2], b[2:])]
            members = tuple(sorted(lines[idx[i]].members + lines[idx[j]].members))
            ln = Line((x0 + min(s) * ux, y0 + min(s) * uy), (x0 + max(s) * ux, y0 + max(s) * uy),
                      kind, True, members)  # type: ignore[arg-type]  # fmt: skip
            entries.append((members[0] if members else -1, ln))
        for i, k in enumerate(idx):
            if i not in used:
                entries.append((lines[k].members[0] if lines[k].members else -1, lines[k]))
        out += [ln for _, ln in sorted(entries, key=lambda e: e[0])]
    return out


def _segments(seed: int) -> np.ndarray:
    """Radial and tangential pieces about the centre: broken posts, parallel pairs, lintels."""
    rng = np.random.default_rng(seed)
    seg = []
    for _ in range(25):
        t, r0 = rng.uniform(0, 2 * np.pi), rng.uniform(30, 120)
        for piece in range(int(rng.integers(1, 4))):  # a post in pieces, with a twin beside it
            a, b = r0 + 25 * piece + rng.uniform(0, 6), r0 + 25 * piece + rng.uniform(14, 24)
            for dt in (0.0, rng.choice([0.0, 0.03, 0.05])):
                d = np.array([np.cos(t + dt), np.sin(t + dt)])
                seg.append(
                    [CAM.cx + a * d[0], CAM.cy + a * d[1], CAM.cx + b * d[0], CAM.cy + b * d[1]]
                )
        rr = rng.uniform(0.15, 0.3) * CAM.radius  # a lintel chord, sometimes doubled
        for dr in (0.0, rng.choice([0.0, 5.0])):
            u = t + rng.uniform(0.1, 0.5)
            ends = [CAM.cx + (rr + dr) * np.cos(t), CAM.cy + (rr + dr) * np.sin(t)]
            seg.append([*ends, CAM.cx + (rr + dr) * np.cos(u), CAM.cy + (rr + dr) * np.sin(u)])
    return np.array(seg) + rng.normal(0, 0.4, (len(seg), 4))


@pytest.mark.parametrize("seed", range(12))
def test_line_kernels_equal_plain_python_references(seed: int) -> None:
    seg = _segments(seed)
    for params in (P, LineParams(merge_angle_deg=6.0, merge_gap_ratio=1.0, double_angle_deg=4.0)):
        angle, length, vertical, horizontal = classify(seg, CAM, params)
        want = _classify_reference(seg, params)
        assert (angle.tolist(), length.tolist(), vertical.tolist(), horizontal.tolist()) == want
        merged = merge_verticals(seg, vertical, CAM, params).lines()
        assert merged == _merge_reference(seg, vertical.tolist(), params)
        assert any(len(ln.members) > 1 for ln in merged)
        candidates = merged + [
            Line(tuple(seg[i, :2]), tuple(seg[i, 2:]), "horizontal", False, (int(i),))  # type: ignore[arg-type]
            for i in horizontal
        ]
        paired = pair_doubles(LineSet.of(candidates), params).lines()
        assert paired == _pair_reference(candidates, params)
        assert any(ln.double for ln in paired)
