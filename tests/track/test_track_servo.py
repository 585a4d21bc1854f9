"""Closed-loop check of the §3.2 servo law: the robot passes through the door centre."""

import math

import pytest

from doorbench.track.servo import ServoParams, servo_command, servo_errors

POSTS = ((0.45, 0.0), (-0.45, 0.0))  # door on the x axis; approached from y < 0
TOP_ABOVE_CAMERA = 0.85  # a 2.05 m lintel seen from 1.20 m


def drive(x, y, theta, params, dt=0.05):
    """Unicycle driven by the law on bearings/elevations computed from the geometry."""
    closest = math.inf
    while y < 0.0:
        bearings = [math.atan2(py - y, px - x) - theta for px, py in POSTS]
        dists = [math.hypot(px - x, py - y) for px, py in POSTS]
        elevations = [math.atan2(TOP_ABOVE_CAMERA, d) for d in dists]
        v, w = servo_command(tuple(bearings), tuple(elevations), params)
        x, y, theta = x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta + w * dt
        closest = min(closest, *dists)
    return x, theta, closest


@pytest.mark.parametrize("start", [(0.3, -2.5, math.pi / 2), (-0.4, -2.0, math.pi / 2 + 0.3)])
def test_passes_through_the_door_centre_from_an_offset_start(start):
    x, theta, closest = drive(*start, ServoParams())
    assert abs(x) < 0.05  # crosses the doorway within 5 cm of its centre
    assert abs(theta - math.pi / 2) < math.radians(5)  # heading through the door
    assert closest > 0.4  # never brushes a post


def test_errors_vanish_on_the_centreline():
    # 2 m in front of the centre, facing it: posts symmetric, equal elevation
    b = math.atan2(0.45, 2.0)
    assert servo_errors((-b, b), (0.4, 0.4)) == pytest.approx((0.0, 0.0))
    assert servo_command((-b, b), (0.4, 0.4)) == pytest.approx((0.3, 0.0))
