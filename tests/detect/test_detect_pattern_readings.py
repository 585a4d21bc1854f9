"""Posada §2.3 readings: the matching order (table order or double lines first) and the gates
the paper does not have, turned off by value."""

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.detect.lines import Line, LineStage
from doorbench.detect.patterns import (
    PATTERN_TABLE,
    PatternParams,
    matching_order,
    recognise_matches,
)

CAM = OmniCamera()


def _px(p: np.ndarray) -> tuple[float, float]:
    u, v = CAM.point_to_pixel(p)
    return float(u), float(v)


def _post(top: np.ndarray, double: bool) -> Line:
    return Line(_px(top), _px(np.array([top[0], top[1], 0.5])), "vertical", double)


def test_doubles_first_puts_every_pattern_with_a_double_line_first() -> None:
    # by hand from the design notes' table: d (S S / S), i (S S / -), j (S / S) have none
    assert "".join(s.name for s in matching_order(PATTERN_TABLE, "doubles_first")) == "abcefghdij"
    assert matching_order(PATTERN_TABLE, "reconstructed") == PATTERN_TABLE


def test_the_order_decides_which_door_a_shared_post_gets() -> None:
    """A single post, a double post and a single lintel between them (pattern d), and a
    second double post 0.9 m on (pattern e with the first double). A line is used once: in
    table order d takes the shared double post; with doubles first e does."""
    tops = [np.array([1.8, y, 2.05]) for y in (-0.9, 0.0, 0.9)]
    lines = [_post(tops[0], False), _post(tops[1], True), _post(tops[2], True)]
    lines.append(Line(_px(tops[0]), _px(tops[1]), "horizontal", False))
    stage = LineStage.of_lines(lines)
    table = recognise_matches(stage, CAM, PatternParams(order="reconstructed"))
    doubles = recognise_matches(stage, CAM, PatternParams(order="doubles_first"))
    assert [(m.detection.pattern, m.lines) for m in table] == [("d", (0, 1, 3))]
    assert [(m.detection.pattern, m.lines) for m in doubles] == [("e", (1, 2))]


def test_the_gates_not_in_the_paper_turn_off_by_value() -> None:
    """A 2.5 m wide frame of single lines (pattern d) is refused by the door-width gate and
    found without it; posts of 5 % of the radius by the post-length gate likewise."""
    tops = [np.array([1.8, y, 2.05]) for y in (-1.25, 1.25)]
    wide = [_post(t, False) for t in tops] + [Line(_px(tops[0]), _px(tops[1]), "horizontal")]
    assert recognise_matches(LineStage.of_lines(wide), CAM, PatternParams()) == []
    off = PatternParams(door_width_m=(0.0, float("inf")))
    assert [m.detection.pattern for m in recognise_matches(LineStage.of_lines(wide), CAM, off)] == [
        "d"
    ]
    tops = [np.array([1.8, y, 2.05]) for y in (-0.45, 0.45)]
    posts = []
    for t in tops:  # a post from its top down to 5 % of the radius
        u, v = _px(t)
        du, dv = u - CAM.cx, v - CAM.cy
        k = 0.05 * CAM.radius / float(np.hypot(du, dv))
        posts.append(Line((u, v), (u + k * du, v + k * dv), "vertical", False))
    short = [*posts, Line(_px(tops[0]), _px(tops[1]), "horizontal")]
    assert recognise_matches(LineStage.of_lines(short), CAM, PatternParams()) == []
    found = recognise_matches(LineStage.of_lines(short), CAM, PatternParams(min_post_length=0.0))
    assert [m.detection.pattern for m in found] == ["d"]
