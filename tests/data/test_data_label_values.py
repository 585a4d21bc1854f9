"""Validation at the door: every label value is checked against what it can mean, with a
file:line:field error; property tests (Hypothesis) that any valid record round-trips and any
invalid value is a DoorbenchError naming its field, never another exception."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from data_recordings import labels_for
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from doorbench.data.jsonl import labels_to_json, read_label_file
from doorbench.data.messages import frame_labels, labels_msg
from doorbench.errors import DoorbenchError
from doorbench.records import (
    DISTRACTOR_CLASSES,
    DOOR_STATES,
    DistractorLabel,
    DoorLabel,
    FrameLabels,
    Pose2D,
    Segment,
)


def _read(tmp_path: Path, record: object) -> object:
    path = tmp_path / "l.jsonl"
    path.write_text(json.dumps(labels_to_json(1, labels_for(1))) + "\n" + json.dumps(record) + "\n")
    return read_label_file(path)


def _door(**change: object) -> dict:
    record = labels_to_json(2, labels_for(2))
    record["doors"][0].update(change)
    return record


def _distractor(**change: object) -> dict:
    record = labels_to_json(3, labels_for(3))
    record["distractors"][0].update(change)
    return record


@pytest.mark.parametrize(
    ("record", "field"),
    [
        (_door(distance=-0.5), r"doors\[0\]\.distance: -0\.5 is outside \[0, inf\]"),
        (_door(contrast=7), r"doors\[0\]\.contrast: 7\.0 is outside \[0, 1\]"),
        (_door(occlusion=-3), r"doors\[0\]\.occlusion: -3\.0 is outside \[0, 1\]"),
        (_door(id=""), r"doors\[0\]\.id: empty"),
        (_door(post_bearing=[0.1, 1e6]), r"doors\[0\]\.post_bearing\[1\]: 1000000\.0 is outside"),
        (_door(post_bearing=[math.nan, 0.1]), r"doors\[0\]\.post_bearing: expected 2 numbers"),
        (_door(lintel_bearing=4.0), r"doors\[0\]\.lintel_bearing: 4\.0 is outside"),
        (_door(open_angle=-1), r"doors\[0\]\.open_angle: -1\.0 is outside"),
        (_door(width=math.inf), r"doors\[0\]\.width: expected a finite number"),
        (_door(state="shut"), r"doors\[0\]\.state: 'shut' is not one of closed, open, ajar"),
        (_distractor(cls="dragon"), r"distractors\[0\]\.cls: 'dragon' is not one of pillar, "),
        (_distractor(id=""), r"distractors\[0\]\.id: empty"),
        (_distractor(distance=-2), r"distractors\[0\]\.distance: -2\.0 is outside"),
        ({**labels_to_json(4, labels_for(4)), "pass_index": -1}, r"record\.pass_index"),
        ({**labels_to_json(4, labels_for(4)), "stamp_ns": -4}, r"record\.stamp_ns: -4"),
    ],
)
def test_values_no_door_can_have_are_refused(tmp_path: Path, record: dict, field: str) -> None:
    with pytest.raises(DoorbenchError, match=r"l\.jsonl:2: " + field):
        _read(tmp_path, record)


def test_unknown_is_null_or_the_word_and_round_trips(tmp_path: Path) -> None:
    record = _door(state="unknown", open_angle=None, distance="unknown", contrast=None,
                   post_double=[None, True], lintel_double="unknown", double_door=None)  # fmt: skip
    door = _read(tmp_path, record).labels[2].doors[0]  # type: ignore[attr-defined]
    assert (door.state, door.open_angle, door.distance, door.contrast) == (None,) * 4
    assert door.post_double == (None, True) and door.lintel_double is None
    assert door.double_door is None
    # in a DoorLabels message: NaN numbers and an empty state (double-ness reads as false)
    stamp, back = frame_labels(labels_msg(2, FrameLabels((door,))))
    got = back.doors[0]
    assert (got.state, got.open_angle, got.distance, got.contrast) == (None,) * 4


def test_a_bad_value_in_a_message_is_refused_naming_the_field() -> None:
    bad = FrameLabels((DoorLabel("d", (0.1, 0.2), contrast=7.0),))
    with pytest.raises(ValueError, match=r"doors\[0\]\.contrast: 7\.0 is outside"):
        frame_labels(labels_msg(5, bad))


# ---- property tests -------------------------------------------------------------------------
finite = st.floats(-1e4, 1e4, allow_nan=False)
bearing = st.floats(-math.pi, math.pi, allow_nan=False)
unit = st.floats(0.0, 1.0)
maybe = st.one_of(st.none(), st.booleans())
segment = st.builds(Segment, finite, finite, finite, finite)
ident = st.text(min_size=1, max_size=8)


@st.composite
def doors(draw: st.DrawFn) -> DoorLabel:
    b0 = draw(bearing)
    b1 = math.remainder(b0 + draw(st.floats(0.0, 3.0)), 2 * math.pi)  # counter-clockwise
    return DoorLabel(
        id=draw(ident),
        post_bearing=(b0, b1),
        post_segment=(draw(segment), draw(segment)),
        post_visible=(draw(st.booleans()), draw(st.booleans())),
        post_double=(draw(maybe), draw(maybe)),
        lintel_bearing=draw(bearing),
        lintel_segment=draw(segment),
        lintel_visible=draw(st.booleans()),
        lintel_double=draw(maybe),
        double_door=draw(maybe),
        pattern=draw(st.sampled_from(["", *"abcdefghij"])),
        state=draw(st.sampled_from([None, *DOOR_STATES])),
        open_angle=draw(st.one_of(st.none(), st.floats(0.0, math.pi))),
        distance=draw(st.one_of(st.none(), st.floats(0.0, 1e3))),
        width=draw(st.floats(0.0, 10.0)),
        contrast=draw(st.one_of(st.none(), unit)),
        occlusion=draw(unit),
        occluded_by=draw(st.text(max_size=5)),
        robot_in_door=Pose2D(draw(finite), draw(finite), draw(bearing)),
    )


distractors = st.builds(
    DistractorLabel, ident, st.sampled_from(DISTRACTOR_CLASSES), st.tuples(bearing, bearing),
    st.floats(0.0, 1e3),
)  # fmt: skip
frames = st.builds(
    FrameLabels, st.lists(doors(), max_size=3).map(tuple),
    st.lists(distractors, max_size=2).map(tuple), st.text(max_size=6), st.integers(0, 9),
)  # fmt: skip
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                    HealthCheck.function_scoped_fixture])  # fmt: skip


@SETTINGS
@given(frames, st.integers(0, 2**62))
def test_any_valid_record_round_trips(tmp_path: Path, labels: FrameLabels, stamp: int) -> None:
    path = tmp_path / "p.jsonl"
    path.write_text(json.dumps(labels_to_json(stamp, labels)) + "\n")
    assert read_label_file(path).labels == {stamp: labels}
    assert frame_labels(labels_msg(stamp, labels))[0] == stamp


BAD = {
    "post_bearing": [[0.0, 7.0], [None, 0.0], ["x", 0.0], [0.0]],
    "lintel_bearing": [-4.0, "north", 1e300],
    "post_segment": [[[0, 0, 0], None], "none", [[0, 0, 0, "a"], None]],
    "state": ["shut", 3, ""],
    "pattern": ["k", "ab", 1],
    "distance": [-1.0, "far", True],
    "contrast": [1.5, -0.1, [0.5]],
    "occlusion": [2.0, None, "half"],
    "open_angle": [-0.1, 4.0, {}],
    "width": [-0.5, None],
    "id": ["", 5, None],
    "post_visible": [[1, 0], [True]],
    "post_double": [[2, None], "yes"],
    "robot_in_door": [[0.0, 0.0], [0.0, 0.0, "a"]],
    "colour": ["red"],
}


@SETTINGS
@given(doors(), st.sampled_from(sorted(BAD)), st.data())
def test_any_invalid_value_names_its_field(
    tmp_path: Path, door: DoorLabel, key: str, data: st.DataObject
) -> None:
    record = labels_to_json(9, FrameLabels((door,)))
    record["doors"][0][key] = data.draw(st.sampled_from(BAD[key]))
    path = tmp_path / "bad.jsonl"
    path.write_text(json.dumps(record) + "\n")
    with pytest.raises(DoorbenchError, match=rf"bad\.jsonl:1: doors\[0\]\.{key}"):
        read_label_file(path)
