"""The whole detector on simulated frames (helper H2's renderer and labeller): a door in
clear view 1.5-3 m away is found with the labelled pattern and post bearings within 2 deg."""

import cv2
import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.detect.pipeline import detect
from doorbench.records import Pose2D

sim_world = pytest.importorskip("doorbench.sim.world")
sim_render = pytest.importorskip("doorbench.sim.render")
sim_labels = pytest.importorskip("doorbench.sim.labels")

CAM = OmniCamera()


def _shot(door_kw: dict, pose: Pose2D):  # type: ignore[no-untyped-def]
    world = sim_world.World(doors=(sim_world.Door("d1", side="left", x=6.0, **door_kw),))
    renderer = sim_render.Renderer(world, CAM)
    label = sim_labels.Labeller(world, renderer.scene, CAM).frame_labels(pose, "test").doors[0]
    image = renderer.render(pose, np.random.default_rng(0))
    ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 90])  # as recorded
    return cv2.imdecode(buf, cv2.IMREAD_COLOR), label


def _found(image: np.ndarray, label) -> list:  # type: ignore[no-untyped-def]
    def err(det) -> float:  # type: ignore[no-untyped-def]
        d = np.angle(np.exp(1j * (np.array(det.post_bearing) - np.array(label.post_bearing))))
        return float(np.rad2deg(np.abs(d)).max())

    return [(d.pattern, err(d)) for d in detect(image, CAM)]


# robot poses in the corridor (door centre at x = 6 m in the left wall, y = +1 m)
POSES = [
    Pose2D(5.4, -0.7, 0.0),
    Pose2D(4.8, -0.7, 0.0),
    Pose2D(7.0, -0.7, 0.0),
]
# (The pose (4.8, 0.0), whose lintel splits into pieces within a floating-point tie of the
# 5 % minimum, was a strict xfail here; the minimum is tested with clear margins in
# test_detect_pipeline.py: test_lintel_length_minimum_of_5_percent_of_the_radius.)


@pytest.mark.parametrize("pose", POSES, ids=lambda p: f"x{p.x}y{p.y}")
def test_flush_door_in_clear_view_is_found(pose: Pose2D) -> None:
    image, label = _shot(dict(post_edges=("single", "single"), lintel_edges="single"), pose)
    assert 1.5 <= label.distance <= 3.0 and label.pattern == "d" and label.occlusion == 0
    found = _found(image, label)
    assert any(p == label.pattern and e < 2.0 for p, e in found), found


DOUBLE_POSES = [Pose2D(5.4, -0.7, 0.0), Pose2D(7.0, -0.7, 0.0), Pose2D(4.8, -0.3, 0.0)]


@pytest.mark.parametrize("pose", DOUBLE_POSES, ids=lambda p: f"x{p.x}y{p.y}")
def test_door_with_a_contrasting_case_gives_double_lines(pose: Pose2D) -> None:
    kw = dict(case_colour="#2a2622", leaf_colour="#c9b48f", case_width=0.10)
    image, label = _shot(kw, pose)
    assert 1.5 <= label.distance <= 3.0 and label.pattern == "a" and label.occlusion == 0
    found = _found(image, label)
    assert any(p == label.pattern and e < 2.0 for p, e in found), found
