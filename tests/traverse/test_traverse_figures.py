"""Outcomes, causes and rates of episodes built by hand."""

from __future__ import annotations

import math

import pytest

from doorbench.evaluate.traversal import cause, summarise
from doorbench.traverse.loop import EpisodeResult
from doorbench.traverse.params import PassParams

NAN = math.nan


def episode(index: int = 0, **kw: object) -> EpisodeResult:
    base: dict[str, object] = dict(
        index=index, seed=0, perception="oracle", door_width=0.9, door_leaves=1,
        door_recess=0.1, door_state="open", door_side="left", door_gap=0.9,
        low_contrast=False, person=False, start_distance=2.0, start_offset=0.0,
        start_heading=0.0, expected="pass", outcome="passed", contact="", phase="traverse",
        verdict="open", stop_offset=0.0, stop_error=0.0, threshold_offset=0.0,
        threshold_heading=0.0, min_clearance=0.25, time_to_pass=12.0, frames=120,
        poses=(), phases=(), commands=(), tracked=(), recording="",
    )  # fmt: skip
    base.update(kw)
    return EpisodeResult(**base)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kw", "expected"),
    [
        ({}, ""),
        ({"expected": "refuse", "door_state": "closed", "outcome": "refused"}, ""),
        ({"outcome": "gave-up", "phase": "done", "stop_error": NAN}, "missed door"),
        ({"outcome": "wrong-opening", "threshold_offset": 1.6}, "false door followed"),
        ({"outcome": "refused", "phase": "done", "stop_error": 1.5}, "false door followed"),
        ({"outcome": "refused", "phase": "done", "verdict": "closed"}, "open door refused"),
        (
            {"expected": "refuse", "outcome": "collision", "contact": "leaf"},
            "closed door attempted",
        ),
        ({"outcome": "collision", "contact": "post", "stop_offset": 0.4}, "EKF off"),
        ({"outcome": "collision", "contact": "post", "stop_offset": 0.1}, "collision with post"),
        (
            {"outcome": "collision", "contact": "person", "phase": "approach"},
            "collision with person",
        ),
        ({"outcome": "timeout"}, "servo oscillation"),
    ],
)
def test_cause_is_the_first_stage_that_went_wrong(kw: dict[str, object], expected: str) -> None:
    assert cause(episode(**kw), PassParams(ekf_off_m=0.25)) == expected


def test_rates_count_open_and_closed_doors_apart() -> None:
    results = [
        episode(0),
        episode(1, min_clearance=0.2),
        episode(2, outcome="collision", contact="post"),
        episode(3, expected="refuse", door_state="closed", outcome="refused"),
    ]
    s = summarise(results, PassParams(), robot_width=0.4)
    assert (s.success.k, s.success.n) == (2, 3)
    assert (s.refused.k, s.refused.n) == (1, 1)
    assert (s.correct.k, s.correct.n) == (3, 4)
    assert list(s.causes.cause) == ["collision with post"]
    # clearance against (door width - robot width) / 2 = 0.25 m
    assert list(s.margin) == pytest.approx([0.0, -0.05])
