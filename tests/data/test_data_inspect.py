"""``doorbench inspect`` on a plain ROS 2 recording (image, scan, odometry only; written here
with the mcap library and rosbags' types directly, not with doorbench's writer) and on a
labelled one."""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np
import pytest
from data_recordings import labels_for, write_recording
from mcap.writer import Writer
from rosbags.typesys import Stores, get_typestore

from doorbench.camera import OmniCamera
from doorbench.commands import inspect as inspect_command
from doorbench.data.contact_sheet import contact_sheet
from doorbench.data.inspect import inspect
from doorbench.data.jsonl import read_labels, write_labels
from doorbench.data.reader import open_recording
from doorbench.data.topics import Topics
from doorbench.records import PATTERNS

IMAGE_TOPIC, SCAN_TOPIC, ODOM_TOPIC = "/camera/omni/compressed", "/base_scan", "/odom"


def plain_ros2_recording(path: Path, n: int = 20) -> None:
    """Image 10 Hz with a 1 s hole after frame 9, scan 10 Hz, odometry 20 Hz."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    t = store.types
    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="test")
        ids = {}
        for topic, typename in (
            (IMAGE_TOPIC, "sensor_msgs/msg/CompressedImage"),
            (SCAN_TOPIC, "sensor_msgs/msg/LaserScan"),
            (ODOM_TOPIC, "nav_msgs/msg/Odometry"),
        ):
            schema = w.register_schema(
                typename, "ros2msg", store.generate_msgdef(typename, ros_version=2)[0].encode()
            )
            ids[topic] = (w.register_channel(topic, "cdr", schema), typename)

        def put(topic: str, ns: int, msg: object) -> None:
            channel, typename = ids[topic]
            w.add_message(channel, ns, bytes(store.serialize_cdr(msg, typename)), ns)

        def header(ns: int) -> object:
            stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            return t["std_msgs/msg/Header"](stamp=stamp, frame_id="base")

        ok, jpeg = cv2.imencode(".jpg", np.full((48, 48, 3), 128, np.uint8))
        for i in range(n):
            ns = 10**9 + i * 10**8 + (10**9 if i >= 10 else 0)
            img = t["sensor_msgs/msg/CompressedImage"](
                header=header(ns), format="jpeg", data=jpeg.ravel()
            )
            put(IMAGE_TOPIC, ns, img)
            ranges = np.full(36, 2.0, np.float32)
            scan = t["sensor_msgs/msg/LaserScan"](
                header=header(ns),
                angle_min=-np.pi,
                angle_max=np.pi,
                angle_increment=0.17,
                time_increment=0.0,
                scan_time=0.0,
                range_min=0.1,
                range_max=10.0,
                ranges=ranges,
                intensities=np.zeros(0, np.float32),
            )
            put(SCAN_TOPIC, ns, scan)
            for half in (0, 5 * 10**7):
                pose = t["geometry_msgs/msg/Pose"](
                    position=t["geometry_msgs/msg/Point"](x=0.1 * i, y=0.0, z=0.0),
                    orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                )
                vec = t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
                odom = t["nav_msgs/msg/Odometry"](
                    header=header(ns + half),
                    child_frame_id="base_link",
                    pose=t["geometry_msgs/msg/PoseWithCovariance"](
                        pose=pose, covariance=np.zeros(36)
                    ),
                    twist=t["geometry_msgs/msg/TwistWithCovariance"](
                        twist=t["geometry_msgs/msg/Twist"](linear=vec, angular=vec),
                        covariance=np.zeros(36),
                    ),
                )
                put(ODOM_TOPIC, ns + half, odom)
        w.finish()


def run_inspect(argv: list[str]) -> int:
    parser = argparse.ArgumentParser()
    inspect_command.add_arguments(parser)
    return inspect_command.run(parser.parse_args(argv))


def test_plain_ros2_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "robot.mcap"
    plain_ros2_recording(path)
    status = run_inspect(
        [
            str(path),
            "--image-topic",
            IMAGE_TOPIC,
            "--scan-topic",
            SCAN_TOPIC,
            "--contact-sheet",
            str(tmp_path / "sheet.png"),
            "--sheet-frames",
            "6",
            "--sheet-columns",
            "3",
        ]
    )
    out = capsys.readouterr().out
    assert status == 0
    assert "labels: none" in out and "no door labels" in out
    assert "damage: none" in out
    assert f"{IMAGE_TOPIC}  [sensor_msgs/msg/CompressedImage]  20 msgs" in out
    assert f"{ODOM_TOPIC}  [nav_msgs/msg/Odometry]  40 msgs" in out
    assert "camera: none" in out  # a plain recording has no camera record
    sheet = cv2.imread(str(tmp_path / "sheet.png"))
    assert sheet.shape == (2 * 240, 3 * 240, 3)

    rec = open_recording(path, topics=Topics(image=IMAGE_TOPIC, scan=SCAN_TOPIC))
    report = inspect(rec)
    image = next(t for t in report.topics if t.topic == IMAGE_TOPIC)
    # 20 images over 1.9 s of frames plus the 1 s hole -> 2.9 s; largest gap 1.1 s after frame 9
    assert image.duration_s == pytest.approx(2.9)
    assert image.rate_hz == pytest.approx(19 / 2.9)
    assert image.gaps[0] == (1_100_000_000, 1_900_000_000)
    odom = next(t for t in report.topics if t.topic == ODOM_TOPIC)
    assert odom.rate_hz == pytest.approx(39 / 2.95)
    frames = list(rec.frames())
    assert len(frames) == 20 and all(f.labels is None and f.flags == () for f in frames)
    assert frames[3].odom is not None and frames[3].odom.pose.x == pytest.approx(0.3)
    assert frames[3].scan is not None and frames[3].ground_truth is None


def test_labelled_recording_statistics(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    written = write_recording(tmp_path / "lab.mcap", 33)
    out_jsonl = tmp_path / "exported.jsonl"
    assert run_inspect([str(written.path), "--export-labels", str(out_jsonl)]) == 0
    out = capsys.readouterr().out
    patterns = [labels_for(i).doors[0].pattern for i in range(33)]
    expected = ", ".join(f"{p}: {patterns.count(p)}" for p in PATTERNS)
    assert f"patterns: {expected}, none: {patterns.count('')}" in out
    assert "33 labelled frames, 33 door labels of 3 doors" in out
    assert "distractors: person: 16" in out
    assert "states: closed: 11, open: 11, ajar: 11" in out
    assert read_labels(out_jsonl) == {f.stamp_ns: f.labels for f in written.frames}


def test_contact_sheet_grid(tmp_path: Path) -> None:
    """5 of 10 frames, 2 columns of 100 px tiles: evenly spaced frames, first and last
    included, in reading order. Frame i's red channel is 7 i everywhere but its square and
    the drawn labels (synthetic_image), so the median red of a cell names its frame."""
    written = write_recording(tmp_path / "cs.mcap", 10)
    sheet = contact_sheet(open_recording(written.path), count=5, columns=2, tile=100)
    assert sheet.shape == (3 * 100, 2 * 100, 3)
    assert sheet[200:300, 100:200].max() == 0  # the sixth cell of the grid stays empty
    shown = []
    for k in range(5):
        r, c = divmod(k, 2)
        cell = sheet[r * 100 : (r + 1) * 100, c * 100 : (c + 1) * 100]
        red = int(np.median(cell[..., 2]))
        assert red % 7 == 0, red
        shown.append(red // 7)
    assert shown[0] == 0 and shown[-1] == 9 and shown == sorted(set(shown))
    assert max(np.diff(shown)) - min(np.diff(shown)) <= 1  # evenly spaced (rounded)
    # the tile is the frame scaled down: its gradient (blue, 4 u) spans the tile's width
    first = sheet[:100, :100]
    assert first[60, 95, 0] > first[60, 5, 0] + 150
    # labels are drawn in green on every tile whose door has a pattern (all five here)
    for k in range(5):
        r, c = divmod(k, 2)
        cell = sheet[r * 100 : (r + 1) * 100, c * 100 : (c + 1) * 100].astype(int)
        green = (cell[..., 1] == 220) & (cell[..., 0] == 60) & (cell[..., 2] == 60)
        assert green.any() == bool(labels_for(shown[k]).doors[0].pattern), k


def test_reads_a_rosbag2_mcap_written_by_rosbags(tmp_path: Path) -> None:
    """A bag written by another tool (rosbags' rosbag2 writer, MCAP storage, as ros2 bag
    record would) is read frame by frame, with no camera record and no labels."""
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as BagWriter

    store = get_typestore(Stores.ROS2_HUMBLE)
    t = store.types
    bag = tmp_path / "bag"
    images = [np.full((32, 32, 3), 10 * i, np.uint8) for i in range(6)]
    with BagWriter(bag, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(IMAGE_TOPIC, "sensor_msgs/msg/CompressedImage", typestore=store)
        for i, img in enumerate(images):
            ns = 5 * 10**9 + i * 10**8
            stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            _, png = cv2.imencode(".png", img)
            msg = t["sensor_msgs/msg/CompressedImage"](
                header=t["std_msgs/msg/Header"](stamp=stamp, frame_id="cam"),
                format="png",
                data=png.ravel(),
            )
            w.write(conn, ns, store.serialize_cdr(msg, conn.msgtype))
    (path,) = sorted(bag.glob("*.mcap"))
    rec = open_recording(path, topics=Topics(image=IMAGE_TOPIC))
    frames = list(rec.frames())
    assert [f.stamp_ns for f in frames] == [5 * 10**9 + i * 10**8 for i in range(6)]
    for f, img in zip(frames, images, strict=True):
        np.testing.assert_array_equal(f.image, img)
        assert f.labels is None and f.odom is None and f.flags == ()
    assert not rec.damage.damaged


def test_external_labels_that_match_no_image_are_reported(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "r.mcap", 4)
    labels = tmp_path / "l.jsonl"
    write_labels(labels, [(written.frames[1].stamp_ns, labels_for(1)), (123, labels_for(2))])
    report = inspect(open_recording(written.path, labels=labels))
    assert report.unmatched_labels == 1
    assert report.labels.frames == 1 and report.labels.source == "external JSON Lines"
    assert any("1 of 2 records" in n and "l.jsonl:2" in n for n in report.label_notes)


def test_contact_sheet_draws_labels_where_they_are(tmp_path: Path) -> None:
    """On a black frame, a door's post is drawn green along its segment; a door with no
    visible pattern is not drawn; a near distractor is drawn red on the horizon circle."""
    from doorbench.data.contact_sheet import GREEN, RED, draw_frame
    from doorbench.records import DistractorLabel, DoorLabel, Frame, FrameLabels, Segment

    camera = OmniCamera.fitted(64)
    seen = DoorLabel(
        "d1",
        (0.0, 0.5),
        post_segment=(Segment(10, 10, 10, 50), Segment(54, 10, 54, 50)),
        lintel_segment=Segment(10, 10, 54, 10),
        pattern="d",
    )
    hidden = DoorLabel(
        "d2", (2.0, 2.5), post_segment=(Segment(30, 40, 30, 60), Segment()), pattern=""
    )
    near = DistractorLabel("p", "person", (-2.0, -1.5), distance=1.0)
    labels = FrameLabels(doors=(seen, hidden), distractors=(near,))
    frame = Frame(0, 0, np.zeros((64, 64, 3), np.uint8), labels=labels)
    tile = draw_frame(frame, camera, 128)  # scale 2
    assert tuple(tile[60, 20]) == GREEN  # post 0 runs from (10,10) to (10,50) -> x 20, y 20..100
    assert tuple(tile[110, 60]) == (0, 0, 0)  # the undetectable door is not drawn
    u, v = camera.pixel_of(-1.75, 0.0) * 2
    patch = tile[int(v) - 2 : int(v) + 3, int(u) - 2 : int(u) + 3].reshape(-1, 3)
    assert any(tuple(p) == RED for p in patch)
