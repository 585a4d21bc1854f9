"""Labels a person writes, against the simulator's own labels as the reference.

Each simulated door label is stripped to what a person marks on the image (the end points of
the posts and of the lintel they can see, and whether each is a double line), completed by
``doorbench.label_rules`` through the JSON Lines reader, and every derived field is compared
with the simulator's: post bearings and order, visibility, the expected pattern a-j, and,
where both posts' feet are in view, the distance, width, lintel bearing and robot pose in the
door frame (exact for a flush door, whose posts are the opening's edges in the wall plane).
"""

from __future__ import annotations

import numpy as np
import pytest
from sim_worlds import corridor_world, flush_door

from doorbench.camera import OmniCamera
from doorbench.data.jsonl import door_from_json
from doorbench.records import DoorLabel, Pose2D, Segment
from doorbench.sim.labels import Labeller
from doorbench.sim.scene import compile_scene
from doorbench.sim.world import default_world

CAM = OmniCamera()


def _gap(a: float, b: float) -> float:
    """Angle between two bearings (rad), across +-pi too."""
    return abs(float(np.angle(np.exp(1j * (a - b)))))


def _seg(s: Segment) -> list[float]:
    return [s.u0, s.v0, s.u1, s.v1]


def minimal(d: DoorLabel) -> dict:
    """What a person marks: the visible parts' end points (in either order) and double-ness."""
    posts = zip(d.post_segment, d.post_visible, strict=True)
    record: dict = {
        "id": d.id,
        # post 1's ends given bottom first: the order of a segment's ends does not matter
        "post_segment": [(_seg(s)[2:] + _seg(s)[:2] if k else _seg(s)) if seen else None
                         for k, (s, seen) in enumerate(posts)],
        "post_double": list(d.post_double),
        "lintel_double": d.lintel_double,
    }  # fmt: skip
    if d.lintel_visible:
        record["lintel_segment"] = _seg(d.lintel_segment)
    return record


def _views(world, xs, ys=(0.1, -0.3), headings=(0.3, 2.5)):  # type: ignore[no-untyped-def]
    labeller = Labeller(world, compile_scene(world), CAM)
    for x in xs:
        for y, theta in zip(ys, headings, strict=True):
            for d in labeller.frame_labels(Pose2D(x, y, theta), "t").doors:
                posts = sum(d.post_visible)
                if (
                    posts == 2
                    or (posts == 1 and d.lintel_visible)
                    or (posts == 0 and d.lintel_visible)
                ):
                    yield d


@pytest.mark.parametrize(
    ("world", "xs", "metres", "radians"),
    [
        (corridor_world((flush_door(),)), np.linspace(0.5, 9.5, 30), 1e-6, 1e-6),
        # architraves and recesses: the posts' lines are not the opening's edges (a few cm)
        (default_world(), np.linspace(0.5, 30.0, 30), 0.15, 0.05),
    ],
    ids=["flush-door", "office"],
)
def test_derived_fields_equal_the_simulators(world, xs, metres, radians) -> None:  # type: ignore[no-untyped-def]
    compared = with_distance = 0
    for truth in _views(world, xs):
        got = door_from_json(minimal(truth), "door", CAM)
        compared += 1
        assert got.pattern == truth.pattern
        assert got.post_visible == truth.post_visible
        assert got.lintel_visible == truth.lintel_visible
        assert got.post_double == truth.post_double
        for k in (0, 1):
            if truth.post_visible[k]:
                assert _gap(got.post_bearing[k], truth.post_bearing[k]) < 1e-6
        if got.distance is None:  # a foot cut by the image's border: nothing to measure
            assert not all(truth.post_visible) or any(
                np.hypot(s.u1 - CAM.cx, s.v1 - CAM.cy) >= CAM.radius - 1 for s in truth.post_segment
            )
            continue
        with_distance += 1
        assert got.distance == pytest.approx(truth.distance, abs=metres)
        assert _gap(got.lintel_bearing, truth.lintel_bearing) < radians
        if metres < 1e-3:  # flush: the feet are the opening's edges exactly
            assert got.width == pytest.approx(truth.width, abs=metres)
            r, t = got.robot_in_door, truth.robot_in_door
            assert (r.x, r.y, r.theta) == pytest.approx((t.x, t.y, t.theta), abs=1e-6)
        assert got.state is None and got.contrast is None and got.open_angle is None
    assert compared > 40 and with_distance > 10


def test_unknown_double_ness_gives_the_single_line_pattern() -> None:
    """Three parts seen, double-ness not said: the pattern with single lines, 'd' (a double
    line may fill a single slot, so this is what any extractor that sees the parts sees)."""
    truth = next(d for d in _views(default_world(), np.linspace(0.5, 30.0, 30))
                 if d.pattern in "ab")  # fmt: skip
    record = minimal(truth)
    del record["post_double"], record["lintel_double"]
    got = door_from_json(record, "door", CAM)
    assert got.pattern == "d" and got.post_double == (None, None) and got.lintel_double is None
