"""Posada §3.2's door passing as a state machine, one command per frame.

approach: "The door is tracked continuously by means of the Kalman filter while the robot
continues its motion parallel to the corridor. The robot stops once it is located laterally
with respect to the door center." Parallel to the corridor: the robot steers its odometry
heading to the corridor's direction, which it is given in its odometry frame (the corridor
following §4 assumes: "our ... navigation scheme guides the robot to the vicinity of the
door"; the EKF's heading, with Posada's sigma_theta^2 = 0.5 rad^2, is too loose to steer
by). It stops where the EKF's robot pose in the door frame (eq. 8) has x_D = 0, following
the nearest door ahead on the side it was sent to.

turn: "At this instance it executes a 90° turn towards the door" (by odometry).

check: "Before initiating the traversal the open door state is verified from a single image
and a sonar scan as a failsafe" (:func:`doorbench.track.state.door_state`); a door not found
open is not attempted. The region checked is between the posts of this frame's detection of
the followed door; if none has both posts within ``ApproachParams.check_frames`` frames (at
close range the lintel may leave the detector's band), between the posts carried by
odometry (below).

traverse: "The robot traverses the door at constant velocity by centering itself with
respect to the continuously tracked door posts" (:func:`doorbench.track.servo.servo_command`);
"The Kalman filter is no longer applied". The posts are kept as points in the odometry frame:
placed where the bearing rays meet the door line of the EKF's last estimate before the
traversal (:func:`door_line`, :func:`on_line`), carried by odometry from frame to frame, and
re-placed on that line whenever a detected post falls within ``FollowParams.post_gate_deg``
of a carried one. So a door whose detections drop out at close range (posts leaving the
image's band, a leaf's edge taken for a post) is still servoed on, and a hypothesis that is
not the door (another door, a leaf edge between the posts) is not switched to.

Only doors in the corridor's side walls are followed (``FollowParams.wall_parallel_deg``):
the corridor's end wall, two corners and a ceiling edge, is door-like and is seen behind the
robot from the start.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from doorbench.records import Detection, Pose2D
from doorbench.track.motion import wrap
from doorbench.track.servo import servo_command
from doorbench.traverse.params import TraverseParams

PHASES = ("approach", "turn", "check", "traverse", "done")
FACING = math.radians(45.0)  # a door whose posts' bisector is within this is the one faced


@dataclass(frozen=True)
class DoorView:
    """What the robot knows of one door hypothesis in one frame."""

    id: int
    post_bearing: tuple[float | None, float | None]  # robot frame, post 0 -> 1 CCW
    post_elevation: tuple[float, float] | None  # of the posts' tops, when both are seen
    estimate: Pose2D | None  # robot pose in the door frame (EKF, eq. 8; or the truth)
    detection: Detection | None  # this frame's detection of it (for the open-state check)

    @property
    def bisector(self) -> float | None:
        b0, b1 = self.post_bearing
        if b0 is None or b1 is None:
            return None
        return math.atan2(math.sin(b0) + math.sin(b1), math.cos(b0) + math.cos(b1))


def door_bearing(estimate: Pose2D) -> float:
    """Bearing (robot frame) of the door centre, from the robot pose in the door frame."""
    x, y, th = estimate.x, estimate.y, estimate.theta
    c, s = math.cos(th), math.sin(th)
    return math.atan2(-(-s * x + c * y), -(c * x + s * y))


def to_go(estimate: Pose2D) -> float:
    """Distance (m) along the wall still to drive until level with the door centre."""
    return -estimate.x if math.cos(estimate.theta) >= 0 else estimate.x


def door_line(estimate: Pose2D, odom: Pose2D) -> tuple[np.ndarray, float]:
    """The door centre (odometry frame) and the direction of x_D there (rad), from the robot
    pose in the door frame (eq. 8) and the odometry pose of the same frame."""
    c, s = math.cos(estimate.theta), math.sin(estimate.theta)
    rel = (-(c * estimate.x + s * estimate.y), s * estimate.x - c * estimate.y)
    co, so = math.cos(odom.theta), math.sin(odom.theta)
    centre = np.array([odom.x + co * rel[0] - so * rel[1], odom.y + so * rel[0] + co * rel[1]])
    return centre, wrap(odom.theta - estimate.theta)


def on_line(
    odom: Pose2D, bearing: float, line: tuple[np.ndarray, float], min_crossing: float
) -> np.ndarray | None:
    """Where the ray of ``bearing`` (robot frame) meets the door line (odometry frame); None
    if it crosses the line at less than ``min_crossing`` (rad) or meets it behind."""
    a = odom.theta + bearing
    r = np.array([math.cos(a), math.sin(a)])
    u = np.array([math.cos(line[1]), math.sin(line[1])])
    if abs(r[0] * u[1] - r[1] * u[0]) < math.sin(min_crossing):
        return None
    k, _ = np.linalg.solve(np.column_stack([r, -u]), line[0] - np.array([odom.x, odom.y]))
    return np.array([odom.x, odom.y]) + k * r if k > 0 else None


def bearing_to(odom: Pose2D, point: np.ndarray) -> float:
    """Bearing (robot frame) of an odometry-frame point."""
    return wrap(math.atan2(point[1] - odom.y, point[0] - odom.x) - odom.theta)


class Controller:
    """One episode's behaviour; :meth:`step` gives (v m/s, turn rate rad/s) for a frame."""

    def __init__(
        self, params: TraverseParams, side: str, corridor: float = 0.0, phase: str = "approach"
    ):
        if phase not in ("approach", "check"):
            raise ValueError(f"start phase {phase!r}: expected 'approach' or 'check'")
        self.p = params
        self.corridor = corridor  # the corridor's direction in the odometry frame (rad)
        self.side = 1.0 if side == "left" else -1.0
        self.phase = phase
        self.followed: int | None = None
        self.verdict = ""  # the open-state check's verdict
        self.ended = ""  # 'refused' | 'gave-up' once the phase is 'done'
        self.stop_estimate: Pose2D | None = None  # the followed door's estimate at the stop
        self._start: Pose2D | None = None
        self._driven = 0.0
        self._last: Pose2D | None = None
        self._turn_to: float | None = None
        self._checks = 0
        self._line: tuple[np.ndarray, float] | None = None  # the followed door's, odom frame
        self._posts: list[np.ndarray | None] = [None, None]  # its posts, odom frame

    def _find(self, views: Sequence[DoorView], id_: int | None) -> DoorView | None:
        return next((v for v in views if v.id == id_), None)

    def _ahead(self, views: Sequence[DoorView], odom: Pose2D) -> DoorView | None:
        """The nearest door ahead on the wanted side, in a side wall, with an estimate."""
        parallel = math.sin(math.radians(self.p.follow.wall_parallel_deg))
        ahead = [
            (to_go(v.estimate), v)
            for v in views
            if v.estimate is not None
            and math.sin(door_bearing(v.estimate)) * self.side > 0
            and to_go(v.estimate) > -0.3
            and abs(math.sin(door_line(v.estimate, odom)[1] - self.corridor)) <= parallel
        ]
        return min(ahead, key=lambda gv: gv[0])[1] if ahead else None

    def _remember(self, view: DoorView | None, odom: Pose2D) -> None:
        """Place the followed door's posts on its EKF door line (before the traversal)."""
        if view is None:
            return
        if view.estimate is not None and self.phase != "traverse":
            self._line = door_line(view.estimate, odom)
        det = view.detection
        if self._line is None or det is None or not all(det.post_present):
            return
        for slot, b in enumerate(view.post_bearing):
            if b is not None:
                at = on_line(odom, b, self._line, math.radians(self.p.follow.min_crossing_deg))
                self._posts[slot] = at if at is not None else self._posts[slot]

    def _carried(self, odom: Pose2D) -> tuple[float, float] | None:
        """The followed door's posts' bearings, carried by odometry (None: not placed)."""
        p0, p1 = self._posts
        if p0 is None or p1 is None:
            return None
        return bearing_to(odom, p0), bearing_to(odom, p1)

    def _measured(self, views: Sequence[DoorView], carried: tuple[float, float]) -> DoorView | None:
        """The view detected this frame whose two posts are nearest the carried ones, within
        the gate."""
        gate = self.p.follow.post_gate
        best, best_err = None, gate
        for v in views:
            det, (b0, b1) = v.detection, v.post_bearing
            if det is None or not all(det.post_present) or b0 is None or b1 is None:
                continue
            err = max(abs(wrap(b0 - carried[0])), abs(wrap(b1 - carried[1])))
            if err <= best_err:
                best, best_err = v, err
        return best

    def _faced(self, views: Sequence[DoorView]) -> DoorView | None:
        """The followed door, or else the one straight ahead (re-found after the turn)."""
        view = self._find(views, self.followed)
        if view is not None and view.bisector is not None:
            return view
        faced = [v for v in views if v.bisector is not None and abs(v.bisector) < FACING]
        return min(faced, key=lambda v: abs(v.bisector or 0.0), default=None)

    def step(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        if self._last is not None:
            self._driven += math.hypot(odom.x - self._last.x, odom.y - self._last.y)
        self._last = odom
        handler = {
            "approach": self._approach,
            "turn": self._turn,
            "check": self._check,
            "traverse": self._traverse,
        }.get(self.phase)
        return handler(views, odom, check) if handler else (0.0, 0.0)

    def _approach(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        a, dt = self.p.approach, self.p.frame_period
        view = self._find(views, self.followed)
        if view is None or view.estimate is None:
            view = self._ahead(views, odom)
            self.followed = view.id if view is not None else None
        self._remember(view, odom)
        if self._driven > a.give_up_m:
            self.phase, self.ended = "done", "gave-up"
            return 0.0, 0.0
        rate = -a.heading_gain * wrap(odom.theta - self.corridor)
        rate = max(-a.max_turn_rate, min(a.max_turn_rate, rate))
        if view is None or view.estimate is None:
            return a.speed, rate
        est = view.estimate
        remaining = to_go(est)
        if remaining <= a.stop_tolerance:
            self.phase, self.stop_estimate = "turn", est
            towards = 1.0 if wrap(math.pi / 2 - est.theta) > 0 else -1.0
            self._turn_to = odom.theta + towards * math.pi / 2
            return 0.0, 0.0
        speed = min(a.speed, remaining / (max(abs(math.cos(est.theta)), 0.5) * dt))
        return speed, rate

    def _turn(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        assert self._turn_to is not None
        self._remember(self._find(views, self.followed), odom)
        left = wrap(self._turn_to - odom.theta)
        if abs(left) < 1e-6:
            self.phase = "check"
            return self._check(views, odom, check)
        limit = self.p.approach.turn_rate
        return 0.0, max(-limit, min(limit, left / self.p.frame_period))

    def _check(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        carried = self._carried(odom)
        view = (self._measured(views, carried) if carried else None) or self._faced(views)
        det = view.detection if view is not None else None
        if view is not None and det is not None and all(det.post_present):
            self._remember(view, odom)
            self.verdict = check(det)
            if self.verdict == "open":
                self.phase, self.followed = "traverse", view.id
                return self._traverse(views, odom, check)
            self.phase, self.ended = "done", "refused"
            return 0.0, 0.0
        self._checks += 1
        if self._checks >= self.p.approach.check_frames:
            if carried is not None:  # no detection of both posts: check between the carried
                self.verdict = check(Detection("carried", (True, True), carried))
                if self.verdict == "open":
                    self.phase = "traverse"
                    return self._traverse(views, odom, check)
            self.phase, self.ended = "done", "refused"
        return 0.0, 0.0

    def _traverse(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        servo = self.p.servo
        carried = self._carried(odom)
        view = self._measured(views, carried) if carried else self._faced(views)
        if view is not None and view.bisector is not None:
            self.followed = view.id
            self._remember(view, odom)
            b0, b1 = view.post_bearing
            assert b0 is not None and b1 is not None
            bearings = (b0, b1)
            elevation = view.post_elevation or (0.0, 0.0)  # unknown: heading term only
        elif carried is not None:  # not detected this frame: the posts carried by odometry
            bearings, elevation = carried, (0.0, 0.0)
        else:
            return servo.forward_velocity, 0.0  # posts lost between frames: hold the heading
        return servo_command(bearings, elevation, servo)
