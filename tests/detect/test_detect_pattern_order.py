"""The matching order of Posada §2.3: the reconstructed table order against double lines first."""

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
