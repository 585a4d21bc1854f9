"""Re-pack a doorbench MCAP recording into the other containers, with the writers of the
libraries that define those containers (rosbags' rosbag2 and rosbag1 writers, OpenCV's
VideoWriter), so the reader can be checked against the original.

rosbags' rosbag2 writer writes one storage file per bag; a split bag (what ``ros2 bag
record --max-bag-size`` leaves) is built here by writing the two halves as two bags and
merging their metadata.yaml the way rosbag2 lays it out: one ``relative_file_paths`` and
``files`` entry per storage file, counts summed.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import yaml
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

from doorbench.data import messages as m
from doorbench.data.containers.mcap import McapContainer
from doorbench.data.jsonl import write_labels
from doorbench.data.reader import open_recording

STORAGE = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def _messages(src: Path, start: int | None = None, stop: int | None = None) -> list:
    box = McapContainer.open(src)
    rows = [
        (topic, t, bytes(raw))
        for topic, t, raw in box.read(set(box.topic_types()))
        if (start is None or t >= start) and (stop is None or t < stop)
    ]
    return [(box.topic_types()[topic], topic, t, raw) for topic, t, raw in rows]


def to_rosbag2(
    src: Path, out: Path, storage: str = "mcap", start: int | None = None, stop: int | None = None
) -> Path:
    """A rosbag2 directory with every topic of ``src``; doorbench's camera record goes in
    ``custom_data`` (not the dataset description: rosbags' YAML writer folds long strings
    with escapes in a way PyYAML reads back differently)."""
    box = McapContainer.open(src)
    writer = Writer2(out, version=9, storage_plugin=STORAGE[storage])
    writer.set_custom_data("doorbench.camera", json.dumps(box.metadata["camera"]))
    writer.open()
    conns = {
        topic: writer.add_connection(topic, typename, typestore=m.typestore())
        for topic, typename in sorted(box.topic_types().items())
    }
    for _type, topic, t, raw in _messages(src, start, stop):
        writer.write(conns[topic], t, raw)
    writer.close()
    return out


def to_split_rosbag2(src: Path, out: Path, storage: str = "mcap") -> Path:
    """A rosbag2 directory of two storage files: the first and second half in time."""
    times = sorted(t for _y, _topic, t, _r in _messages(src))
    middle = times[len(times) // 2]
    parts = [
        to_rosbag2(src, out.with_name(out.name + f"-part{i}"), storage, lo, hi)
        for i, (lo, hi) in enumerate([(None, middle), (middle, None)])
    ]
    out.mkdir()
    infos = []
    for i, part in enumerate(parts):
        info = yaml.safe_load((part / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        (name,) = info["relative_file_paths"]
        renamed = f"{out.name}_{i}{Path(name).suffix}"
        shutil.move(part / name, out / renamed)
        info["relative_file_paths"] = [renamed]
        info["files"][0]["path"] = renamed
        infos.append(info)
        shutil.rmtree(part)
    merged = dict(infos[0])
    merged["relative_file_paths"] = [i["relative_file_paths"][0] for i in infos]
    merged["files"] = [i["files"][0] for i in infos]
    merged["message_count"] = sum(i["message_count"] for i in infos)
    start = min(i["starting_time"]["nanoseconds_since_epoch"] for i in infos)
    end = max(
        i["starting_time"]["nanoseconds_since_epoch"] + i["duration"]["nanoseconds"] for i in infos
    )
    merged["starting_time"] = {"nanoseconds_since_epoch": start}
    merged["duration"] = {"nanoseconds": end - start}
    counts: dict[str, int] = {}
    for info in infos:
        for entry in info["topics_with_message_count"]:
            name = entry["topic_metadata"]["name"]
            counts[name] = counts.get(name, 0) + entry["message_count"]
    for entry in merged["topics_with_message_count"]:
        entry["message_count"] = counts[entry["topic_metadata"]["name"]]
    (out / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": merged}))
    return out


def ros1_typestore():
    """doorbench's types with ROS 1's std_msgs/Header (which has ``seq``), as rosbags'
    converter does for ROS 2 → ROS 1."""
    store = get_typestore(Stores.EMPTY)
    header = get_typestore(Stores.ROS1_NOETIC).fielddefs["std_msgs/msg/Header"]
    store.register({**m.typestore().fielddefs, "std_msgs/msg/Header": header})
    return store


def to_rosbag1(src: Path, out: Path) -> Path:
    """A ROS 1 bag: every message converted CDR → ROS 1 by rosbags."""
    box = McapContainer.open(src)
    store = ros1_typestore()
    writer = Writer1(out)
    writer.open()
    conns = {
        topic: writer.add_connection(topic, typename, typestore=store)
        for topic, typename in sorted(box.topic_types().items())
    }
    for typename, topic, t, raw in _messages(src):
        writer.write(conns[topic], t, m.typestore().cdr_to_ros1(raw, typename))
    writer.close()
    return out


def to_folder(src: Path, out: Path) -> tuple[Path, Path]:
    """The image messages' own bytes as files named by their stamps, and the labels as JSON
    Lines: (folder, labels)."""
    rec = open_recording(src)
    out.mkdir()
    for _t, msg in rec.messages(rec.topics.image):
        ext = {"jpeg": ".jpg", "png": ".png"}[msg.format]
        (out / f"{m.time_ns(msg.header.stamp)}{ext}").write_bytes(bytes(msg.data))
    labels = out.with_suffix(".jsonl")
    write_labels(labels, rec.labels())
    return out, labels


def to_video(src: Path, out: Path, fps: float = 10.0) -> tuple[Path, Path]:
    """The decoded frames in a lossless FFV1 video and the labels as JSON Lines, re-stamped
    to the video's frame times (frame i at i / fps): (video, labels)."""
    rec = open_recording(src)
    frames = list(rec.frames())
    h, w = frames[0].image.shape[:2]
    video = cv2.VideoWriter(str(out), cv2.VideoWriter_fourcc(*"FFV1"), fps, (w, h))
    assert video.isOpened(), "OpenCV cannot write FFV1"
    for f in frames:
        image = f.image if f.image.ndim == 3 else cv2.cvtColor(f.image, cv2.COLOR_GRAY2BGR)
        video.write(np.ascontiguousarray(image))
    video.release()
    labels = out.with_suffix(".jsonl")
    write_labels(
        labels,
        [(round(i * 1e9 / fps), f.labels) for i, f in enumerate(frames) if f.labels is not None],
    )
    return out, labels
