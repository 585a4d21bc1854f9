"""In-memory records that flow through doorbench: frames, labels, detections.

They mirror the ``doorbench_msgs`` definitions (``doorbench/data/msg/doorbench_msgs/msg``)
field for field, so the data layer converts them one to one and the pure core (camera, detect,
track, bayes, evaluate) never touches a file. Angles are radians, lengths metres, image coordinates
pixels (u right, v down). Bearings are in the robot frame, counter-clockwise from forward.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

PATTERNS = "abcdefghij"
DOOR_STATES = ("closed", "open", "ajar")
# Posada §4's door-like objects: pillars, cabinets, shelves, frames; people in front of doors
POSADA_CLASSES = ("pillar", "cabinet", "shelf", "picture", "poster", "window", "person")
# what misled the detector in real buildings (issue #15): objects a world places ...
PLACED_CONFUSERS = ("furniture", "rug", "sign", "handrail", "equipment")
# ... and lines the building itself makes, which the simulator's labeller finds in its geometry
GEOMETRY_CONFUSERS = ("wall-ceiling", "room-corner", "glass-mullion", "floorboard")
DISTRACTOR_CLASSES = POSADA_CLASSES + PLACED_CONFUSERS + GEOMETRY_CONFUSERS
# classes that stretch across much of the view (a rug the robot stands on surrounds it): a
# false door on them is blamed on them only when nothing narrower, and no door, explains it
BROAD_CLASSES = ("wall-ceiling", "floorboard", "rug")


@dataclass(frozen=True)
class Segment:
    """An image segment (u0, v0) -> (u1, v1); for a post, end 0 is the top."""

    u0: float = 0.0
    v0: float = 0.0
    u1: float = 0.0
    v1: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([[self.u0, self.v0], [self.u1, self.v1]], dtype=float)


@dataclass(frozen=True)
class Pose2D:
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0


@dataclass(frozen=True)
class DoorLabel:
    """Ground truth of one door in one frame (see ``DoorLabel.msg`` for each field).

    ``None`` is "unknown" (a person could not tell): the double-ness of each part, the state,
    the open angle, the distance and the contrast. A metric that needs such a field counts only
    the doors where it is known and says how many were not (``labels/README.md``).
    """

    id: str
    post_bearing: tuple[float, float]
    post_segment: tuple[Segment, Segment] = (Segment(), Segment())
    post_visible: tuple[bool, bool] = (True, True)
    post_double: tuple[bool | None, bool | None] = (False, False)
    lintel_bearing: float = 0.0
    lintel_segment: Segment = Segment()
    lintel_visible: bool = True
    lintel_double: bool | None = False
    double_door: bool | None = False
    pattern: str = ""  # 'a'..'j' or '' when nothing detectable is visible
    state: str | None = "closed"
    open_angle: float | None = 0.0
    distance: float | None = 0.0
    width: float = 0.0
    contrast: float | None = 1.0
    occlusion: float = 0.0
    occluded_by: str = ""
    robot_in_door: Pose2D = Pose2D()
    robot_inside: bool | None = None  # robot inside the door's room (seen from the room side)

    @property
    def detectable(self) -> bool:
        """A door counts as a miss only if a perfect extractor would see some pattern."""
        return self.pattern != ""


@dataclass(frozen=True)
class DistractorLabel:
    id: str
    cls: str
    bearing: tuple[float, float]
    distance: float = 0.0


@dataclass(frozen=True)
class FrameLabels:
    doors: tuple[DoorLabel, ...] = ()
    distractors: tuple[DistractorLabel, ...] = ()
    sequence: str = ""
    pass_index: int = 0


@dataclass(frozen=True)
class WallArea:
    """One wall area between two vertical lines, world frame, with its truth (Lee §2)."""

    id: str
    x0: float
    y0: float
    x1: float
    y1: float
    width: float
    depth: float
    is_door: bool
    door_id: str = ""
    state: str = ""
    frames: int = 0
    knob: bool = False


@dataclass(frozen=True)
class WallAreas:
    stamp_ns: int
    sequence: str
    pass_index: int
    areas: tuple[WallArea, ...]


@dataclass(frozen=True)
class Detection:
    """One door found in one frame by a detector (see ``DoorDetection.msg``)."""

    pattern: str
    post_present: tuple[bool, bool]
    post_bearing: tuple[float, float]
    post_segment: tuple[Segment, Segment] = (Segment(), Segment())
    post_double: tuple[bool, bool] = (False, False)
    has_lintel: bool = False
    lintel_segment: Segment = Segment()
    lintel_double: bool = False
    score: float = 1.0
    state: str = ""


@dataclass(frozen=True)
class Odometry:
    """Wheel odometry pose (odom frame) as the robot measured it."""

    stamp_ns: int
    pose: Pose2D


@dataclass(frozen=True)
class Scan:
    """A planar range scan (``sensor_msgs/LaserScan`` semantics; NaN or inf for no return)."""

    stamp_ns: int
    angle_min: float
    angle_increment: float
    ranges: np.ndarray
    range_min: float = 0.0
    range_max: float = 30.0

    def angles(self) -> np.ndarray:
        return self.angle_min + self.angle_increment * np.arange(len(self.ranges))


@dataclass
class Frame:
    """One omni image with what was recorded near it in time.

    ``odom``/``scan``/``ground_truth`` are ``None`` when the recording has none within the
    reader's tolerance; ``flags`` then says why (e.g. ``"no-odom-within-tolerance"``).
    ``extra``: values of streams registered beyond these (``doorbench.data.streams``), by
    stream name.
    """

    index: int
    stamp_ns: int
    image: np.ndarray  # grey or BGR uint8
    labels: FrameLabels | None = None
    odom: Odometry | None = None
    scan: Scan | None = None
    ground_truth: Pose2D | None = None
    flags: tuple[str, ...] = field(default_factory=tuple)
    extra: Mapping[str, Any] = field(default_factory=dict)
