"""Lee §4.3 on a constructed two-pass corridor: door A opens between the passes.

Vertical lines come from the truth areas' ends (``vertical_lines: truth``), the frames are
blank (no knob), so each door's p(door) can be computed by hand from Tables 2-6.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from bayes_scenes import DOOR_HALF, DOORS, WALL_Y, bearings_of, corridor, scan_from

from doorbench.bayes.experiment import (
    decision_figures,
    run_experiment,
    truth_from_labels,
)
from doorbench.bayes.params import BayesParams
from doorbench.camera import OmniCamera
from doorbench.records import (
    DoorLabel,
    Frame,
    FrameLabels,
    Odometry,
    Pose2D,
    WallArea,
    WallAreas,
)
from doorbench.report.bayes import readings_table, sections
from doorbench.report.section import Section


def _truth(pass_index: int, open_doors: set[str]) -> WallAreas:
    _, areas = corridor(open_doors)
    out = []
    for ident, x0, x1, kind, depth in areas:
        door = kind == "door"
        out.append(
            WallArea(
                ident,
                x0,
                WALL_Y,
                x1,
                WALL_Y,
                x1 - x0,
                depth if door else 0.0,
                door,
                ident if door else "",
                ("open" if ident in open_doors else "closed") if door else "",
                2 if door else 0,
                False,
            )
        )
    return WallAreas(0, "two-pass", pass_index, tuple(out))


def _frames(pass_index: int, open_doors: set[str], start: int) -> list[Frame]:
    segs, _ = corridor(open_doors)
    xs = np.arange(-3.0, 3.01, 0.5)
    # the second pass drives back: the left wall is then on the robot's right
    poses = (
        [Pose2D(x, 0.0, 0.0) for x in xs]
        if pass_index == 0
        else [Pose2D(x, 0.0, math.pi) for x in xs[::-1]]
    )
    image = np.zeros((388, 388), np.uint8)
    return [
        Frame(
            start + i,
            start + i,
            image,
            _labels(p, pass_index, open_doors),
            odom=Odometry(start + i, p),  # perfect odometry: the map is the truth's
            scan=scan_from(p, segs),
            ground_truth=p,
        )
        for i, p in enumerate(poses)
    ]


def _labels(pose: Pose2D, pass_index: int, open_doors: set[str]) -> FrameLabels:
    doors = []
    for name, c in DOORS.items():
        b = bearings_of([(c - DOOR_HALF, WALL_Y), (c + DOOR_HALF, WALL_Y)], pose)
        state = "open" if name in open_doors else "closed"
        doors.append(DoorLabel(name, (float(b[0]), float(b[1])), state=state))
    return FrameLabels(doors=tuple(doors), sequence="two-pass", pass_index=pass_index)


def _p(q: list[float]) -> float:
    door, wall = math.prod(q), math.prod(1 - x for x in q)
    return door / (door + wall)


def test_door_that_opens_becomes_a_door_and_the_other_stays_possible() -> None:
    params = BayesParams(vertical_lines="truth")
    frames = _frames(0, set(), 0) + _frames(1, {"A"}, 100)
    truth = [_truth(0, set()), _truth(1, {"A"})]
    result = run_experiment(frames, OmniCamera(), truth, params, progress=False)
    a = result.areas
    assert set(a["truth"]) == {"door", "wall"}  # every area found has its truth
    doors = a[a["truth"] == "door"].set_index(["truth_id", "pass"])
    assert len(doors) == 4
    # by hand: 840 mm, DF 2, D "-", no knob; OC no change then change for A
    closed = _p([1 / 1.8, 0.6, 0.91, 0.03, 0.5])
    opened = _p([1 / 1.8, 0.6, 0.91, 0.03, 0.94])
    assert closed == pytest.approx(0.3696, abs=1e-4)
    for key, want in [
        (("A", 0), closed),
        (("A", 1), opened),
        (("B", 0), closed),
        (("B", 1), closed),
    ]:
        assert doors.loc[key, "width_mm"] == pytest.approx(840, abs=15)
        assert doors.loc[key, "DF"] == 2
        assert doors.loc[key, "p_door"] == pytest.approx(want, abs=2e-3)
    assert doors.loc[("A", 0), "decision"] == "possible door"  # H = 0.95 bits
    assert doors.loc[("A", 1), "decision"] == "door"  # H = 0.46 bits
    walls = a[a["truth"] == "wall"]
    assert (walls["decision"] == "wall").all()
    c = result.comparison
    opened_row = c[c["group"] == "door opened"]
    assert len(opened_row) == 1 and bool(opened_row["changed"].iloc[0])
    assert opened_row["entropy_2"].iloc[0] < opened_row["entropy_1"].iloc[0]
    assert (c[c["group"] == "door stayed closed"]["changed"] == False).all()  # noqa: E712
    acc, cov = result.accuracy_coverage()
    assert acc.k == acc.n  # every sure decision right
    assert cov.n - cov.k == 3  # A (pass 1) and B (both passes) left "possible door"
    curve = result.threshold_curve()
    assert curve["coverage"].iloc[-1] == 1.0 and curve["coverage"].is_monotonic_increasing
    # eq. (1) read both ways: the product leaves the three closed-door views at p = 0.37
    # (< 0.5); the mean of the five p(door|f) puts them at (1/1.8+.6+.91+.03+.5)/5 = 0.52
    readings = readings_table(a, params).set_index("eq. (1) read as")
    n = len(a)
    assert readings.loc["product (used)", "accuracy (p >= 0.5)"].endswith(f"({n - 3}/{n})")
    assert readings.loc["mean", "accuracy (p >= 0.5)"].endswith(f"({n}/{n})")
    secs = sections(result)
    assert all(isinstance(s, Section) for s in secs)
    assert any(
        f.png.startswith(b"\x89PNG") for s in secs for sub in s.subsections for f in sub.figures
    )


def test_doors_located_from_labels_and_decision_figures_by_hand() -> None:
    frames = _frames(0, set(), 0) + _frames(1, {"A"}, 100)
    located = truth_from_labels(frames, BayesParams())
    assert [(t.pass_index, [a.id for a in t.areas]) for t in located] == [
        (0, ["A", "B"]),
        (1, ["A", "B"]),
    ]
    for t in located:
        for a in t.areas:
            xs = sorted((a.x0, a.x1))
            assert xs == pytest.approx([DOORS[a.id] - DOOR_HALF, DOORS[a.id] + DOOR_HALF], abs=0.02)
            assert (a.y0, a.y1) == pytest.approx((WALL_Y, WALL_Y), abs=0.02)
    truth = [_truth(0, set()), _truth(1, {"A"})]
    figs = decision_figures(frames, OmniCamera(), BayesParams(vertical_lines="truth"), truth)
    # only A on the second pass is decided "door": precision 1/1, recall 1/4, F1 2/5
    assert figs["bayes_precision"] == pytest.approx(1.0)
    assert figs["bayes_recall"] == pytest.approx(0.25)
    assert figs["bayes_f1"] == pytest.approx(2 * 1 / (1 + 4))
    assert figs["bayes_accuracy"] == pytest.approx(1.0)
