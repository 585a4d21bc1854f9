"""Door-frame recognition (Posada §2.3) on line sets built from 3-D door geometry."""

import numpy as np
import pytest
from detect_scenes import Door

from doorbench.camera import OmniCamera
from doorbench.detect.lines import Line, LineStage
from doorbench.detect.patterns import (
    PATTERN_TABLE,
    PatternParams,
    PatternSpec,
    recognise_matches,
)
from doorbench.errors import DoorbenchError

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
