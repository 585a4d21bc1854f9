"""Write -> read gives back what was written; rosbags' AnyReader reads the same messages."""

from __future__ import annotations

import dataclasses
import pickle
from pathlib import Path

import cv2
import numpy as np
import pytest
from data_recordings import PERIOD_NS, Written, labels_for, make_frame, write_recording
from rosbags.highlevel import AnyReader

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.jsonl import read_labels, write_labels
from doorbench.data.reader import open_recording
from doorbench.data.topics import ODOM_TYPE
from doorbench.data.writer import RecordingWriter
from doorbench.records import Detection, Odometry, Pose2D, Segment, WallArea, WallAreas


def test_round_trip_identical_content(recording: Written) -> None:
    rec = open_recording(recording.path)
    assert rec.camera == OmniCamera.fitted(64)
    assert rec.description == {"seed": "7", "schema": "1"}
    assert len(rec) == 40 and not rec.damage.damaged
    got = list(rec.frames())
    assert [f.index for f in got] == list(range(40))
    for want, f in zip(recording.frames, got, strict=True):
        assert f.stamp_ns == want.stamp_ns
        np.testing.assert_array_equal(f.image, want.image)  # PNG is lossless, BGR kept
        assert f.labels == want.labels
        assert f.odom is not None and want.odom is not None
        assert f.odom.stamp_ns == want.odom.stamp_ns
        assert dataclasses.astuple(f.odom.pose) == pytest.approx(
            dataclasses.astuple(want.odom.pose)
        )
        assert f.ground_truth is not None and want.ground_truth is not None
        assert dataclasses.astuple(f.ground_truth) == pytest.approx(
            dataclasses.astuple(want.ground_truth)
        )
        assert f.scan is not None and want.scan is not None
        np.testing.assert_allclose(f.scan.ranges, want.scan.ranges, rtol=1e-6)  # float32 on disk
        assert f.scan.angle_min == pytest.approx(want.scan.angle_min, rel=1e-6)  # float32
        assert f.flags == ()


def test_jpeg_frames_decode_like_opencv(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "j.mcap", 5, image_format="jpeg")
    for want, f in zip(written.frames, open_recording(written.path).frames(), strict=True):
        ok, buf = cv2.imencode(".jpg", want.image, [cv2.IMWRITE_JPEG_QUALITY, 90])
        np.testing.assert_array_equal(f.image, cv2.imdecode(buf, cv2.IMREAD_UNCHANGED))


def test_identical_input_gives_identical_bytes(tmp_path: Path) -> None:
    a = write_recording(tmp_path / "a.mcap", 12)
    b = write_recording(tmp_path / "b.mcap", 12)
    assert a.path.read_bytes() == b.path.read_bytes()


def test_anyreader_reads_identical_messages(recording: Written) -> None:
    """rosbags decodes the file from its embedded ros2msg schemas alone (no doorbench types)."""
    by_topic: dict[str, list] = {}
    with AnyReader([recording.path]) as reader:
        for conn, _t, raw in reader.messages():
            by_topic.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    assert {t: len(v) for t, v in by_topic.items()} == recording.counts
    for want, img, lab, odom, scan, gt in zip(
        recording.frames,
        by_topic["/omni/image/compressed"],
        by_topic["/doors/labels"],
        by_topic["/odom"],
        by_topic["/scan"],
        by_topic["/ground_truth/pose"],
        strict=True,
    ):
        stamp = img.header.stamp.sec * 10**9 + img.header.stamp.nanosec
        assert stamp == want.stamp_ns and img.format == "png"
        np.testing.assert_array_equal(cv2.imdecode(img.data, cv2.IMREAD_UNCHANGED), want.image)
        door, truth = lab.doors[0], want.labels.doors[0]
        assert (door.id, door.pattern, door.state) == (truth.id, truth.pattern, truth.state)
        assert list(door.post_bearing) == list(truth.post_bearing)
        assert list(door.post_visible) == list(truth.post_visible)
        assert door.post_segment[0].v1 == truth.post_segment[0].v1
        assert (door.robot_x, door.robot_y, door.robot_theta) == dataclasses.astuple(
            truth.robot_in_door
        )
        assert [d.cls for d in lab.distractors] == [d.cls for d in want.labels.distractors]
        assert (lab.sequence, lab.pass_index) == (want.labels.sequence, want.labels.pass_index)
        p = odom.pose.pose
        assert (p.position.x, p.position.y) == (want.odom.pose.x, want.odom.pose.y)
        assert 2 * np.arctan2(p.orientation.z, p.orientation.w) == pytest.approx(
            want.odom.pose.theta
        )
        np.testing.assert_allclose(scan.ranges, want.scan.ranges, rtol=1e-6)
        assert gt.pose.position.x == want.ground_truth.x


