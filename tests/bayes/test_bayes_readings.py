"""Lee's readings: the door-frame width and its margin (§2), and the pose areas are mapped with."""

from __future__ import annotations

import numpy as np
import pytest
from bayes_scenes import DOOR_HALF, RECESS, WALL_Y, door_wall, scan_from

from doorbench.bayes.experiment import FrameAreas, observe
from doorbench.bayes.features import frame_counts
from doorbench.bayes.params import BayesParams
from doorbench.camera import OmniCamera
from doorbench.records import Frame as RecordedFrame
from doorbench.records import FrameLabels, Odometry, Pose2D, WallArea, WallAreas

FRAME_55 = [np.array([[-0.475, 1.0], [-0.42, 1.0]]), np.array([[-0.42, 1.0], [0.42, 1.0]])]
WIDTHS = [0.055, 0.84]  # a 55 mm frame beside an 840 mm door


@pytest.mark.parametrize(
    ("width", "margin", "door_df"),
    [(0.05, 0.0, 0), (0.05, 0.04, 1), (0.06, 0.0, 1), (0.05, 0.0049, 0), (0.05, 0.0051, 1)],
)
def test_a_55_mm_area_is_a_frame_exactly_when_under_width_plus_margin(
    width: float, margin: float, door_df: int
) -> None:
    params = BayesParams(frame_width_m=width, frame_width_margin_m=margin)
    assert frame_counts(FRAME_55, WIDTHS, params) == [0, door_df]  # the 840 mm one is no frame


def _frame(odom: Pose2D) -> RecordedFrame:
    truth = Pose2D(0.0, 0.0, 0.0)
    return RecordedFrame(
        0,
        0,
        np.zeros((388, 388), np.uint8),
        FrameLabels(doors=(), sequence="s", pass_index=0),
        odom=Odometry(0, odom),
        scan=scan_from(truth, door_wall()),
        ground_truth=truth,
    )


def _door_truth() -> dict[tuple[str, int], WallAreas]:
    door = WallArea(
        "A", -DOOR_HALF, WALL_Y, DOOR_HALF, WALL_Y, 2 * DOOR_HALF, RECESS, True, "A", "closed",
        0, False,
    )  # fmt: skip
    return {("s", 0): WallAreas(0, "s", 0, (door,))}


@pytest.mark.parametrize("source", ["odometry", "ground_truth"])
def test_areas_are_mapped_with_the_pose_source(source: str) -> None:
    """The robot stands at the origin; its odometry says (0.3, 0.2). The door's edges seen
    from the truth are mapped from the pose the source gives."""
    odom = Pose2D(0.3, 0.2, 0.0)
    params = BayesParams(vertical_lines="truth", pose_source=source)  # type: ignore[arg-type]
    seen = observe(_frame(odom), OmniCamera(), _door_truth(), params)
    assert isinstance(seen, FrameAreas)
    shift = np.array([0.3, 0.2]) if source == "odometry" else np.zeros(2)
    assert seen.position == pytest.approx(tuple(shift))
    (door,) = [o for o in seen.observations if o.width_m > 0.5]
    want = np.array([[-DOOR_HALF, WALL_Y], [DOOR_HALF, WALL_Y]]) + shift
    assert np.sort(door.ends_world, axis=0) == pytest.approx(want, abs=0.02)


def test_odometry_is_the_default_pose_source() -> None:
    assert BayesParams().pose_source == "odometry"  # Lee §4: GVG-SLAM, not perfect poses
    frame = _frame(Pose2D(0.3, 0.2, 0.0))
    blind = RecordedFrame(frame.index, frame.stamp_ns, frame.image, frame.labels,
                          scan=frame.scan, ground_truth=frame.ground_truth)  # fmt: skip
    assert observe(blind, OmniCamera(), _door_truth(), BayesParams()) == "no odometry pose"
