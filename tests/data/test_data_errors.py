"""Bad input: one clear DoorbenchError naming the file, or a bad record skipped and counted."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from data_recordings import labels_for, make_frame, write_recording

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.jsonl import labels_to_json, read_labels
from doorbench.data.reader import open_recording
from doorbench.data.topics import IMAGE_TYPE, LABELS_TYPE, Topics
from doorbench.data.writer import RecordingWriter
from doorbench.errors import DoorbenchError
from doorbench.records import Odometry, Pose2D


def test_not_mcap(tmp_path: Path) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("these are not the bytes you are looking for")
    with pytest.raises(DoorbenchError, match=r"notes\.mcap: not an MCAP file"):
        open_recording(path)


def test_empty_file(tmp_path: Path) -> None:
    path = tmp_path / "empty.mcap"
    path.write_bytes(b"")
    with pytest.raises(DoorbenchError, match=r"empty\.mcap: the file is empty"):
        open_recording(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(DoorbenchError, match=r"nothere\.mcap: cannot open"):
        open_recording(tmp_path / "nothere.mcap")


def test_no_image_topic_names_the_topics_it_has(tmp_path: Path) -> None:
    path = tmp_path / "odom_only.mcap"
    with RecordingWriter(path, OmniCamera(), {}) as w:
        w.write("odom", 1, Odometry(1, Pose2D()))
    with pytest.raises(DoorbenchError) as info:
        open_recording(path)
    assert "no image topic '/omni/image/compressed'" in str(info.value)
    assert "/odom (nav_msgs/msg/Odometry)" in str(info.value)
    assert str(path) in str(info.value)


def test_image_topic_of_wrong_type(tmp_path: Path) -> None:
    path = tmp_path / "odom_as_image.mcap"
    with RecordingWriter(path, OmniCamera(), {}) as w:
        w.write("odom", 1, Odometry(1, Pose2D()))
    with pytest.raises(DoorbenchError, match="is nav_msgs/msg/Odometry, expected"):
        open_recording(path, topics=Topics(image="/odom"))


def test_missing_camera_is_clear_and_can_be_supplied(tmp_path: Path) -> None:
    path = tmp_path / "nocam.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}) as w:
        w.write_image(5, make_frame(0).image)
    rec = open_recording(path)
    rec.container.metadata.pop("camera")
    with pytest.raises(DoorbenchError, match="no 'camera' metadata record"):
        _ = rec.camera
    cam = OmniCamera.fitted(64)
    assert open_recording(path, camera=cam).camera == cam


def test_bad_image_and_bad_label_are_skipped_and_counted(tmp_path: Path) -> None:
    path = tmp_path / "bad.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        for i in range(5):
            t = 1_000_000_000 + i * 100_000_000
            if i == 1:  # bytes that are no image at all
                w.write_message(
                    w.topics.image, IMAGE_TYPE, t, m.compressed_image_msg(t, b"\x00garbage", "png")
                )
            else:
                w.write_image(t, make_frame(i).image)
            labels = labels_for(i)
            msg = m.labels_msg(t, labels)
            if i == 3:
                msg.doors[0].pattern = "z"  # not a pattern a..j
            w.write_message(w.topics.labels, LABELS_TYPE, t, msg)
    rec = open_recording(path)
    assert len(rec) == 5
    frames = list(rec.frames())
    assert [f.index for f in frames] == [0, 2, 4]
    assert [f.labels for f in frames] == [labels_for(0), labels_for(2), labels_for(4)]
    skipped = {s.index: s for s in rec.skipped}
    assert set(skipped) == {1, 3}
    assert skipped[1].topic == "/omni/image/compressed"
    assert "does not decode" in skipped[1].reason and "log time 1100000000 ns" in skipped[1].reason
    assert str(path) in skipped[1].reason
    assert skipped[3].topic == "/doors/labels"
    assert (
        "doors[0].pattern: 'z'" in skipped[3].reason
        and "log time 1300000000 ns" in skipped[3].reason
    )
    assert rec.damage.damaged
    assert any("skipped frame 3" in line for line in rec.damage.lines())


# ---- external labels: errors name file, line and field -------------------------------------
def _write_jsonl(path: Path, records: list[object]) -> Path:
    path.write_text("\n".join(r if isinstance(r, str) else json.dumps(r) for r in records) + "\n")
    return path


def good(i: int) -> dict:
    return labels_to_json(1_000 + i, labels_for(i))


@pytest.mark.parametrize(
    ("broken", "message"),
    [
        ("{not json", r":2: not valid JSON"),
        ({"sequence": "x"}, r":2: record\.stamp_ns: missing"),
        ({**good(1), "stamp_ns": "1001"}, r":2: record\.stamp_ns: expected an integer"),
        ({**good(1), "colour": 1}, r":2: record\.colour: unknown field"),
        (
            {**good(1), "doors": [{**good(1)["doors"][0], "pattern": "q"}]},
            r":2: doors\[0\]\.pattern: 'q'",
        ),
        (
            {**good(1), "doors": [{**good(1)["doors"][0], "state": "shut"}]},
            r":2: doors\[0\]\.state",
        ),
        (
            {**good(1), "doors": [{**good(1)["doors"][0], "post_bearing": [0.1]}]},
            r":2: doors\[0\]\.post_bearing: expected 2 numbers",
        ),
        (
            {**good(1), "doors": [{**good(1)["doors"][0], "post_visible": [1, 0]}]},
            r":2: doors\[0\]\.post_visible: expected 2 bools",
        ),
        ({**good(1), "doors": [{"post_bearing": [0, 1]}]}, r":2: doors\[0\]\.id: missing"),
        (
            {**good(1), "distractors": [{"id": "p", "cls": "person", "bearing": "left"}]},
            r":2: distractors\[0\]\.bearing: expected a list",
        ),
        (good(0), r":2: stamp_ns 1000 appears twice"),
        ([1, 2], r":2: record: expected an object"),
    ],
)
def test_jsonl_errors_name_file_line_field(tmp_path: Path, broken: object, message: str) -> None:
    path = _write_jsonl(tmp_path / "labels.jsonl", [good(0), broken, good(2)])
    with pytest.raises(DoorbenchError, match=r"labels\.jsonl" + message):
        read_labels(path)


def test_jsonl_bearings_only_record_leaves_the_rest_unknown(tmp_path: Path) -> None:
    """Two post bearings and nothing else: both posts seen, no lintel (none given), so the
    expected pattern is two single posts, 'i'; state, angle, distance, contrast and double-ness
    are unknown, not invented."""
    path = _write_jsonl(
        tmp_path / "min.jsonl", [{"stamp_ns": 5, "doors": [{"id": "d", "post_bearing": [1, 2]}]}]
    )
    labels = read_labels(path)[5]
    door = labels.doors[0]
    assert door.post_bearing == (1.0, 2.0) and door.post_visible == (True, True)
    assert not door.lintel_visible and door.pattern == "i"
    assert door.state is None and door.open_angle is None and door.distance is None
    assert door.contrast is None and door.post_double == (None, None)
    assert door.lintel_double is None and door.double_door is None
    assert labels.sequence == "" and labels.pass_index == 0


def test_writer_rejects_bad_input(tmp_path: Path) -> None:
    with pytest.raises(DoorbenchError, match="image format 'bmp'"):
        RecordingWriter(tmp_path / "x.mcap", OmniCamera(), {}, image_format="bmp")
    with (
        RecordingWriter(tmp_path / "y.mcap", OmniCamera(), {}) as w,
        pytest.raises(DoorbenchError, match="uint8"),
    ):
        w.write_image(0, np.zeros((8, 8), dtype=np.float32))


def test_labels_from_recording_round_trip(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "r.mcap", 3)
    assert list(open_recording(written.path).labels()) == [
        (f.stamp_ns, f.labels) for f in written.frames
    ]


def test_frame_index_out_of_range(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "r.mcap", 3)
    with pytest.raises(DoorbenchError, match=r"frame index out of range: 1\.\.3 requested.*0\.\.2"):
        list(open_recording(written.path).frames([1, 3]))
