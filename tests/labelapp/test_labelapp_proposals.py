"""Carrying a labelled door to the next frame by the odometry: the geometry is built here,
the truth is the camera's projection of the same world points from the second pose."""

from __future__ import annotations

import math

import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.data.carry import carry
from doorbench.data.hand_labels import HandDoor
from doorbench.labelling.proposals import ProposalParams, propose, unresolved
from doorbench.records import Detection, Pose2D, Segment

CAMERA = OmniCamera()
POSTS = [np.array([2.0, 1.2]), np.array([1.1, 1.25])]  # world xy of the two posts (m)
HEIGHT = 2.05


def seen_from(pose: Pose2D) -> HandDoor:
    """The door's posts (floor to lintel) and lintel as the camera at ``pose`` sees them."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)

    def pixel(xy: np.ndarray, z: float) -> tuple[float, float]:
        d = xy - [pose.x, pose.y]
        p = CAMERA.point_to_pixel(np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], z]))
        return float(p[0]), float(p[1])

    posts = tuple((*pixel(xy, HEIGHT), *pixel(xy, 0.0)) for xy in POSTS)
    return HandDoor("door1", posts, (*pixel(POSTS[0], HEIGHT), *pixel(POSTS[1], HEIGHT)))


@pytest.mark.parametrize("after", [Pose2D(0.3, 0.05, 0.0), Pose2D(0.25, -0.1, 0.4)])
def test_a_door_carried_by_the_odometry_lands_where_the_camera_sees_it(after: Pose2D) -> None:
    before = Pose2D(0.0, 0.0, 0.1)
    moved = carry(seen_from(before), before, after, CAMERA)
    truth = seen_from(after)
    for got, want in zip(moved.posts, truth.posts, strict=True):
        assert got == pytest.approx(want, abs=1e-6)
    assert moved.lintel == pytest.approx(truth.lintel, abs=1e-6)


def test_without_odometry_a_door_stays_where_it_was() -> None:
    door = seen_from(Pose2D())
    assert carry(door, None, Pose2D(1.0, 0.0, 0.0), CAMERA) == door


def test_a_detection_of_a_carried_door_takes_its_id_and_state() -> None:
    door = seen_from(Pose2D())
    carried = HandDoor(door.id, door.posts, door.lintel, state="open", double_door=True)
    seg = [Segment(*p) for p in door.posts]
    bearings = [float(CAMERA.bearing(np.array(p[:2]))) for p in door.posts]
    same = Detection("d", (True, True), (bearings[0], bearings[1]), (seg[0], seg[1]))
    far = [
        Segment(
            2 * CAMERA.cx - s.u0, 2 * CAMERA.cy - s.v0, 2 * CAMERA.cx - s.u1, 2 * CAMERA.cy - s.v1
        )
        for s in seg
    ]  # the same door seen opposite
    other = Detection(
        "i", (True, True), (bearings[0] - math.pi, bearings[1] - math.pi), (far[0], far[1])
    )
    out = propose([same, other], [carried], ["door7", "door8"], CAMERA, ProposalParams())
    assert [(p.door.id, p.source, p.door.state, p.door.double_door) for p in out] == [
        ("door1", "detector+previous", "open", True),
        ("door7", "detector", "closed", False),
    ]
    # on a frame where door1 is labelled already, only the other is still offered
    assert [p.door.id for p in unresolved(out, [carried], CAMERA, ProposalParams())] == ["door7"]
