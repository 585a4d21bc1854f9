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
open is not attempted.

traverse: "The robot traverses the door at constant velocity by centering itself with
respect to the continuously tracked door posts" (:func:`doorbench.track.servo.servo_command`);
"The Kalman filter is no longer applied".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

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

    def _find(self, views: Sequence[DoorView], id_: int | None) -> DoorView | None:
        return next((v for v in views if v.id == id_), None)

    def _ahead(self, views: Sequence[DoorView]) -> DoorView | None:
        """The nearest door ahead on the wanted side, with an estimate."""
        ahead = [
            (to_go(v.estimate), v)
            for v in views
            if v.estimate is not None
            and math.sin(door_bearing(v.estimate)) * self.side > 0
            and to_go(v.estimate) > -0.3
        ]
        return min(ahead, key=lambda gv: gv[0])[1] if ahead else None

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
            view = self._ahead(views)
            self.followed = view.id if view is not None else None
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
        left = wrap(self._turn_to - odom.theta)
        if abs(left) < 1e-6:
            self.phase = "check"
            return self._check(views, odom, check)
        limit = self.p.approach.turn_rate
        return 0.0, max(-limit, min(limit, left / self.p.frame_period))

    def _check(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        view = self._faced(views)
        det = view.detection if view is not None else None
        if view is not None and det is not None and all(det.post_present):
            self.verdict = check(det)
            if self.verdict == "open":
                self.phase, self.followed = "traverse", view.id
                return self._traverse(views, odom, check)
            self.phase, self.ended = "done", "refused"
            return 0.0, 0.0
        self._checks += 1
        if self._checks >= self.p.approach.check_frames:
            self.phase, self.ended = "done", "refused"
        return 0.0, 0.0

    def _traverse(
        self, views: Sequence[DoorView], odom: Pose2D, check: Callable[[Detection], str]
    ) -> tuple[float, float]:
        view = self._faced(views)
        servo = self.p.servo
        if view is None or view.bisector is None:
            return servo.forward_velocity, 0.0  # posts lost between frames: hold the heading
        self.followed = view.id
        b0, b1 = view.post_bearing
        assert b0 is not None and b1 is not None
        elevation = view.post_elevation or (0.0, 0.0)  # unknown: heading term only
        return servo_command((b0, b1), elevation, servo)
