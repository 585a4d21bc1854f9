"""ROS 2 message types of a recording and converters between them and :mod:`doorbench.records`.

rosbags' type store supplies the standard definitions (sensor_msgs, nav_msgs, geometry_msgs)
without a ROS installation; ``doorbench_msgs`` and ``foxglove_msgs`` come from the ``.msg``
files shipped inside the package (``doorbench/data/msg/<package>/msg``, package data of the
wheel), so the definitions users read are the ones the code uses.
"""

from __future__ import annotations

import math
from functools import cache
from importlib.resources import files
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from doorbench.label_rules import check_distractor, check_door, check_frame
from doorbench.records import (
    Detection,
    DistractorLabel,
    DoorLabel,
    FrameLabels,
    Odometry,
    Pose2D,
    Scan,
    Segment,
    WallArea,
    WallAreas,
)

CUSTOM_PACKAGES = ("doorbench_msgs", "foxglove_msgs")


@cache
def typestore() -> Typestore:
    """ROS 2 Humble store plus the doorbench and foxglove definitions shipped in the package."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    types: dict[str, Any] = {}
    for package in CUSTOM_PACKAGES:
        folder = files("doorbench.data").joinpath("msg", package, "msg")
        for entry in sorted(folder.iterdir(), key=lambda e: e.name):
            if entry.name.endswith(".msg"):
                name = f"{package}/msg/{entry.name.removesuffix('.msg')}"
                types.update(get_types_from_msg(entry.read_text(), name))
    store.register(types)
    return store


@cache
def schema_text(typename: str) -> str:
    """The ``ros2msg`` schema: the type's definition followed by its dependencies', as ROS 2
    writes them (so rosbags, ros2 bag and Foxglove can decode without the .msg files)."""
    return typestore().generate_msgdef(typename, ros_version=2)[0]


@cache
def recorded_typestore(definition: str, typename: str) -> Typestore:
    """A store that decodes ``typename`` by the ``ros2msg`` definition a recording carries,
    for recordings written with an older definition of a doorbench type than the package's
    (e.g. before a field was added): the ROS 2 store plus that definition and its
    dependencies as the recording gives them."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(definition, typename))
    return store


def serialize(message: Any, typename: str) -> bytes:
    return bytes(typestore().serialize_cdr(message, typename))


def deserialize(data: bytes | memoryview, typename: str) -> Any:
    return typestore().deserialize_cdr(data, typename)


def _cls(typename: str) -> Any:
    return typestore().types[typename]


# ---- time and header ------------------------------------------------------------------------
def time_msg(stamp_ns: int) -> Any:
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return _cls("builtin_interfaces/msg/Time")(sec=sec, nanosec=nanosec)


def time_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def header(stamp_ns: int, frame_id: str = "") -> Any:
    return _cls("std_msgs/msg/Header")(stamp=time_msg(stamp_ns), frame_id=frame_id)


