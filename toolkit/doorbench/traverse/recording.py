"""An episode as a recording: what the robot saw and did, openable by rosbags and Foxglove
and evaluated offline by ``doorbench eval`` like any simulated recording.

Besides the simulator's streams (image, labels, odometry, true pose; the scan of the
open-state check) it carries the commands as ``geometry_msgs/msg/Twist`` on ``/cmd_vel``,
the detections (detector runs) and the tracks with the behaviour's phase as
``doorbench_msgs/msg/DoorTracks`` on ``/doors/tracks``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from doorbench.camera import Camera
from doorbench.data import messages as m
from doorbench.data.streams import STREAMS
from doorbench.data.writer import RecordingWriter
from doorbench.params import to_mapping
from doorbench.records import Detection, FrameLabels, Odometry, Pose2D, Scan
from doorbench.sim.simulate import LABEL_SCHEMA
from doorbench.sim.world import world_to_mapping
from doorbench.traverse.controller import Controller, DoorView
from doorbench.traverse.episodes import EpisodeSpec
from doorbench.traverse.params import TraverseParams

CMD_TOPIC = "/cmd_vel"
TWIST_TYPE = "geometry_msgs/msg/Twist"
TRACKS_TOPIC = "/doors/tracks"
TRACKS_TYPE = "doorbench_msgs/msg/DoorTracks"
DETECTOR_NAME = "posada-split"


def _twist(v: float, w: float) -> Any:
    vec = m.typestore().types["geometry_msgs/msg/Vector3"]
    return m.typestore().types[TWIST_TYPE](
        linear=vec(x=float(v), y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=float(w))
    )


def _tracks(
    stamp_ns: int, phase: str, perception: str, views: Sequence[DoorView], followed: int | None
) -> Any:
    types = m.typestore().types
    track = types["doorbench_msgs/msg/DoorTrack"]
    items = []
    for v in views:
        e = v.estimate
        items.append(
            track(
                id=int(v.id),
                followed=v.id == followed,
                post_known=np.array([b is not None for b in v.post_bearing], bool),
                post_bearing=np.array(
                    [math.nan if b is None else b for b in v.post_bearing], float
                ),
                has_estimate=e is not None,
                x=e.x if e else 0.0,
                y=e.y if e else 0.0,
                theta=e.theta if e else 0.0,
            )
        )
    return types[TRACKS_TYPE](
        header=m.header(stamp_ns, "base_link"), phase=phase, perception=perception, tracks=items
    )


class EpisodeWriter:
    """One episode's MCAP, written frame by frame as the loop runs."""

    def __init__(self, writer: RecordingWriter, perception: str):
        self._w, self._perception = writer, perception

    @classmethod
    def open(
        cls,
        path: Path,
        camera: Camera,
        spec: EpisodeSpec,
        params: TraverseParams,
        perception: str,
    ) -> EpisodeWriter:
        description = {
            "simulator": "doorbench.traverse",
            "seed": str(spec.seed),
            "episode": str(spec.index),
            "world": spec.world.name,
            "world_yaml": yaml.safe_dump(world_to_mapping(spec.world), sort_keys=False),
            "door": spec.door_id,
            "start_pose": json.dumps([spec.start.x, spec.start.y, spec.start.theta]),
            "person_leaves_x": json.dumps(spec.person_leaves_x),
            "perception": perception,
            "label_schema": LABEL_SCHEMA,
            "params": json.dumps(to_mapping(params), sort_keys=True),
        }
        writer = RecordingWriter(path, camera, description, jpeg_quality=params.jpeg_quality)
        writer.__enter__()
        return cls(writer, perception)

    def write(
        self,
        stamp_ns: int,
        jpeg: bytes,
        labels: FrameLabels,
        odom: Pose2D,
        pose: Pose2D,
        scans: Sequence[Scan],
        command: tuple[float, float],
        ctl: Controller,
        views: Sequence[DoorView],
        detections: Sequence[Detection] | None,
    ) -> None:
        w = self._w
        w.write_message(
            w.topics.image, STREAMS["image"].type, stamp_ns,
            m.compressed_image_msg(stamp_ns, jpeg, "jpeg"),
        )  # fmt: skip
        w.write("labels", stamp_ns, labels)
        w.write("odom", stamp_ns, Odometry(stamp_ns, odom))
        for scan in scans:
            w.write("scan", stamp_ns, scan)
        w.write("ground_truth", stamp_ns, pose)
        if detections is not None:
            w.write_detections(stamp_ns, detections, DETECTOR_NAME)
        w.write_message(
            TRACKS_TOPIC, TRACKS_TYPE, stamp_ns,
            _tracks(stamp_ns, ctl.phase, self._perception, views, ctl.followed),
        )  # fmt: skip
        w.write_message(CMD_TOPIC, TWIST_TYPE, stamp_ns, _twist(*command))

    def close(self) -> None:
        self._w.close()
