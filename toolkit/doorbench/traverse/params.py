"""Parameters of the closed loop: one frozen object per part, one composite for ``--params``.

Posada §3.2 gives the behaviour (drive along the corridor, stop level with the door centre,
turn 90°, check the door is open, traverse at constant velocity keeping the posts
symmetric) but none of its numbers; the defaults below say where each comes from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from doorbench.detect.pipeline import DetectorParams
from doorbench.sim.labels import LabelParams
from doorbench.sim.odometry import OdometryParams
from doorbench.sim.rangefinder import RangeFinderParams
from doorbench.sim.render import RenderParams
from doorbench.track.ekf import EkfParams
from doorbench.track.servo import ServoParams
from doorbench.track.state import DoorStateParams
from doorbench.track.tracker import TrackerParams

Perception = Literal["detector", "oracle"]
PERCEPTIONS: tuple[Perception, ...] = ("detector", "oracle")


@dataclass(frozen=True)
class RobotParams:
    """The footprint of a Pioneer 3-DX, Posada's robot (Adept MobileRobots' P3-DX data sheet:
    455 mm long, 381 mm wide, 237 mm tall), a rectangle centred on the robot pose."""

    length: float = 0.455  # m, P3-DX data sheet
    width: float = 0.381  # m, P3-DX data sheet
    height: float = 0.237  # m, P3-DX data sheet: faces starting above it are not hit
    min_face: float = 0.02  # m: faces ending below this (a leaf's floor gap) are not hit

    def __post_init__(self) -> None:
        if min(self.length, self.width, self.height) <= 0:
            raise ValueError("length, width and height must be positive")


@dataclass(frozen=True)
class ApproachParams:
    """Drive along the corridor until level with the door centre (from the EKF), stop, turn
    90° towards the door (Posada §3.2), then check it is open."""

    speed: float = 0.4  # m/s, a Pioneer 3DX cruising (sim.scenarios.ScenarioParams)
    turn_rate_deg: float = 30.0  # deg/s on the spot (sim.scenarios.ScenarioParams)
    # "motion parallel to the corridor" (§3.2): turn rate per rad of odometry heading off
    # the corridor's direction (1/s; ours).
    heading_gain: float = 0.5
    max_turn_rate_deg: float = 15.0  # deg/s while driving (ours)
    # Stop "level with the door centre" (§3.2) once the EKF's distance to go is below this
    # (m; ours: a frame's travel at 10 Hz is 4 cm).
    stop_tolerance: float = 0.01
    give_up_m: float = 4.5  # m driven without reaching a door: the door was missed (ours)
    check_frames: int = 5  # frames to get an open/closed verdict after the turn (ours)

    def __post_init__(self) -> None:
        if self.speed <= 0 or self.turn_rate_deg <= 0 or self.max_turn_rate_deg <= 0:
            raise ValueError("speed and turn rates must be positive")
        if self.heading_gain < 0 or self.give_up_m <= 0 or self.check_frames < 1:
            raise ValueError("heading_gain >= 0, give_up_m > 0 and check_frames >= 1 required")

    @property
    def turn_rate(self) -> float:
        return math.radians(self.turn_rate_deg)

    @property
    def max_turn_rate(self) -> float:
        return math.radians(self.max_turn_rate_deg)


@dataclass(frozen=True)
class FollowParams:
    """Which door hypothesis the robot follows, and how it keeps the door's posts once the
    EKF is no longer applied (Posada §3.2: traversal "by centering itself with respect to the
    continuously tracked door posts"; "The Kalman filter is no longer applied as the depth
    information becomes unreliable at close range")."""

    # Doors to pass are in the corridor's side walls: a hypothesis whose EKF door line is
    # more than this off the corridor's direction (e.g. the corridor's end wall, whose two
    # corners and ceiling edge make a door-like frame) is not followed (deg; ours).
    wall_parallel_deg: float = 30.0
    # The posts, once placed on the EKF's door line, are carried by odometry; a detected post
    # within this of a carried one (deg) is that post (ours: the tracker's gate_deg).
    post_gate_deg: float = 8.0
    # A post is placed (bearing ray met with the EKF's door line) only when the ray crosses
    # the line at least this steeply (deg; ours): a grazing ray places it badly.
    min_crossing_deg: float = 20.0

    def __post_init__(self) -> None:
        if not 0.0 < self.wall_parallel_deg <= 90.0:
            raise ValueError("wall_parallel_deg must be in (0, 90]")
        if not 0.0 < self.post_gate_deg < 90.0 or not 0.0 < self.min_crossing_deg < 90.0:
            raise ValueError("post_gate_deg and min_crossing_deg must be in (0, 90)")

    @property
    def post_gate(self) -> float:
        return math.radians(self.post_gate_deg)


@dataclass(frozen=True)
class PassParams:
    """When the traversal is over (judged from the true pose: the evaluator's, not the
    robot's) and when it has failed."""

    # The robot has passed once its whole footprint is this far beyond the leaf plane (m).
    beyond_m: float = 0.1
    timeout_s: float = 15.0  # traversal longer than this: the servo did not get through
    ekf_off_m: float = 0.25  # a failed traversal that started this far off the centre: EKF off

    def __post_init__(self) -> None:
        if self.beyond_m < 0 or self.timeout_s <= 0 or self.ekf_off_m <= 0:
            raise ValueError("beyond_m >= 0, timeout_s > 0 and ekf_off_m > 0 required")


@dataclass(frozen=True)
class EpisodeParams:
    """How episodes are drawn (the variety Posada §4 names: doors, illumination, directions
    of approach; a person occluding the door during the approach, Fig. 5 B)."""

    start_distance: tuple[float, float] = (1.0, 3.0)  # m before the door centre (§3.2: 2-3)
    lateral_offset: float = 0.2  # m, at most, off the corridor midline
    heading_deg: float = 8.0  # deg, at most, off the corridor direction
    single_width: tuple[float, float] = (0.7, 1.0)  # m
    double_width: tuple[float, float] = (1.2, 1.8)  # m
    double_share: float = 0.3
    closed_share: float = 0.15
    ajar_share: float = 0.1
    low_contrast_share: float = 0.25  # cases nearly the wall's colour
    person_share: float = 0.25  # a person in front of the door for part of the approach
    second_door_share: float = 0.5  # another door further along the same wall

    def __post_init__(self) -> None:
        shares = (
            self.double_share,
            self.closed_share,
            self.ajar_share,
            self.low_contrast_share,
            self.person_share,
            self.second_door_share,
        )
        if any(not 0.0 <= s <= 1.0 for s in shares) or self.closed_share + self.ajar_share > 1:
            raise ValueError("shares must be in [0, 1] (closed + ajar at most 1)")
        if not 0.0 < self.start_distance[0] <= self.start_distance[1]:
            raise ValueError("start_distance must be (low, high) with 0 < low <= high")


@dataclass(frozen=True)
class TraverseParams:
    """Everything ``doorbench traverse --params`` can set."""

    detector: DetectorParams = field(default_factory=DetectorParams)  # Posada §2
    tracker: TrackerParams = field(default_factory=TrackerParams)  # Posada §3.1, §4
    ekf: EkfParams = field(default_factory=EkfParams)  # Posada §3.1
    state: DoorStateParams = field(default_factory=DoorStateParams)  # Posada §3.2
    servo: ServoParams = field(default_factory=ServoParams)  # Posada §3.2
    approach: ApproachParams = field(default_factory=ApproachParams)  # Posada §3.2
    follow: FollowParams = field(default_factory=FollowParams)  # Posada §3.2
    passing: PassParams = field(default_factory=PassParams)
    robot: RobotParams = field(default_factory=RobotParams)  # Posada §4: a Pioneer 3-DX
    episodes: EpisodeParams = field(default_factory=EpisodeParams)  # Posada §4
    odometry: OdometryParams = field(default_factory=OdometryParams)
    render: RenderParams = field(default_factory=RenderParams)
    rangefinder: RangeFinderParams = field(default_factory=RangeFinderParams)
    labels: LabelParams = field(default_factory=LabelParams)
    # s between frames: the simulator's 10 Hz camera (sim.scenarios.ScenarioParams). Posada
    # §4's detector runs at 20 Hz; 10 Hz halves the rendering and is what the simulated
    # datasets use.
    frame_period: float = 0.1
    jpeg_quality: int = 90  # the recordings' JPEG quality (sim.simulate.SimParams)

    def __post_init__(self) -> None:
        if not 0.0 < self.frame_period <= 1.0:
            raise ValueError("frame_period must be in (0, 1] s")
        if not 1 <= self.jpeg_quality <= 100:
            raise ValueError("jpeg_quality must be in 1..100")
