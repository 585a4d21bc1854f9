"""Multi-frame evaluation on a drive past one door, built from geometry (Posada §3.1, §4)."""

import math

import pandas as pd
import pytest

from doorbench.config import Params
from doorbench.evaluate.multiframe import evaluate_tracks, state_metrics, track_metrics
from doorbench.evaluate.tables import FrameResult
from doorbench.records import Detection, DoorLabel, FrameLabels, Pose2D

WALL_Y, POST0_X, POST1_X = 1.2, 3.0, 2.1
CENTRE = (POST0_X + POST1_X) / 2
PARAMS = Params()


def bearings(x: float) -> tuple[float, float]:
    return math.atan2(WALL_Y, POST0_X - x), math.atan2(WALL_Y, POST1_X - x)


def drive(n: int = 20, seen=lambda i: True, spurious=()) -> list[FrameResult]:
    out = []
    for i in range(n):
        x = 0.1 * i
        b = bearings(x)
        label = DoorLabel("D1", b, pattern="a", distance=math.hypot(CENTRE - x, WALL_Y),
                          robot_in_door=Pose2D(x - CENTRE, -WALL_Y, 0.0))  # fmt: skip
        dets = [Detection("a", (True, True), b)] if seen(i) else []
        if i in spurious:
            dets.append(Detection("a", (True, True), (-2.0, -1.7)))
        out.append(FrameResult(i, 10**9 + i * 10**8, FrameLabels((label,), sequence="s"),
                               Pose2D(x, 0.0, 0.0), Pose2D(x, 0.0, 0.0), False, (),
                               {"split": tuple(dets)}))  # fmt: skip
    return out


def test_one_door_confirmed_after_confirm_frames_with_exact_bearings() -> None:
    mf = evaluate_tracks(drive(spurious=(4,)), PARAMS)
    m = track_metrics(mf, PARAMS.match)
    need = PARAMS.tracker.confirm_frames
    assert (m["recall"]["k"], m["recall"]["n"]) == (1, 1)
    assert (m["precision"]["k"], m["precision"]["n"]) == (1, 1)
    # the door is detectable from frame 0 and confirmed at its confirm_frames-th detection
    assert m["latency_frames_median"] == need - 1
    assert m["latency_s_median"] == pytest.approx((need - 1) * 0.1)
    assert m["identity_switches"] == 0
    # the one-frame spurious detection became a hypothesis that was never confirmed
    assert m["false_hypotheses"] == 1 and m["false_hypotheses_rejected"]["k"] == 1
    # exact bearings and odometry: the EKF's pose in the door frame is the labelled one
    est = mf.estimates
    assert len(est) > 0
    assert est.position_error_m.max() < 1e-6 and est.heading_error_deg.max() < 1e-4


def test_a_door_lost_for_longer_than_max_missed_switches_identity() -> None:
    gap = range(6, 6 + PARAMS.tracker.max_missed + 2)
    mf = evaluate_tracks(drive(n=24, seen=lambda i: i not in gap), PARAMS)
    m = track_metrics(mf, PARAMS.match)
    assert m["identity_switches"] == 1  # matched to track 0, then to a new track
    assert m["tracks"] == 2 and m["confirmed_tracks"] == 2
    assert (m["precision"]["k"], m["precision"]["n"]) == (2, 2)


def test_door_state_accuracy_counts_ajar_as_open() -> None:
    m = pd.DataFrame(
        {"outcome": ["tp", "tp", "tp", "tp", "fp"],
         "label_state": ["closed", "open", "ajar", "ajar", ""],
         "det_state": ["closed", "open", "open", "closed", "open"]}
    )  # fmt: skip
    out = state_metrics(m, PARAMS.match)
    assert (out["accuracy"]["k"], out["accuracy"]["n"]) == (3, 4)
    assert out["confusion"]["open"] == {"closed": 1, "open": 2}
    assert out["confusion"]["closed"] == {"closed": 1, "open": 0}


def test_no_confirmable_door_gives_empty_figures_not_a_crash() -> None:
    # a drive shorter than confirmation needs: no door is counted in enough frames, so the
    # doors table is empty (and nothing is found, no latency)
    n = PARAMS.tracker.confirm_frames - 1
    mf = evaluate_tracks(drive(n=n), PARAMS)
    assert mf.doors.empty
    m = track_metrics(mf, PARAMS.match)
    assert (m["recall"]["k"], m["recall"]["n"]) == (0, 0)
    assert m["latency_frames_median"] is None and m["latency_s_median"] is None
    assert m["confirmed_tracks"] == 0