# ---- poses ----------------------------------------------------------------------------------
def yaw_of(q: Any) -> float:
    """Yaw (rad) of a quaternion: rotation about z, as a planar robot uses it."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose_msg(pose: Pose2D) -> Any:
    point = _cls("geometry_msgs/msg/Point")(x=pose.x, y=pose.y, z=0.0)
    q = _cls("geometry_msgs/msg/Quaternion")(
        x=0.0, y=0.0, z=math.sin(pose.theta / 2.0), w=math.cos(pose.theta / 2.0)
    )
    return _cls("geometry_msgs/msg/Pose")(position=point, orientation=q)


def pose2d(pose: Any) -> Pose2D:
    return Pose2D(float(pose.position.x), float(pose.position.y), yaw_of(pose.orientation))


def pose_stamped_msg(stamp_ns: int, pose: Pose2D, frame_id: str = "map") -> Any:
    return _cls("geometry_msgs/msg/PoseStamped")(
        header=header(stamp_ns, frame_id), pose=pose_msg(pose)
    )


def odometry_msg(odom: Odometry) -> Any:
    cov = np.zeros(36, dtype=np.float64)
    pose = _cls("geometry_msgs/msg/PoseWithCovariance")(pose=pose_msg(odom.pose), covariance=cov)
    vec = _cls("geometry_msgs/msg/Vector3")
    twist = _cls("geometry_msgs/msg/Twist")(
        linear=vec(x=0.0, y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.0)
    )
    twist_cov = _cls("geometry_msgs/msg/TwistWithCovariance")(twist=twist, covariance=cov.copy())
    return _cls("nav_msgs/msg/Odometry")(
        header=header(odom.stamp_ns, "odom"), child_frame_id="base_link", pose=pose, twist=twist_cov
    )


def odometry(msg: Any) -> Odometry:
    return Odometry(time_ns(msg.header.stamp), pose2d(msg.pose.pose))


# ---- scans and images -----------------------------------------------------------------------
def scan_msg(scan: Scan) -> Any:
    ranges = np.asarray(scan.ranges, dtype=np.float32)
    return _cls("sensor_msgs/msg/LaserScan")(
        header=header(scan.stamp_ns, "base_scan"),
        angle_min=float(scan.angle_min),
        angle_max=float(scan.angle_min + scan.angle_increment * max(len(ranges) - 1, 0)),
        angle_increment=float(scan.angle_increment),
        time_increment=0.0,
        scan_time=0.0,
        range_min=float(scan.range_min),
        range_max=float(scan.range_max),
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )


def scan(msg: Any) -> Scan:
    return Scan(
        stamp_ns=time_ns(msg.header.stamp),
        angle_min=float(msg.angle_min),
        angle_increment=float(msg.angle_increment),
        ranges=np.asarray(msg.ranges, dtype=np.float64),
        range_min=float(msg.range_min),
        range_max=float(msg.range_max),
    )


def compressed_image_msg(stamp_ns: int, data: bytes, fmt: str) -> Any:
    return _cls("sensor_msgs/msg/CompressedImage")(
        header=header(stamp_ns, "omni_camera"), format=fmt, data=np.frombuffer(data, dtype=np.uint8)
    )


def image_msg(
    stamp_ns: int, data: np.ndarray, encoding: str, width: int, height: int, step: int
) -> Any:
    """A raw ``sensor_msgs/msg/Image`` (little-endian data, rows of ``step`` bytes)."""
    return _cls("sensor_msgs/msg/Image")(
        header=header(stamp_ns, "omni_camera"),
        height=height,
        width=width,
        encoding=encoding,
        is_bigendian=0,
        step=step,
        data=np.asarray(data, dtype=np.uint8).reshape(-1),
    )


# ---- labels ---------------------------------------------------------------------------------
def segment_msg(s: Segment) -> Any:
    return _cls("doorbench_msgs/msg/ImageSegment")(u0=s.u0, v0=s.v0, u1=s.u1, v1=s.v1)


def segment(m: Any) -> Segment:
    return Segment(float(m.u0), float(m.v0), float(m.u1), float(m.v1))


def _pair(values: Any, kind: type) -> tuple[Any, Any]:
    a, b = (kind(v) for v in values)
    return (a, b)


def door_label_msg(d: DoorLabel) -> Any:
    return _cls("doorbench_msgs/msg/DoorLabel")(
        id=d.id,
        post_bearing=np.array(d.post_bearing, dtype=np.float64),
        post_segment=[segment_msg(s) for s in d.post_segment],
        post_visible=np.array(d.post_visible, dtype=bool),
        post_double=np.array([bool(x) for x in d.post_double], dtype=bool),  # unknown: false
        lintel_bearing=d.lintel_bearing,
        lintel_segment=segment_msg(d.lintel_segment),
        lintel_visible=d.lintel_visible,
        lintel_double=bool(d.lintel_double),
        double_door=bool(d.double_door),
        pattern=d.pattern,
        state=d.state or "",
        open_angle=_nan_unknown(d.open_angle),
        distance=_nan_unknown(d.distance),
        width=d.width,
        contrast=_nan_unknown(d.contrast),
        occlusion=d.occlusion,
        occluded_by=d.occluded_by,
        robot_x=d.robot_in_door.x,
        robot_y=d.robot_in_door.y,
        robot_theta=d.robot_in_door.theta,
        robot_side=ROBOT_SIDES[d.robot_inside],
    )


# DoorLabel.msg's robot_side, by the record's robot_inside
ROBOT_SIDES = {True: "inside", False: "outside", None: ""}


def _robot_inside(m: Any, where: str) -> bool | None:
    """The record's robot_inside from a message's robot_side ('' in recordings written before
    the field existed, whose definition lacks it)."""
    side = getattr(m, "robot_side", "")
    inside = {v: k for k, v in ROBOT_SIDES.items()}
    if side not in inside:
        raise ValueError(f"{where}.robot_side: {side!r} is not one of inside, outside or ''")
    return inside[side]


def _nan_unknown(v: float | None) -> float:
    """The message's convention for an unknown number: NaN."""
    return math.nan if v is None else v


def _known(v: float) -> float | None:
    return None if math.isnan(v) else v


def door_label(m: Any, where: str = "door") -> DoorLabel:
    """A door label message as a record; NaN numbers and an empty state are unknown (None).
    Values no door can have raise ValueError naming the field (:func:`check_door`)."""
    door = DoorLabel(
        id=m.id,
        post_bearing=_pair(m.post_bearing, float),
        post_segment=(segment(m.post_segment[0]), segment(m.post_segment[1])),
        post_visible=_pair(m.post_visible, bool),
        post_double=_pair(m.post_double, bool),
        lintel_bearing=float(m.lintel_bearing),
        lintel_segment=segment(m.lintel_segment),
        lintel_visible=bool(m.lintel_visible),
        lintel_double=bool(m.lintel_double),
        double_door=bool(m.double_door),
        pattern=m.pattern,
        state=m.state or None,
        open_angle=_known(float(m.open_angle)),
        distance=_known(float(m.distance)),
        width=float(m.width),
        contrast=_known(float(m.contrast)),
        occlusion=float(m.occlusion),
        occluded_by=m.occluded_by,
        robot_in_door=Pose2D(float(m.robot_x), float(m.robot_y), float(m.robot_theta)),
        robot_inside=_robot_inside(m, where),
    )
    check_door(door, where)
    return door


