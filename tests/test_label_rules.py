"""The labelling rules on a door whose geometry the test states: labels/README.md's worked
example, post order, the border rule for feet, and what cannot be derived."""

from __future__ import annotations

import math

import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.data.jsonl import door_from_json
from doorbench.label_rules import foot, unknown_fields
from doorbench.records import DoorLabel, Segment

CAM = OmniCamera()
# labels/README.md: a flush 0.9 m door, posts at x = 3.55 and 4.45 m, y = +1 m; robot at (2.5, 0)
EXAMPLE = {
    "id": "F",
    "post_segment": [[235.3, 214.9, 303.2, 249.8], [221.8, 220.5, 311.4, 305.8]],
    "lintel_segment": [235.3, 214.9, 221.8, 220.5],
    "post_double": [False, False],
    "lintel_double": False,
}


def test_the_readme_example_gives_the_doors_geometry() -> None:
    d = door_from_json(EXAMPLE, "door", CAM)
    assert d.post_bearing == pytest.approx((math.atan2(1, 1.95), math.atan2(1, 1.05)), abs=1e-3)
    assert d.distance == pytest.approx(math.hypot(1.5, 1.0), abs=0.01)
    assert d.width == pytest.approx(0.9, abs=0.01)
    assert d.lintel_bearing == pytest.approx(math.atan2(1.0, 1.5), abs=1e-3)
    r = d.robot_in_door
    assert (r.x, r.y, r.theta) == pytest.approx((-1.5, -1.0, 0.0), abs=0.01)
    assert d.pattern == "d" and d.post_visible == (True, True) and d.lintel_visible
    assert unknown_fields(d) == {"state", "open_angle", "contrast", "double"}  # double_door


def test_posts_given_clockwise_first_are_reordered_with_all_their_fields() -> None:
    swapped = {
        **EXAMPLE,
        "post_segment": EXAMPLE["post_segment"][::-1],
        "post_double": [True, False],
    }
    d = door_from_json(swapped, "door", CAM)
    assert d.post_bearing[0] < d.post_bearing[1]
    assert d.post_segment[0] == Segment(*EXAMPLE["post_segment"][0]) and d.post_double == (
        False,
        True,
    )


def test_a_foot_on_the_border_gives_no_distance() -> None:
    b = 0.3
    on_border = CAM.pixel_of(b, float(CAM.elevation_of_radius(CAM.radius - 0.2)))
    inside = CAM.pixel_of(b, float(CAM.elevation_of_radius(CAM.radius - 20)))
    top = CAM.pixel_of(b, 0.4)
    assert foot(CAM, Segment(*top, *on_border)) is None
    xy = foot(CAM, Segment(*inside, *top))  # either end first
    e = float(CAM.elevation_of_radius(CAM.radius - 20))
    assert xy is not None and np.hypot(*xy) == pytest.approx(CAM.mount_height_m / math.tan(-e))
    assert math.atan2(xy[1], xy[0]) == pytest.approx(b)


def test_what_cannot_be_derived_is_said() -> None:
    one_post = {"id": "x", "post_segment": [EXAMPLE["post_segment"][0], None]}
    with pytest.raises(ValueError, match=r"door\.post_bearing: post 1 is neither marked"):
        door_from_json(one_post, "door", CAM)
    with pytest.raises(ValueError, match=r"door\.post_segment: .* needs the camera model"):
        door_from_json(EXAMPLE, "door", None)
    with_bearings = {**one_post, "post_bearing": [0.47, 0.76], "post_visible": [True, False]}
    d = door_from_json(with_bearings, "door", None)  # nothing left that needs the camera
    assert d.pattern == "" and not d.detectable and d.distance is None


def test_a_record_that_says_everything_is_kept_as_it_is() -> None:
    full = DoorLabel("d", (0.1, 0.2), pattern="b", distance=2.0, state="open")
    from doorbench.data.jsonl import door_to_json

    assert door_from_json(door_to_json(full), "door", None) == full
