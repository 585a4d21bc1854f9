"""Lee's features on simulated frames (helper H2's renderer, range finder and wall-area truth),
with the omni detector's vertical lines: a closed standard door (890 mm opening, 50 mm cases
with double edges, 0.15 m recess, lever handle) is found as one area of its width, with its
two door-frame areas, deeper than the wall, and its knob found; without a handle, no knob."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from doorbench.bayes.experiment import detector_bearings, run_experiment
from doorbench.bayes.params import BayesParams
from doorbench.camera import OmniCamera
from doorbench.records import Frame, FrameLabels, Odometry, Pose2D

sim_world = pytest.importorskip("doorbench.sim.world")
sim_render = pytest.importorskip("doorbench.sim.render")
sim_range = pytest.importorskip("doorbench.sim.rangefinder")
sim_labels = pytest.importorskip("doorbench.sim.labels")

CAM = OmniCamera()
WIDTH_TOL = 0.10  # of the opening, with the detector's lines and a 0.5° scan


def _door_area(knob: str):  # type: ignore[no-untyped-def]
    door = sim_world.Door("d1", side="left", x=6.0, width=0.89, recess=0.15, knob=knob)
    world = sim_world.World(corridor=sim_world.Corridor(length=12.0), doors=(door,))
    renderer = sim_render.Renderer(world, CAM)
    rng = np.random.default_rng(0)
    frames = []
    for i, x in enumerate(np.arange(4.5, 7.6, 0.5)):
        pose = Pose2D(float(x), 0.0, 0.0)
        ok, buf = cv2.imencode(".jpg", renderer.render(pose, rng), [cv2.IMWRITE_JPEG_QUALITY, 90])
        scan = sim_range.scan(renderer.scene, pose, i, sim_range.RangeFinderParams(), rng)
        frames.append(
            Frame(
                i,
                i,
                cv2.imdecode(buf, cv2.IMREAD_COLOR),
                FrameLabels(sequence="s", pass_index=0),
                odom=Odometry(i, pose),  # perfect odometry
                scan=scan,
                ground_truth=pose,
            )
        )
    truth = sim_labels.wall_areas(world, renderer.scene, 0, "s", 0)
    params = BayesParams()
    result = run_experiment(
        frames, CAM, [truth], params, detector_bearings(None, params), progress=False
    )
    doors = result.areas[result.areas["truth"] == "door"]
    assert len(doors) == 1, result.areas[["width_mm", "truth", "truth_id"]]
    return doors.iloc[0]


def test_closed_standard_door_width_frames_depth_and_knob() -> None:
    area = _door_area("lever")
    assert area["width_mm"] == pytest.approx(890.0, rel=WIDTH_TOL)
    assert area["DF"] == 2
    assert area["D"] == "-"
    assert area["depth_m"] == pytest.approx(0.15, abs=0.03)
    assert bool(area["DK"])


def test_door_without_handle_has_no_knob() -> None:
    assert not bool(_door_area("none")["DK"])
