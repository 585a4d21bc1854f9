"""The papers' choices: the paper values read from the defaults against the papers' text,
verdicts against hand-made curves, and the report section on a small real sweep."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pytest

from doorbench.config import Params
from doorbench.report.papers_choices import sections
from doorbench.tune.papers_choices import (
    PAPERS_CHOICES,
    PaperChoice,
    Plan,
    plan,
    run_papers_choices,
    verdict,
)
from doorbench.tune.sweep import Execution, MemoryStore, frame_blocks

sys.path.insert(0, str(Path(__file__).parent))
from test_tuning import _frames  # noqa: E402

# The numbers as the papers print them (Posada §2.1-§3.1, Lee §2 and Table 2).
PAPER = {
    "detector.edges.canny_sigma": 1.85,
    "detector.edges.canny_low": 15,
    "detector.edges.canny_high": 30,
    "detector.lines.split_tolerance": 2,
    "detector.lines.vertical_max_deg": 15,
    "detector.lines.horizontal_min_deg": 45,
    "detector.lines.lintel_length[0]": 0.05,
    "detector.lines.lintel_length[1]": 0.20,
    "detector.lines.lintel_radius[0]": 0.17,
    "detector.lines.lintel_radius[1]": 0.28,
    "detector.patterns.patterns_enabled": "abcdefgh",
    "ekf.measurement_noise": (1.0, 1.0, 0.5),
    "bayes.tables.width_mean_mm": 840,
    "bayes.tables.width_sd_mm": 127.4,
    "bayes.frame_width_m": 0.05,
}


def test_every_choice_resolves_and_sweeps_around_the_papers_value() -> None:
    plans = plan(Params())
    assert not [p.choice.key for p in plans if p.skipped]
    by_key = {p.choice.key: p for p in plans}
    for key, value in PAPER.items():
        expected = value if isinstance(value, str) else pytest.approx(value)
        assert by_key[key].paper == expected, key
        assert by_key[key].paper in by_key[key].values
        assert len(by_key[key].values) >= 2
    assert by_key["detector.patterns.patterns_enabled"].values == ("abcdefgh", "abcdefghij")
    # a (low, high) bound varies alone: the other end keeps the paper's value
    low = by_key["detector.lines.lintel_radius[0]"]
    assert {c.detector.lines.lintel_radius[1] for c in low.configs} == {0.28}


def _rows(
    choice: PaperChoice, values: list, scores: list, paper: object
) -> tuple[Plan, pd.DataFrame]:
    p = Plan(choice, paper, tuple(values), tuple(range(len(values))))
    rows = pd.DataFrame(
        {"choice": choice.key, "value": [choice.show(v) for v in values],
         "paper": [v == paper for v in values], choice.criterion: scores}
    )  # fmt: skip
    return p, rows


ANGLE = PaperChoice(
    "detector.lines.vertical_max_deg", "vertical angle", "Posada §2.2", (), unit="°"
)


def test_verdict_within_one_percent() -> None:
    p, rows = _rows(ANGLE, [10.0, 15.0, 20.0], [0.80, 0.905, 0.91], 15.0)
    v = verdict(p, rows)
    assert (v.best_value, v.best_score, v.paper_score) == ("20°", 0.91, 0.905)
    assert v.text == "paper's 15° is within 1% of the best F1 (0.91 at 20°)"


def test_verdict_far_from_best() -> None:
    p, rows = _rows(ANGLE, [10.0, 15.0, 20.0], [0.5, 0.7, 0.875], 15.0)
    assert verdict(p, rows).text == "paper's 15° gives F1 0.7, 20% below the best (0.875 at 20°)"


def test_verdict_ties_go_to_the_value_nearest_the_papers() -> None:
    p, rows = _rows(ANGLE, [5.0, 10.0, 15.0, 20.0, 25.0], [0.9, 0.6, 0.6, 0.9, 0.9], 15.0)
    assert verdict(p, rows).best_value == "20°"
    p, rows = _rows(ANGLE, [10.0, 15.0, 20.0], [0.6, 0.9, 0.9], 15.0)
    assert verdict(p, rows).text == "paper's 15° is the best F1 (0.9 at 15°)"


def test_verdict_lower_is_better_and_no_signal() -> None:
    noise = PaperChoice("ekf.measurement_noise", "EKF noise", "Posada §3.1", (),
                        criterion="ekf_position_error_m", lower_is_better=True)  # fmt: skip
    p, rows = _rows(noise, [(0.5, 0.5, 0.25), (1.0, 1.0, 0.5)], [0.2, 0.4], (1.0, 1.0, 0.5))
    assert verdict(p, rows).text == (
        "paper's (1, 1, 0.5) gives EKF position error 0.4 m, 100% above the lowest "
        "(0.2 m at (0.5, 0.5, 0.25))"
    )
    p, rows = _rows(ANGLE, [10.0, 15.0], [0.0, 0.0], 15.0)
    assert "no verdict" in verdict(p, rows).text


def test_section_has_a_figure_per_threshold() -> None:
    wanted = ("detector.lines.vertical_max_deg", "detector.patterns.patterns_enabled")
    chosen = [c for c in PAPERS_CHOICES if c.path in wanted]
    result = run_papers_choices(
        Params(),
        _frames(4, n=2),
        MemoryStore(),
        Execution(progress=False),
        frames="2 drawn",
        choices=chosen,
    )
    assert len(result.rows) == 6 + 2 and result.rows.paper.sum() == 2
    (section,) = sections(result)
    assert len(section.figures) == 2 and all(f.png.startswith(b"\x89PNG") for f in section.figures)
    table = section.tables[0].frame
    assert list(table.threshold) == ["vertical angle", "patterns enabled"]
    # every value's figures against the counts: 2 labelled doors in each of the 2 frames
    rows = result.rows
    assert (rows.tp + rows.fn == 4).all()
    assert rows.f1.to_numpy() == pytest.approx(2 * rows.tp / (2 * rows.tp + rows.fp + rows.fn))
    assert rows.precision.to_numpy() == pytest.approx(rows.tp / (rows.tp + rows.fp))
    # the verdict, worked out here: the best F1, ties to the value nearest the paper's
    for line in table.itertuples():
        sub = rows[rows.choice == line.parameter].reset_index(drop=True)
        paper_i = int(sub.index[sub.paper][0])
        ties = sub.index[sub.f1 == sub.f1.max()]
        best_i = int(min(ties, key=lambda i: abs(i - paper_i)))
        best, paper = sub.f1[best_i], sub.f1[paper_i]
        assert (line.best, line.paper) == (sub.value[best_i], sub.value[paper_i])
        at = f"({best:.3g} at {sub.value[best_i]})"
        if best_i == paper_i:
            assert line.verdict == f"paper's {line.paper} is the best F1 {at}"
        else:
            assert line.verdict.startswith(f"paper's {line.paper} ") and line.verdict.endswith(at)
            assert paper < best


def test_blocks_spread_consecutive_frames() -> None:
    assert frame_blocks(100, 40, 20) == tuple(range(20)) + tuple(range(80, 100))
    assert frame_blocks(100, 3) == (0, 50, 99)
    assert frame_blocks(50, 60, 10) is None and frame_blocks(50, 0) is None
    idx = frame_blocks(1000, 30, 10)
    assert idx == tuple(range(10)) + tuple(range(495, 505)) + tuple(range(990, 1000))


def test_verdict_on_a_value_the_paper_does_not_give_names_it_ours() -> None:
    gap = PaperChoice(
        "detector.lines.merge_gap_ratio", "merging gap", "Posada §2.2 (value ours)", ()
    )
    p, rows = _rows(gap, [0.25, 0.5, 1.0], [0.5, 0.7, 0.875], 0.5)
    assert verdict(p, rows).text == (
        "doorbench's default 0.5 gives F1 0.7, 20% below the best (0.875 at 1)"
    )
