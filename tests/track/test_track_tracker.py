"""Multi-frame tracking (Posada §4) on hand-built bearing sequences."""

import math

import numpy as np
import pytest

from doorbench.records import Detection, Pose2D
from doorbench.track.ekf import EkfParams
from doorbench.track.tracker import TrackerParams, identity_switches, track_sequence

POSTS = (np.array([3.45, 1.5]), np.array([2.55, 1.5]))  # door centre (3, 1.5), x_D = +x


def bearing(pose: Pose2D, p) -> float:
    return math.atan2(p[1] - pose.y, p[0] - pose.x) - pose.theta


def door(pose: Pose2D, posts=POSTS) -> Detection:
    b = tuple(bearing(pose, p) for p in posts)
    return Detection(pattern="e", post_present=(True, True), post_bearing=b)


def corridor(n: int, step: float = 0.05) -> list[Pose2D]:
    return [Pose2D(step * i, 0.0, 0.0) for i in range(n)]


def test_confirms_persistent_door_and_rejects_one_frame_false_positive():
    poses = corridor(15)
    ghost = Detection(pattern="e", post_present=(True, True), post_bearing=(-2.0, -1.9))
    frames = [
        (i, 1000 * i, p, [door(p), ghost] if i == 4 else [door(p)]) for i, p in enumerate(poses)
    ]
    params = TrackerParams(confirm_frames=3, max_missed=2)
    result = track_sequence(frames, params)
    assert [t.status for t in result.tracks] == ["confirmed", "rejected"]
    real, false = result.tracks
    assert real.confirmed_frame == 2  # seen in frames 0, 1, 2
    assert real.frames == tuple(range(15))
    assert false.frames == (4,) and false.confirmed_frame is None
    assert result.frames[4].track_of_detection == (real.id, false.id)


def test_keeps_identity_across_a_gap_while_turning_with_odometry():
    # Turning on the spot at 10 deg per frame: bearings move more than the gate each frame,
    # so only the odometry rotation increment keeps the door; frames 6-8 miss it.
    poses = [Pose2D(0.0, 0.0, math.radians(10 * i)) for i in range(14)]
    frames = [(i, i, p, [] if 6 <= i <= 8 else [door(p)]) for i, p in enumerate(poses)]
    params = TrackerParams(gate_deg=4.0, max_missed=3)
    result = track_sequence(frames, params)
    assert len(result.tracks) == 1
    assert result.tracks[0].frames == tuple(i for i in range(14) if not 6 <= i <= 8)
    # without odometry the same sequence breaks into several tracks
    blind = track_sequence([(i, s, None, d) for i, s, _, d in frames], params)
    assert len(blind.tracks) > 1
    assert not blind.has_odometry and all(not f.estimates for f in blind.frames)


def test_identity_switch_after_a_long_gap():
    poses = corridor(20)
    frames = [(i, i, p, [] if 6 <= i <= 13 else [door(p)]) for i, p in enumerate(poses)]
    result = track_sequence(frames, TrackerParams(max_missed=5))
    assert len(result.tracks) == 2
    matches = [(f.index, "door-A", tid) for f in result.frames for tid in f.track_of_detection]
    assert identity_switches(matches) == 1
    assert identity_switches([(0, "a", 1), (1, "a", 1), (2, "b", 2), (3, "a", 1)]) == 0


def test_one_post_detection_joins_the_track():
    poses = corridor(8)
    frames = []
    for i, p in enumerate(poses):
        d = door(p)
        if i == 5:  # only post 1 seen, reported in slot 0 (the detector cannot know which)
            d = Detection(
                pattern="h", post_present=(True, False), post_bearing=(d.post_bearing[1], 0.0)
            )
        frames.append((i, i, p, [d]))
    result = track_sequence(frames)
    assert len(result.tracks) == 1 and result.tracks[0].detection_in(5) == 0


def test_ekf_in_the_tracker_recovers_the_exact_pose_without_noise():
    poses = [Pose2D(0.04 * i, 0.01 * i, 0.01 * i) for i in range(60)]
    result = track_sequence([(i, i, p, [door(p)]) for i, p in enumerate(poses)])
    rows = result.estimate_rows()
    assert rows and all(r["track"] == 0 for r in rows)
    last = rows[-1]
    p = poses[-1]
    assert (last["x"], last["y"], last["theta"]) == pytest.approx((p.x - 3.0, p.y - 1.5, p.theta))
    assert last["measured"]
    assert last["var_x"] < 1.0  # shrunk from the measurement noise it started with


def test_a_second_detection_of_a_tracked_door_is_a_duplicate():
    poses = corridor(6)
    frames = []
    for i, p in enumerate(poses):
        d = door(p)
        twin = Detection("i", (True, True), tuple(b + math.radians(1.0) for b in d.post_bearing))
        frames.append((i, i, p, [d, twin] if i == 3 else [d]))
    result = track_sequence(frames)
    assert len(result.tracks) == 1
    assert result.frames[3].track_of_detection == (0, 0)
    assert result.tracks[0].detection_in(3) == 0  # the closer one is the track's


def test_track_begun_from_the_other_post_takes_the_full_door():
    # frames 0-2 see only post 1, reported in slot 0; then the whole door
    frames = []
    for i, p in enumerate(corridor(40)):
        d = door(p)
        if i < 3:
            d = Detection("h", (True, False), (d.post_bearing[1], 0.0))
        frames.append((i, i, p, [d]))
    result = track_sequence(frames)
    assert len(result.tracks) == 1 and len(result.tracks[0].frames) == 40
    last = result.estimate_rows()[-1]  # and its EKF has the door frame the right way round
    assert (last["x"], last["y"]) == pytest.approx((0.05 * 39 - 3.0, -1.5), abs=1e-6)


def test_triangulated_posts_carry_the_track_through_a_gap_at_close_range():
    # Passing a door 1 m away at 8 cm a frame: its bearings move ~5 deg a frame near it, so
    # across the gap (frames 20-22) only the triangulated post positions predict them.
    posts = (np.array([3.45, 1.0]), np.array([2.55, 1.0]))
    poses = corridor(40, step=0.08)
    frames = [(i, i, p, [] if 20 <= i <= 22 else [door(p, posts)]) for i, p in enumerate(poses)]
    assert len(track_sequence(frames).tracks) == 1
    # no triangulation at all: bearings carried over with the rotation only
    blind = TrackerParams(predict_parallax_deg=89.0)
    assert len(track_sequence(frames, blind, EkfParams(min_parallax_deg=89.0)).tracks) > 1
