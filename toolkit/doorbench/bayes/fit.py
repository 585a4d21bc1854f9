"""A fitted alternative to Lee's hand-set tables, learnt from labelled areas (scikit-learn).

Lee §4.2 "obtained the conditional probabilities of each feature before experiments" and
chose the width Gaussian from the Korean standard door width. Here the same naive-Bayes
structure is fitted to areas whose truth is known (the recording's ``WallAreas``):
``CategoricalNB`` (Laplace smoothing) for DF, D, DK, OC and ``GaussianNB`` for the width,
combined as naive Bayes (their joint log-likelihoods added, the class prior counted once).
Both models are scored on the same areas — the fitted one by stratified k-fold
cross-validation, so it is not scored on the areas it learnt from — with accuracy, log loss,
Brier score and a calibration curve (``sklearn.calibration.calibration_curve``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.calibration import calibration_curve
from sklearn.metrics import brier_score_loss, log_loss
from sklearn.model_selection import StratifiedKFold
from sklearn.naive_bayes import CategoricalNB, GaussianNB

from doorbench.bayes.params import Tables
from doorbench.rates import Rate

CATEGORIES: dict[str, dict[object, int]] = {  # Lee Table 1, coded 0..k-1
    "DF": {0: 0, 1: 1, 2: 2},
    "D": {"-": 0, "0": 1, "+": 2},
    "DK": {False: 0, True: 1},
    "OC": {False: 0, True: 1},
}
P_CLIP = 1e-6  # log loss of a p of exactly 0 or 1 that is wrong would be infinite


def design(areas: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Categorical codes (n, 4), width in mm (n, 1) and truth (1 = door) of labelled areas."""
    cats = np.stack([areas[f].map(codes).to_numpy() for f, codes in CATEGORIES.items()], axis=1)
    width = areas[["width_mm"]].to_numpy(float)
    return cats.astype(int), width, (areas["truth"] == "door").to_numpy(int)


class FittedNaiveBayes:
    """CategoricalNB over DF, D, DK, OC plus GaussianNB over the width, as one naive Bayes."""

    def __init__(self) -> None:
        self.categorical = CategoricalNB(alpha=1.0, min_categories=[3, 3, 2, 2])
        self.width = GaussianNB()

    def fit(self, cats: np.ndarray, width: np.ndarray, y: np.ndarray) -> FittedNaiveBayes:
        self.categorical.fit(cats, y)
        self.width.fit(width, y)
        return self

    def p_door(self, cats: np.ndarray, width: np.ndarray) -> np.ndarray:
        joint = (
            self.categorical.predict_joint_log_proba(cats)
            + self.width.predict_joint_log_proba(width)
            - self.categorical.class_log_prior_
        )
        joint -= joint.max(axis=1, keepdims=True)
        p = np.exp(joint)
        return p[:, 1] / p.sum(axis=1)

    def door_given_value(self) -> dict[str, list[float]]:
        """p(door | feature value) of each categorical feature, the form of Lee's tables."""
        prior = np.exp(self.categorical.class_log_prior_)
        out = {}
        for name, logp in zip(CATEGORIES, self.categorical.feature_log_prob_, strict=True):
            joint = np.exp(logp) * prior[:, None]  # (class, value)
            out[name] = list(joint[1] / joint.sum(axis=0))
        return out


@dataclass(frozen=True)
class FitComparison:
    """Paper tables against fitted ones on the same labelled areas."""

    metrics: pd.DataFrame  # one row per model
    tables: pd.DataFrame  # p(door | value): paper, fitted, areas with that value
    width: pd.DataFrame  # the fitted width Gaussians against Table 2
    calibration: dict[str, tuple[np.ndarray, np.ndarray]]  # model -> (observed, predicted)
    note: str


def _scores(name: str, y: np.ndarray, p: np.ndarray) -> dict[str, object]:
    pc = np.clip(p, P_CLIP, 1 - P_CLIP)
    return {
        "model": name,
        "accuracy (p >= 0.5)": str(Rate(int(((p >= 0.5) == (y == 1)).sum()), len(y))),
        "log loss": log_loss(y, pc, labels=[0, 1]),
        "Brier score": brier_score_loss(y, p),
        "areas": len(y),
    }


def compare_with_paper(
    areas: pd.DataFrame, tables: Tables, folds: int = 5, bins: int = 5
) -> FitComparison | None:
    """Fit from the labelled areas and score both; None without doors and walls to learn."""
    labelled = areas[areas["truth"].isin(["door", "wall"])]
    cats, width, y = design(labelled)
    counts = np.bincount(y, minlength=2)
    if counts.min() < 2:
        return None
    k = int(min(folds, counts.min()))
    fitted_p = np.zeros(len(y))
    for train, test in StratifiedKFold(k, shuffle=True, random_state=0).split(cats, y):
        model = FittedNaiveBayes().fit(cats[train], width[train], y[train])
        fitted_p[test] = model.p_door(cats[test], width[test])
    paper_p = labelled["p_door"].to_numpy(float)
    metrics = pd.DataFrame(
        [
            _scores("paper tables (Lee 2-6)", y, paper_p),
            _scores(f"fitted ({k}-fold cross-validated)", y, fitted_p),
        ]
    )
    calib = {}
    for name, p in (("paper tables", paper_p), ("fitted", fitted_p)):
        calib[name] = calibration_curve(y, p, n_bins=bins, strategy="uniform")
    full = FittedNaiveBayes().fit(cats, width, y)
    paper_rows = {
        "DF": [tables.frames_0, tables.frames_1, tables.frames_2],
        "D": [tables.depth_minus, tables.depth_zero, tables.depth_plus],
        "DK": [tables.knob_not_exist, tables.knob_exist],
        "OC": [tables.oc_no_change, tables.oc_change],
    }
    rows = []
    for (name, codes), (_, fitted) in zip(
        CATEGORIES.items(), full.door_given_value().items(), strict=True
    ):
        col = cats[:, list(CATEGORIES).index(name)]
        for value, code in codes.items():
            rows.append(
                {
                    "feature": name,
                    "value": str(value),
                    "paper p(door|value)": paper_rows[name][code],
                    "fitted p(door|value)": fitted[code],
                    "areas (doors)": f"{int((col == code).sum())} "
                    f"({int(((col == code) & (y == 1)).sum())})",
                }
            )
    width_rows = [
        {
            "class": "door (Table 2 peak)",
            "mean mm": tables.width_mean_mm,
            "sd mm": tables.width_sd_mm,
            "areas": "–",
        }
    ]
    for c, label in ((1, "door (fitted)"), (0, "wall (fitted)")):
        width_rows.append(
            {
                "class": label,
                "mean mm": float(full.width.theta_[c, 0]),
                "sd mm": float(np.sqrt(full.width.var_[c, 0])),
                "areas": int(counts[c]),
            }
        )
    note = (
        "The fitted model is scored by stratified "
        f"{k}-fold cross-validation on {len(y)} labelled areas ({counts[1]} doors); its "
        "tables below are fitted on all of them. Table 2 gives p(door | width) directly; the "
        "fitted model has a width Gaussian per class, p(width | door) and p(width | wall)."
    )
    return FitComparison(metrics, pd.DataFrame(rows), pd.DataFrame(width_rows), calib, note)
