"""Area segmentation on a ray-cast scan of a wall at 1 m with a 0.84 m, 0.1 m-deep recess."""

from __future__ import annotations

import math

import numpy as np
import pytest
from bayes_scenes import DOOR_HALF, RECESS, WALL_Y, bearings_of, door_wall, scan_from

from doorbench.bayes.areas import AreaMap, TrackedArea, end_distances, segment_areas
from doorbench.bayes.features import depth_sign, pass_features
from doorbench.bayes.network import feature_door_probabilities
from doorbench.bayes.params import BayesParams
from doorbench.records import Pose2D

WIDTH_TOL = 0.015  # m: a 0.25° scan step at 1-1.5 m moves a corner by < 7 mm
DEPTH_TOL = 0.01  # m


def left(areas):
    return sorted((a for a in areas if a.side == "left"), key=lambda a: a.ends_world[:, 0].min())


def test_areas_in_front_of_the_recess() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    corners = [(-1.5, WALL_Y), (-DOOR_HALF, WALL_Y), (DOOR_HALF, WALL_Y), (1.5, WALL_Y)]
    areas = left(
        segment_areas(bearings_of(corners, pose), scan_from(pose, door_wall()), pose, BayesParams())
    )
    assert [a.width_m for a in areas] == pytest.approx([1.08, 0.84, 1.08], abs=WIDTH_TOL)
    assert [a.depth_m for a in areas] == pytest.approx([0.0, RECESS, 0.0], abs=DEPTH_TOL)
    assert np.sort(areas[1].ends_world[:, 0]) == pytest.approx([-DOOR_HALF, DOOR_HALF], abs=0.01)


def test_oblique_view_world_frame_and_recess_side() -> None:
    # robot 1 m along the corridor, turned -30°: the far side wall of the recess shows
    # between the wall-plane corner and the back corner (no width along the wall: no area);
    # the near one is hidden. The door's ends lie on the wall plane.
    pose = Pose2D(-1.0, 0.0, np.radians(-30))
    segs = door_wall()
    corners = [
        (-1.5, WALL_Y),
        (-DOOR_HALF, WALL_Y),
        (DOOR_HALF, WALL_Y + RECESS),
        (DOOR_HALF, WALL_Y),
        (2.0, WALL_Y),
    ]
    areas = left(
        segment_areas(bearings_of(corners, pose), scan_from(pose, segs), pose, BayesParams())
    )
    widths = [a.width_m for a in areas]
    assert widths == pytest.approx([1.5 - DOOR_HALF, 0.84, 2.0 - DOOR_HALF], abs=WIDTH_TOL)
    assert areas[1].depth_m == pytest.approx(RECESS, abs=DEPTH_TOL)
    assert areas[0].depth_m == pytest.approx(0.0, abs=DEPTH_TOL)
    door_ends = areas[1].ends_world[np.argsort(areas[1].ends_world[:, 0])]
    assert door_ends == pytest.approx(
        np.array([[-DOOR_HALF, WALL_Y], [DOOR_HALF, WALL_Y]]), abs=0.02
    )


def test_same_areas_found_again_from_another_pose() -> None:
    segs = door_wall()
    corners = [(-1.5, WALL_Y), (-DOOR_HALF, WALL_Y), (DOOR_HALF, WALL_Y), (1.5, WALL_Y)]
    params = BayesParams()
    amap = AreaMap(params)
    for x in (-0.3, 0.0, 0.3):
        pose = Pose2D(x, 0.05 * x, 0.1 * x)
        obs = [
            o
            for o in segment_areas(bearings_of(corners, pose), scan_from(pose, segs), pose, params)
            if o.side == "left"
        ]
        amap.add(obs, [False] * len(obs))
    kept = amap.kept()
    assert len(kept) == 3
    assert all(len(a.widths) == 3 for a in kept)
    assert sorted(a.width() for a in kept) == pytest.approx([0.84, 1.08, 1.08], abs=WIDTH_TOL)


def test_end_distances_by_hand_either_way_round() -> None:
    a = np.array([[[0.0, 0.0], [1.0, 0.0]], [[5.0, 5.0], [5.0, 6.0]]])
    # b0: a0 reversed, one end 0.3 off along y: 0.3 whichever way round
    # b1: a0 shifted 0.4 along x: both ends 0.4 off (same order), reversed 1.4 and 0.6
    b = np.array([[[1.0, 0.3], [0.0, 0.0]], [[0.4, 0.0], [1.4, 0.0]]])
    d = end_distances(a, b)
    assert d.shape == (2, 2)
    assert d[0, 0] == pytest.approx(0.3) and d[0, 1] == pytest.approx(0.4)
    # a1 to b0: ends (5,5)-(1,0.3) and (5,6)-(0,0), or reversed (5,5)-(0,0) and (5,6)-(1,0.3)
    same = max(math.hypot(4, 4.7), math.hypot(5, 6))
    swapped = max(math.hypot(5, 5), math.hypot(4, 5.7))
    assert d[1, 0] == pytest.approx(min(same, swapped))


def test_an_area_nearer_than_the_wall_has_depth_sign_plus() -> None:
    """Lee's D feature, "+" branch: a 0.84 m box standing 0.1 m proud of the wall (a
    cabinet, not a door) is measured nearer than the wall line, D = "+", and its depth
    factor is Lee's p(D=+ | door) = 0.5 (Table 2): evidence neither way."""
    params = BayesParams()
    pose = Pose2D(0.0, 0.0, 0.0)
    corners = [(-1.5, WALL_Y), (-DOOR_HALF, WALL_Y - RECESS), (DOOR_HALF, WALL_Y - RECESS),
               (1.5, WALL_Y)]  # fmt: skip
    scan = scan_from(pose, door_wall(recess=-RECESS))
    areas = left(segment_areas(bearings_of(corners, pose), scan, pose, params))
    assert [a.depth_m for a in areas] == pytest.approx([0.0, -RECESS, 0.0], abs=DEPTH_TOL)
    assert params.depth_tolerance_m < RECESS  # clearly beyond the tolerance, either way
    assert [depth_sign(a.depth_m, params.depth_tolerance_m) for a in areas] == ["0", "+", "0"]
    tracked = []
    for k, a in enumerate(areas):
        t = TrackedArea(k)
        t.add(a, knob=False)
        tracked.append(t)
    features = pass_features(tracked, [None] * len(tracked), params)
    assert [f.depth for f in features] == ["0", "+", "0"]
    assert feature_door_probabilities(features[1], params.tables)[2] == pytest.approx(0.5)
    # a recess the other way round is "-" (deeper than the wall: Lee's door)
    assert depth_sign(RECESS, params.depth_tolerance_m) == "-"
