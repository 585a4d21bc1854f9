"""The fitted alternative to Lee's tables (bayes/fit.py): its scores and tables worked out by
hand on a small table of labelled areas the test writes."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from doorbench.bayes.fit import P_CLIP, compare_with_paper
from doorbench.bayes.params import BayesParams

# 6 doors and 6 walls; the paper's p(door) of each as the classifier might have given it
AREAS = pd.DataFrame(
    {
        "DF": [2, 2, 1, 2, 0, 1, 0, 0, 1, 0, 0, 2],
        "D": ["-", "-", "-", "0", "-", "+", "0", "0", "0", "+", "0", "-"],
        "DK": [True, True, False, True, False, True, False, False, False, False, True, False],
        "OC": [True, False, False, True, False, False, False, False, False, False, False, True],
        "width_mm": [840, 860, 820, 900, 800, 830, 2000, 1500, 600, 1200, 2600, 950],
        "truth": ["door"] * 6 + ["wall"] * 6,
        "p_door": [0.99, 0.9, 0.65, 0.97, 0.45, 0.7, 0.01, 0.1, 0.55, 0.0, 0.02, 1.0],
    }
)


def test_paper_tables_scored_by_hand() -> None:
    comparison = compare_with_paper(AREAS, BayesParams().tables, folds=3)
    assert comparison is not None
    paper = comparison.metrics.iloc[0]
    y = (AREAS.truth == "door").to_numpy(int)
    p = AREAS.p_door.to_numpy()
    right = int(((p >= 0.5) == (y == 1)).sum())  # 5 of 6 doors, 4 of 6 walls
    assert right == 9
    assert paper["accuracy (p >= 0.5)"] == f"{right / 12:.2f} ({right}/12)"
    pc = np.clip(p, P_CLIP, 1 - P_CLIP)
    loss = -np.mean([math.log(q) if t else math.log(1 - q) for q, t in zip(pc, y, strict=True)])
    assert paper["log loss"] == pytest.approx(loss, rel=1e-12)
    assert paper["Brier score"] == pytest.approx(np.mean((p - y) ** 2), rel=1e-12)
    assert paper["areas"] == 12
    fitted = comparison.metrics.iloc[1]
    assert fitted["model"] == "fitted (3-fold cross-validated)" and fitted["areas"] == 12
    assert 0.0 <= fitted["Brier score"] <= 1.0 and fitted["log loss"] > 0.0
    # the calibration curve of the paper tables: observed door share per bin of p
    observed, predicted = comparison.calibration["paper tables"]
    bins = np.minimum((p * 5).astype(int), 4)  # no p on a bin edge but 0 and 1
    assert observed == pytest.approx([y[bins == b].mean() for b in np.unique(bins)])
    assert predicted == pytest.approx([p[bins == b].mean() for b in np.unique(bins)])


def test_fitted_tables_are_laplace_smoothed_counts() -> None:
    """p(door | value) of the fit on all areas: p(v | c) = (n_cv + 1) / (n_c + k) (Laplace),
    times the class share, normalised over the classes."""
    comparison = compare_with_paper(AREAS, BayesParams().tables, folds=3)
    assert comparison is not None
    table = comparison.tables.set_index(["feature", "value"])
    door = AREAS.truth == "door"
    for feature, values in (("DF", [0, 1, 2]), ("D", ["-", "0", "+"]), ("DK", [False, True]),
                            ("OC", [False, True])):  # fmt: skip
        for v in values:
            like = [
                ((AREAS[feature][cls] == v).sum() + 1) / (cls.sum() + len(values)) * cls.mean()
                for cls in (door, ~door)
            ]
            row = table.loc[(feature, str(v))]
            assert row["fitted p(door|value)"] == pytest.approx(like[0] / sum(like), rel=1e-9)
            n, n_door = int((AREAS[feature] == v).sum()), int((AREAS[feature][door] == v).sum())
            assert row["areas (doors)"] == f"{n} ({n_door})"
    assert table.loc[("D", "+"), "paper p(door|value)"] == 0.5  # Lee Table 4
    width = comparison.width.set_index("class")
    assert width.loc["door (fitted)", "mean mm"] == pytest.approx(AREAS.width_mm[door].mean())
    assert width.loc["wall (fitted)", "mean mm"] == pytest.approx(AREAS.width_mm[~door].mean())
    sd = np.sqrt(np.var(AREAS.width_mm[door].to_numpy(float)))  # GaussianNB: population var
    assert width.loc["door (fitted)", "sd mm"] == pytest.approx(sd, rel=1e-6)


def test_nothing_to_learn_without_two_of_each_class() -> None:
    one_wall = AREAS.iloc[:7]
    assert compare_with_paper(one_wall, BayesParams().tables) is None