def test_subset_reads_equal_full_read(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "s.mcap", 60, chunk_size=4096)
    rec = open_recording(written.path)
    assert len(rec.container.layout.blocks) > 10  # many chunks, so the subset path is exercised
    full = {f.index: f for f in rec.frames()}
    for subset in ([0], [59], [3, 4, 30], list(range(0, 60, 7))):
        got = list(rec.frames(subset))
        assert [f.index for f in got] == subset
        for f in got:
            np.testing.assert_array_equal(f.image, full[f.index].image)
            assert (f.labels, f.odom, f.flags) == (
                full[f.index].labels,
                full[f.index].odom,
                full[f.index].flags,
            )


def test_nearest_within_tolerance_else_flag(tmp_path: Path) -> None:
    """Odometry 30 ms after image 0, 49 and 51 ms around image 1 (nearest wins), 70 ms from
    image 2 (beyond the 50 ms tolerance: None and a flag)."""
    path = tmp_path / "n.mcap"
    t0 = 1_000_000_000
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        w.write_image(t0, make_frame(0).image)
        w.write("odom", t0 + 30_000_000, Odometry(t0 + 30_000_000, Pose2D(1, 0, 0)))
        w.write_image(t0 + PERIOD_NS, make_frame(1).image)
        w.write(
            "odom",
            t0 + PERIOD_NS + 49_000_000,
            Odometry(t0 + PERIOD_NS + 49_000_000, Pose2D(2, 0, 0)),
        )
        w.write(
            "odom",
            t0 + PERIOD_NS + 51_000_000,
            Odometry(t0 + PERIOD_NS + 51_000_000, Pose2D(3, 0, 0)),
        )
        w.write_image(t0 + 3 * PERIOD_NS, make_frame(2).image)
        w.write(
            "odom",
            t0 + 3 * PERIOD_NS + 70_000_000,
            Odometry(t0 + 3 * PERIOD_NS + 70_000_000, Pose2D(4, 0, 0)),
        )
    frames = list(open_recording(path, tolerance_s=0.05).frames())
    assert [f.odom.pose.x if f.odom else None for f in frames] == [1, 2, None]
    assert frames[2].flags == ("no-odom-within-tolerance",)
    assert frames[0].scan is None and frames[0].flags == ()  # no scan topic: nothing to flag
    wide = list(open_recording(path, tolerance_s=0.08).frames())
    assert wide[2].odom is not None and wide[2].odom.pose.x == 4


def test_external_labels_override_and_export(recording: Written, tmp_path: Path) -> None:
    rec = open_recording(recording.path)
    out = tmp_path / "labels.jsonl"
    assert write_labels(out, rec.labels()) == 40
    assert read_labels(out) == {f.stamp_ns: f.labels for f in recording.frames}
    # replace frame 5's labels by those of frame 9 and drop every other record
    lines = out.read_text().splitlines()
    first = recording.frames[5].stamp_ns
    write_labels(out, [(first, labels_for(9))])
    assert len(lines) == 40
    frames = {f.index: f for f in open_recording(recording.path, labels=out).frames()}
    assert frames[5].labels == labels_for(9)
    assert frames[6].labels == labels_for(6)  # no external record: in-file labels stay