def distractor_msg(d: DistractorLabel) -> Any:
    return _cls("doorbench_msgs/msg/DistractorLabel")(
        id=d.id, cls=d.cls, bearing=np.array(d.bearing, dtype=np.float64), distance=d.distance
    )


def distractor(m: Any, where: str = "distractor") -> DistractorLabel:
    d = DistractorLabel(
        id=m.id, cls=m.cls, bearing=_pair(m.bearing, float), distance=float(m.distance)
    )
    check_distractor(d, where)
    return d


def labels_msg(stamp_ns: int, labels: FrameLabels) -> Any:
    return _cls("doorbench_msgs/msg/DoorLabels")(
        header=header(stamp_ns, "omni_camera"),
        sequence=labels.sequence,
        pass_index=labels.pass_index,
        doors=[door_label_msg(d) for d in labels.doors],
        distractors=[distractor_msg(d) for d in labels.distractors],
    )


def frame_labels(m: Any) -> tuple[int, FrameLabels]:
    """(image stamp, labels) of a ``DoorLabels`` message; ValueError names a bad field."""
    doors = tuple(door_label(d, f"doors[{i}]") for i, d in enumerate(m.doors))
    stamp = time_ns(m.header.stamp)
    labels = FrameLabels(
        doors=doors,
        distractors=tuple(distractor(d, f"distractors[{i}]") for i, d in enumerate(m.distractors)),
        sequence=m.sequence,
        pass_index=int(m.pass_index),
    )
    check_frame(labels, stamp, "labels")
    return stamp, labels


# ---- wall areas and detections -------------------------------------------------------------
def areas_msg(areas: WallAreas) -> Any:
    area = _cls("doorbench_msgs/msg/WallArea")
    return _cls("doorbench_msgs/msg/WallAreas")(
        header=header(areas.stamp_ns, "map"),
        sequence=areas.sequence,
        pass_index=areas.pass_index,
        areas=[
            area(
                id=a.id,
                x0=a.x0,
                y0=a.y0,
                x1=a.x1,
                y1=a.y1,
                width=a.width,
                depth=a.depth,
                is_door=a.is_door,
                door_id=a.door_id,
                state=a.state,
                frames=a.frames,
                knob=a.knob,
            )
            for a in areas.areas
        ],
    )


def wall_areas(m: Any) -> WallAreas:
    return WallAreas(
        stamp_ns=time_ns(m.header.stamp),
        sequence=m.sequence,
        pass_index=int(m.pass_index),
        areas=tuple(
            WallArea(
                id=a.id,
                x0=float(a.x0),
                y0=float(a.y0),
                x1=float(a.x1),
                y1=float(a.y1),
                width=float(a.width),
                depth=float(a.depth),
                is_door=bool(a.is_door),
                door_id=a.door_id,
                state=a.state,
                frames=int(a.frames),
                knob=bool(a.knob),
            )
            for a in m.areas
        ),
    )


def detection_msg(d: Detection) -> Any:
    return _cls("doorbench_msgs/msg/DoorDetection")(
        pattern=d.pattern,
        post_present=np.array(d.post_present, dtype=bool),
        post_bearing=np.array(d.post_bearing, dtype=np.float64),
        post_segment=[segment_msg(s) for s in d.post_segment],
        post_double=np.array(d.post_double, dtype=bool),
        has_lintel=d.has_lintel,
        lintel_segment=segment_msg(d.lintel_segment),
        lintel_double=d.lintel_double,
        score=d.score,
        state=d.state,
    )


def detection(m: Any) -> Detection:
    return Detection(
        pattern=m.pattern,
        post_present=_pair(m.post_present, bool),
        post_bearing=_pair(m.post_bearing, float),
        post_segment=(segment(m.post_segment[0]), segment(m.post_segment[1])),
        post_double=_pair(m.post_double, bool),
        has_lintel=bool(m.has_lintel),
        lintel_segment=segment(m.lintel_segment),
        lintel_double=bool(m.lintel_double),
        score=float(m.score),
        state=m.state,
    )


def detections_msg(stamp_ns: int, detections: list[Detection], detector: str) -> Any:
    return _cls("doorbench_msgs/msg/DoorDetections")(
        header=header(stamp_ns, "omni_camera"),
        detector=detector,
        detections=[detection_msg(d) for d in detections],
    )


def detections(m: Any) -> tuple[int, str, list[Detection]]:
    return time_ns(m.header.stamp), m.detector, [detection(d) for d in m.detections]
