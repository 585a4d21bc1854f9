"""DK on an omni frame rendered by the test (a flat wall at 1 m, a dark door, a bright knob).

The simulator's frames are not used here: this frame is drawn by ``bayes_scenes`` from the
camera model alone, so the knob's true pixel is known independently of the detector.
"""

from __future__ import annotations

import numpy as np
import pytest
from bayes_scenes import DOOR_HALF, WALL_Y, bearings_of, door_wall, render_left_wall, scan_from

from doorbench.bayes.areas import segment_areas
from doorbench.bayes.features import detect_knob
from doorbench.bayes.params import BayesParams
from doorbench.camera import OmniCamera
from doorbench.records import Pose2D

KNOB = (0.32, 1.0)  # x along the wall, height: 10 cm in from the latch edge


def _areas(pose: Pose2D):
    corners = [(-1.2, WALL_Y), (-DOOR_HALF, WALL_Y), (DOOR_HALF, WALL_Y), (1.5, WALL_Y)]
    obs = segment_areas(
        bearings_of(corners, pose), scan_from(pose, door_wall(0.0)), pose, BayesParams()
    )
    return sorted((a for a in obs if a.side == "left"), key=lambda a: a.ends_world[:, 0].min())


@pytest.mark.parametrize("pose", [Pose2D(0.0, 0.0, 0.0), Pose2D(-0.5, 0.1, -0.3)])
def test_knob_found_at_its_pixel_and_only_on_the_door(pose: Pose2D) -> None:
    camera = OmniCamera()
    image = render_left_wall(camera, pose, KNOB)
    wall_a, door, wall_b = _areas(pose)
    found = detect_knob(image, camera, door, BayesParams())
    # the knob's true pixel: its world point in the robot frame, through the camera model
    c, s = np.cos(pose.theta), np.sin(pose.theta)
    dx, dy = KNOB[0] - pose.x, WALL_Y - pose.y
    truth = camera.point_to_pixel(np.array([c * dx + s * dy, -s * dx + c * dy, KNOB[1]]))
    assert found is not None
    assert np.hypot(found[0] - truth[0], found[1] - truth[1]) < 2.0
    assert detect_knob(image, camera, wall_a, BayesParams()) is None
    assert detect_knob(image, camera, wall_b, BayesParams()) is None


def test_no_knob_no_detection() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    camera = OmniCamera()
    image = render_left_wall(camera, pose, None)
    assert detect_knob(image, camera, _areas(pose)[1], BayesParams()) is None
