"""The sensor streams of a recording, declared once: topic, ROS 2 type, decoder, encoder, and
where the value goes in a :class:`~doorbench.records.Frame`.

The reader, the frame assembler, the writer, :class:`~doorbench.data.topics.Topics` and the
command-line topic options all read this table, so a new stream is one
:func:`register_stream` call. A stream's ``role`` says how frames use it:

- ``image``: one frame per message (the recording's omni camera);
- ``labels``: belongs to the image with the same stamp;
- ``side``: paired with the image nearest in time within the tolerance (odometry, scan, ...);
- ``record``: read on its own, not part of a frame (wall areas, detections, annotations).

The core streams fill the Frame's typed fields of the same name; a registered stream of role
``side`` lands in ``Frame.extra[name]`` (the Frame keeps typed fields for what the detector
and tracker read, and a mapping for what a user adds, so neither needs the other's edit).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any, Literal

from doorbench.data import messages as m
from doorbench.errors import DoorbenchError
from doorbench.records import Frame, Odometry, Scan

Role = Literal["image", "labels", "side", "record"]


@dataclass(frozen=True)
class Stream:
    """One sensor stream.

    ``decode(msg, stamp_ns)``: the record of a deserialised message (``stamp_ns`` is the
    header stamp, or the log time when the message has no header or a zero stamp).
    ``encode(frame_stamp_ns, value)``: (log stamp, message) to write a frame's value.
    ``accepts``: every ROS type the reader takes on this stream (default: ``type`` alone).
    """

    name: str
    topic: str
    type: str
    role: Role
    decode: Callable[[Any, int], Any] | None = None
    encode: Callable[[int, Any], tuple[int, Any]] | None = None
    accepts: tuple[str, ...] = ()

    @property
    def types(self) -> tuple[str, ...]:
        return self.accepts or (self.type,)


def _scan(msg: Any, stamp: int) -> Any:
    s = m.scan(msg)
    return Scan(stamp, s.angle_min, s.angle_increment, s.ranges, s.range_min, s.range_max)


CORE_STREAMS = (
    Stream(
        "image",
        "/omni/image/compressed",
        "sensor_msgs/msg/CompressedImage",
        "image",
        decode=lambda msg, _stamp: msg,  # pixels are decoded when the frame is released
        accepts=("sensor_msgs/msg/CompressedImage", "sensor_msgs/msg/Image"),
    ),
    Stream(
        "labels",
        "/doors/labels",
        "doorbench_msgs/msg/DoorLabels",
        "labels",
        decode=lambda msg, _stamp: m.frame_labels(msg)[1],
        encode=lambda t, labels: (t, m.labels_msg(t, labels)),
    ),
    Stream(
        "odom",
        "/odom",
        "nav_msgs/msg/Odometry",
        "side",
        decode=lambda msg, stamp: Odometry(stamp, m.pose2d(msg.pose.pose)),
        encode=lambda _t, odom: (odom.stamp_ns, m.odometry_msg(odom)),
    ),
    Stream(
        "scan",
        "/scan",
        "sensor_msgs/msg/LaserScan",
        "side",
        decode=_scan,
        encode=lambda _t, scan: (scan.stamp_ns, m.scan_msg(scan)),
    ),
    Stream(
        "ground_truth",
        "/ground_truth/pose",
        "geometry_msgs/msg/PoseStamped",
        "side",
        decode=lambda msg, _stamp: m.pose2d(msg.pose),
        encode=lambda t, pose: (t, m.pose_stamped_msg(t, pose)),
    ),
    Stream("areas", "/doors/areas", "doorbench_msgs/msg/WallAreas", "record"),
    Stream("detections", "/doors/detections", "doorbench_msgs/msg/DoorDetections", "record"),
    Stream("annotations", "/doors/annotations", "foxglove_msgs/msg/ImageAnnotations", "record"),
)

STREAMS: dict[str, Stream] = {s.name: s for s in CORE_STREAMS}
FRAME_FIELDS = tuple(f.name for f in fields(Frame) if f.name in STREAMS)  # Frame's typed ones


def register_stream(stream: Stream) -> Stream:
    """Add a sensor stream (role ``side`` or ``record``) for every reader and writer.

    The message type must be in :func:`doorbench.data.messages.typestore` (every ROS 2
    Humble type is; register others there first). A side stream needs ``decode`` and, to be
    written, ``encode``; its values appear in ``Frame.extra[stream.name]``.
    """
    if stream.name in STREAMS and STREAMS[stream.name] != stream:
        raise DoorbenchError(f"stream {stream.name!r} is already declared")
    if stream.role not in ("side", "record"):
        raise DoorbenchError(f"stream {stream.name!r}: only side or record streams can be added")
    if stream.role == "side" and stream.decode is None:
        raise DoorbenchError(f"stream {stream.name!r}: a side stream needs a decoder")
    for typename in stream.types:
        if typename not in m.typestore().types:
            raise DoorbenchError(f"stream {stream.name!r}: unknown message type {typename!r}")
    STREAMS[stream.name] = stream
    return stream


def frame_streams() -> list[Stream]:
    """Streams that make up frames, in writing order: image, labels, side streams."""
    return [s for s in STREAMS.values() if s.role != "record"]


def side_streams() -> list[Stream]:
    return [s for s in STREAMS.values() if s.role == "side"]


def frame_value(frame: Frame, name: str) -> Any:
    """The frame's value of stream ``name`` (None when it has none)."""
    return getattr(frame, name) if name in FRAME_FIELDS else frame.extra.get(name)


def stamp_of(msg: Any, log_time: int) -> int:
    """Header stamp of a message, or its log time when it has no header or a zero stamp."""
    header = getattr(msg, "header", None)
    return (m.time_ns(header.stamp) if header is not None else 0) or log_time