def test_detections_and_annotations(tmp_path: Path) -> None:
    path = tmp_path / "results.mcap"
    det = Detection(
        pattern="c",
        post_present=(True, False),
        post_bearing=(0.25, -1.0),
        post_segment=(Segment(1, 2, 3, 4), Segment()),
        post_double=(False, False),
        has_lintel=True,
        lintel_segment=Segment(5, 6, 7, 8),
        lintel_double=True,
        score=0.75,
        state="open",
    )
    labels = labels_for(2)  # post 0, post 1 and lintel all visible
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        w.write_image(10, make_frame(0).image)
        w.write_detections(10, [det, det], "posada-split")
        w.write_annotations(10, [det], labels)
    assert list(open_recording(path).detections()) == [(10, "posada-split", [det, det])]
    with AnyReader([path]) as reader:
        (conn,) = [c for c in reader.connections if c.topic == "/doors/annotations"]
        (msg,) = [reader.deserialize(raw, conn.msgtype) for _c, _t, raw in reader.messages([conn])]
    label_lines, det_lines = msg.points
    assert len(label_lines.points) == 6 and len(det_lines.points) == 4  # LINE_LIST end points
    assert (det_lines.points[2].x, det_lines.points[3].y) == (5, 8)
    assert [t.text for t in msg.texts] == [f"{labels.doors[0].id} {labels.doors[0].pattern}", "c"]


def test_wall_areas_round_trip(tmp_path: Path) -> None:
    areas = [
        WallAreas(
            stamp_ns=10 + p,
            sequence="two-pass",
            pass_index=p,
            areas=(
                WallArea("w0", 0.0, 1.5, 2.0, 1.5, 2.0, 0.0, False, frames=0),
                WallArea("a1", 2.0, 1.5, 2.9, 1.5, 0.9, 0.12, True, "door1", "open", 2, True),
            ),
        )
        for p in (0, 1)
    ]
    path = tmp_path / "areas.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}) as w:
        w.write_image(10, make_frame(0).image)
        for a in areas:
            w.write_areas(a)
    assert open_recording(path).areas() == areas


def test_recording_pickles_small_for_workers(tmp_path: Path) -> None:
    """A worker can be handed the opened recording: it carries the layout, not the data."""
    written = write_recording(tmp_path / "p.mcap", 30, chunk_size=65536, noise=True, size=96)
    rec = open_recording(written.path)
    blob = pickle.dumps(rec)
    assert len(blob) < written.path.stat().st_size / 10
    clone = pickle.loads(blob)
    assert [f.stamp_ns for f in clone.frames([4, 20])] == [
        written.frames[i].stamp_ns for i in (4, 20)
    ]


def test_grey_and_alpha_images(tmp_path: Path) -> None:
    """Grey frames stay grey (as stored); a PNG with alpha comes back as BGR."""
    grey = make_frame(3).image[:, :, 1].copy()
    bgra = np.dstack([make_frame(4).image, np.full((64, 64), 200, np.uint8)])
    path = tmp_path / "g.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        w.write_image(1, grey)
        w.write_image(2, bgra)
    a, b = open_recording(path).frames()
    np.testing.assert_array_equal(a.image, grey)
    np.testing.assert_array_equal(b.image, bgra[:, :, :3])


def test_late_logged_side_message_is_paired_by_its_stamp(tmp_path: Path) -> None:
    """Odometry stamped 10 ms after the image but logged 0.5 s later (as a real bag may log
    it): paired within the default 1 s logging delay, missed when no delay is allowed."""
    path = tmp_path / "late.mcap"
    t0 = 1_000_000_000
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        w.write_image(t0, make_frame(0).image)
        w.write_image(t0 + PERIOD_NS, make_frame(1).image)
        late = m.odometry_msg(Odometry(t0 + 10_000_000, Pose2D(7, 0, 0)))
        w.write_message(w.topics.odom, ODOM_TYPE, t0 + 500_000_000, late)
        w.write_image(t0 + 6 * PERIOD_NS, make_frame(2).image)
    first = next(iter(open_recording(path).frames()))
    assert first.odom is not None and first.odom.pose.x == 7
    strict = next(iter(open_recording(path, max_delay_s=0.0).frames()))
    assert strict.odom is None and strict.flags == ("no-odom-within-tolerance",)
