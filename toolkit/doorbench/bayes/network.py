"""The Bayesian network of Lee §3: five features -> p(door), its entropy, and a decision.

Eq. (1) ends with p(X|DW) written five times; we read it as the product over the five
features of p(X | feature), normalised over X in {door, wall}. That is naive Bayes: with the
features independent given X, p(X | f1..f5) ∝ p(X) prod_i p(f_i | X) ∝ p(X)^(1-5) prod_i
p(X | f_i), which for the uniform prior the tables imply (p(door) = 1/2) is the plain product.
``BayesParams.door_prior`` makes that prior explicit; ``combination="mean"`` is the other
reading (an average of the five p(X | f), a linear opinion pool), kept to show the difference.

Eq. (2): H = -p_door log p_door - p_wall log p_wall; the paper gives no base, we use
``entropy_base`` = 2 so that H is in bits, in [0, 1]. §3: a small H decides door or wall,
a large one leaves "the possible door area"; the threshold is ``entropy_threshold``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import entropy as _entropy

from doorbench.bayes.params import BayesParams, Tables
from doorbench.errors import DoorbenchError

DEPTH_SIGNS = ("-", "0", "+")  # Lee Table 1: "-" deeper than the wall, "+" nearer
FEATURE_NAMES = ("DW", "DF", "D", "DK", "OC")  # Lee Table 1
DECISIONS = ("door", "wall", "possible door")  # Lee §3


@dataclass(frozen=True)
class Features:
    """The five features of one area (Lee Table 1)."""

    width_mm: float  # DW, continuous
    frames: int  # DF: door-frame areas beside it, 0, 1 or 2
    depth: str  # D: "-" (deeper than the wall), "0" or "+" (nearer)
    knob: bool  # DK: a door-knob-like feature exists
    change: bool  # OC: the depth changed against the previous record

    def __post_init__(self) -> None:
        if self.frames not in (0, 1, 2):
            raise DoorbenchError(f"feature DF: expected 0, 1 or 2 frames, got {self.frames!r}")
        if self.depth not in DEPTH_SIGNS:
            raise DoorbenchError(f"feature D: expected one of - 0 +, got {self.depth!r}")
        if not np.isfinite(self.width_mm) or self.width_mm < 0:
            raise DoorbenchError(f"feature DW: expected a width >= 0 mm, got {self.width_mm!r}")


@dataclass(frozen=True)
class Classification:
    """p(door), entropy and decision of one area, with the five per-feature p(door | f)."""

    p_door: float
    entropy: float
    decision: str
    factors: tuple[float, float, float, float, float]  # p(door | DW), ..., p(door | OC)


def width_door_probability(width_mm: float | np.ndarray, tables: Tables) -> np.ndarray:
    """Lee Table 2: p(door | DW = x) = exp(-1/2 ((x - 840)/127.4)^2) / 1.8."""
    z = (np.asarray(width_mm, dtype=float) - tables.width_mean_mm) / tables.width_sd_mm
    return np.exp(-0.5 * z * z) / tables.width_divisor


def feature_door_probabilities(f: Features, tables: Tables) -> np.ndarray:
    """p(door | f) for DW, DF, D, DK, OC (Lee Tables 2-6), in that order."""
    frames = (tables.frames_0, tables.frames_1, tables.frames_2)[f.frames]
    depth = {"-": tables.depth_minus, "0": tables.depth_zero, "+": tables.depth_plus}[f.depth]
    knob = tables.knob_exist if f.knob else tables.knob_not_exist
    change = tables.oc_change if f.change else tables.oc_no_change
    width = float(width_door_probability(f.width_mm, tables))
    return np.array([width, frames, depth, knob, change])


def combine(q_door: np.ndarray, params: BayesParams) -> float:
    """Eq. (1): p(door | all five) from the per-feature p(door | f) (see the module note)."""
    if params.combination == "mean":
        return float(np.mean(q_door))
    n = len(q_door)
    prior = params.door_prior
    door = prior ** (1 - n) * float(np.prod(q_door))
    wall = (1.0 - prior) ** (1 - n) * float(np.prod(1.0 - q_door))
    if door + wall == 0.0:
        raise DoorbenchError(
            f"eq. (1): p(door | f) = {q_door.tolist()} gives zero for both door and wall; "
            "a table has a 0 and a 1 that exclude each other"
        )
    return door / (door + wall)


def entropy(p_door: float | np.ndarray, base: float = 2.0) -> np.ndarray:
    """Eq. (2): H = -p_door log p_door - p_wall log p_wall (0 log 0 = 0), in ``base``."""
    p = np.clip(np.asarray(p_door, dtype=float), 0.0, 1.0)
    return np.asarray(_entropy(np.stack([p, 1.0 - p]), base=base, axis=0))


def decide(p_door: float | np.ndarray, h: float | np.ndarray, threshold: float) -> np.ndarray:
    """Lee §3: door or wall (the larger probability) when H <= threshold, else possible door."""
    p, h = np.broadcast_arrays(np.asarray(p_door, float), np.asarray(h, float))
    sure = np.where(p >= 0.5, DECISIONS[0], DECISIONS[1])
    return np.where(h <= threshold, sure, DECISIONS[2])


def classify(f: Features, params: BayesParams) -> Classification:
    """p(door), H and decision of one area from its five features (Lee §3)."""
    q = feature_door_probabilities(f, params.tables)
    p = combine(q, params)
    h = float(entropy(p, params.entropy_base))
    d = str(decide(p, h, params.entropy_threshold))
    return Classification(p, h, d, (q[0], q[1], q[2], q[3], q[4]))
