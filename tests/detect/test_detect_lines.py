"""Line processing (Posada §2.2) on contours drawn from geometry the tests build."""

import cv2
import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.detect.extractors import split_segments
from doorbench.detect.lines import (
    Line,
    LineParams,
    LineSet,
    LineStage,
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
