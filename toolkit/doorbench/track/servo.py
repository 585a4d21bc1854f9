"""The door-traversal visual servo of Posada §3.2, as a pure control law.

§3.2: "The robot traverses the door at constant velocity by centering itself with respect to
the continuously tracked door posts. The visual servoing controls the robots turn rate such
both door posts remain equilateral in the omnidirectional view"; §4: the posts "form an
equilateral triangle with the image center". We read the triangle (image centre, post 0,
post 1) as isosceles about the heading, which gives two image errors that are zero exactly
when the robot is on the door's centreline heading through the door:

* heading error: the bearing of the posts' bisector (the triangle's axis), wanted at 0;
* symmetry error: the difference of the two posts' elevations at the same height (e.g. their
  tops; ``Camera.elevation`` of the post end pixels), i.e. of their image radii, wanted
  at 0 (equal sides: the robot is equidistant from the posts).

The paper gives no gains; the defaults below are ours (tested in closed loop by
``doorbench traverse``). No EKF and no range data are used, as in §3.2. Once both posts are
abeam (beyond ``abeam_deg`` either side) the robot is in the doorway: the bisector there
flips to behind the robot, so the turn rate is held at zero until it is through (ours; the
paper does not say what happens between the posts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ServoParams:
    forward_velocity: float = 0.3  # m/s, constant during traversal (Posada §3.2; value ours)
    heading_gain: float = 1.0  # turn rate per rad of bisector bearing (1/s; ours)
    symmetry_gain: float = 2.0  # turn rate per rad of elevation difference (1/s; ours)
    max_turn_rate: float = 1.0  # rad/s (ours)
    abeam_deg: float = 75.0  # both posts beyond this bearing: in the doorway, hold the heading

    def __post_init__(self) -> None:
        if self.forward_velocity <= 0 or self.max_turn_rate <= 0:
            raise ValueError("forward_velocity and max_turn_rate must be positive")
        if self.heading_gain < 0 or self.symmetry_gain < 0:
            raise ValueError("gains must be >= 0")
        if not 0.0 < self.abeam_deg < 180.0:
            raise ValueError("abeam_deg must be in (0, 180)")


def servo_errors(
    post_bearing: tuple[float, float], post_elevation: tuple[float, float]
) -> tuple[float, float]:
    """(heading error, symmetry error) in rad; posts in the labels' order (post 0 -> post 1
    counter-clockwise, so post 0 is on the right when facing the door)."""
    b0, b1 = post_bearing
    heading = math.atan2(math.sin(b0) + math.sin(b1), math.cos(b0) + math.cos(b1))
    return heading, post_elevation[1] - post_elevation[0]


def servo_command(
    post_bearing: tuple[float, float],
    post_elevation: tuple[float, float],
    params: ServoParams | None = None,
) -> tuple[float, float]:
    """(forward velocity m/s, turn rate rad/s, CCW positive) for one frame.

    Turn towards the bisector; and away from the nearer post (higher elevation): post 1 (on
    the left) nearer means the robot is left of the centreline, so it turns right.
    """
    params = params or ServoParams()
    if min(abs(b) for b in post_bearing) >= math.radians(params.abeam_deg):
        return params.forward_velocity, 0.0
    heading, symmetry = servo_errors(post_bearing, post_elevation)
    rate = params.heading_gain * heading - params.symmetry_gain * symmetry
    rate = max(-params.max_turn_rate, min(params.max_turn_rate, rate))
    return params.forward_velocity, rate
