"""Where the papers' threshold choices sit on measured curves: a one-at-a-time sweep around
each value Posada et al. and Lee et al. chose, with precision, recall and F1 against the
value, the paper's value marked, the best value found and a one-line verdict.

One threshold varies at a time; every other parameter keeps its paper default, so each
curve answers "was this choice right, given the others?". The paper's value is the
parameter's default (the defaults are the papers' values, each citing its section). All
configurations of one level (detector, tracker, classifier) run as one sweep, so the
shared paper configuration is computed once and upstream stages are reused.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from doorbench.errors import DoorbenchError
from doorbench.params import replace_path
from doorbench.tune.sweep import (
    Execution,
    FrameSource,
    ResultStore,
    config_hash,
    get_path,
    missing,
    run_sweep,
)
from doorbench.tune.tuning import DoorbenchEvaluator, Level

CLOSE = 0.01  # "within 1 %": relative distance to the best that counts as as good as the best


@dataclass(frozen=True)
class PaperChoice:
    """One threshold a paper chose, and the values to try around it.

    ``curves`` are the figures drawn; ``criterion`` the one the verdict uses (maximised,
    or minimised when ``lower_is_better``). ``scale``/``unit`` format values for people."""

    path: str
    label: str
    source: str
    values: tuple[Any, ...]
    level: Level = "detection"
    criterion: str = "f1"
    curves: tuple[str, ...] = ("precision", "recall", "f1")
    lower_is_better: bool = False
    scale: float = 1.0
    unit: str = ""
    element: int | None = None  # sweep one element of a (low, high) parameter
    fixed: tuple[tuple[str, Any], ...] = ()  # (path, value) set with every swept value

    def value_of(self, params: Any) -> Any:
        value = get_path(params, self.path)
        return value if self.element is None else value[self.element]

    def set(self, params: Any, value: Any) -> Any:
        if self.element is not None:
            whole = list(get_path(params, self.path))
            whole[self.element] = value
            value = tuple(whole)
        for path, v in self.fixed:
            params = replace_path(params, path, v)
        return replace_path(params, self.path, value)

    @property
    def key(self) -> str:
        return self.path if self.element is None else f"{self.path}[{self.element}]"

    def show(self, value: Any) -> str:
        if isinstance(value, str):
            return value
        if isinstance(value, tuple | list):
            return "(" + ", ".join(f"{v * self.scale:g}" for v in value) + ")"
        return f"{value * self.scale:g}{self.unit}"


DETECTION = ("precision", "recall", "f1")
CONFIRMED = ("confirmed_precision", "confirmed_recall", "confirmed_f1")
BAYES = ("bayes_precision", "bayes_recall", "bayes_f1", "bayes_accuracy")

PAPERS_CHOICES: tuple[PaperChoice, ...] = (
    # Posada §2.1: Canny with a 9-pixel Gaussian, sigma 1.85, thresholds 15 and 30.
    PaperChoice("detector.edges.canny_sigma", "Canny sigma", "Posada §2.1",
                (1.0, 1.4, 1.85, 2.3, 2.8)),
    PaperChoice("detector.edges.canny_low", "Canny low threshold", "Posada §2.1",
                (5.0, 10.0, 15.0, 20.0, 25.0, 30.0)),
    PaperChoice("detector.edges.canny_high", "Canny high threshold", "Posada §2.1",
                (15.0, 20.0, 30.0, 40.0, 50.0, 60.0)),
    # Posada §2.2: split until every pixel is within 2 px; vertical within 15 deg of the
    # radial line, horizontal beyond 45 deg; horizontal length 5-20 % and distance 17-28 %
    # of the image radius; merging of collinear verticals; double lines.
    PaperChoice("detector.lines.split_tolerance", "split tolerance", "Posada §2.2",
                (1.0, 1.5, 2.0, 3.0, 4.0), unit=" px"),
    PaperChoice("detector.lines.vertical_max_deg", "vertical angle", "Posada §2.2",
                (5.0, 10.0, 15.0, 20.0, 25.0, 30.0), unit="°"),
    PaperChoice("detector.lines.horizontal_min_deg", "horizontal angle", "Posada §2.2",
                (30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0), unit="°"),
    PaperChoice("detector.lines.lintel_length", "horizontal length, lower bound", "Posada §2.2",
                (0.02, 0.03, 0.05, 0.07, 0.1), element=0, scale=100, unit=" % of radius"),
    PaperChoice("detector.lines.lintel_length", "horizontal length, upper bound", "Posada §2.2",
                (0.12, 0.16, 0.2, 0.25, 0.3), element=1, scale=100, unit=" % of radius"),
    PaperChoice("detector.lines.lintel_radius", "horizontal distance, lower bound",
                "Posada §2.2", (0.1, 0.13, 0.17, 0.2, 0.23), element=0, scale=100,
                unit=" % of radius"),
    PaperChoice("detector.lines.lintel_radius", "horizontal distance, upper bound",
                "Posada §2.2", (0.24, 0.28, 0.32, 0.36, 0.4), element=1, scale=100,
                unit=" % of radius"),
    # §2.2 merges when "the gap ... is small compared to their overall length" and groups
    # "nearby" parallel lines: no numbers in the paper, the defaults are the detector's.
    PaperChoice("detector.lines.merge_gap_ratio", "vertical merging gap (× length)",
                "Posada §2.2 (value ours)", (0.1, 0.25, 0.5, 0.75, 1.0)),
    PaperChoice("detector.lines.double_distance", "double-line spacing, upper bound",
                "Posada §2.2 (value ours)", (6.0, 8.0, 12.0, 16.0, 20.0), element=1,
                unit=" px"),
    # Posada §2.3: only patterns a-h are associated with doors; i and j are ambiguous.
    PaperChoice("detector.patterns.patterns_enabled", "patterns enabled", "Posada §2.3",
                ("abcdefgh", "abcdefghij")),
    # Posada §3.1, §4: confirmation over consecutive frames; EKF measurement noise.
    PaperChoice("tracker.confirm_frames", "confirmation frames", "Posada §4 (value ours)",
                (1, 2, 3, 4, 5, 6), level="tracking", criterion="confirmed_f1", curves=CONFIRMED),
    PaperChoice("ekf.measurement_noise", "EKF measurement noise", "Posada §3.1",
                ((0.25, 0.25, 0.125), (0.5, 0.5, 0.25), (1.0, 1.0, 0.5), (2.0, 2.0, 1.0),
                 (4.0, 4.0, 2.0)),
                level="tracking", criterion="ekf_position_error_m", lower_is_better=True,
                curves=("ekf_position_error_m",), unit=" σx², σy², σθ²"),
    # Lee §2 and Table 2: width Gaussian (mean 840 mm, sd 127.4); frames under ~50 mm; the
    # depth tolerance and entropy threshold are not given (parameters here).
    PaperChoice("bayes.tables.width_mean_mm", "door-width mean", "Lee Table 2",
                (740.0, 790.0, 840.0, 890.0, 940.0), level="bayes", criterion="bayes_accuracy",
                curves=BAYES, unit=" mm"),
    PaperChoice("bayes.tables.width_sd_mm", "door-width deviation", "Lee Table 2",
                (60.0, 90.0, 127.4, 160.0, 200.0), level="bayes", criterion="bayes_accuracy",
                curves=BAYES, unit=" mm"),
    # the frame width with no margin, so that each swept value is the width counted as a frame
    PaperChoice("bayes.frame_width_m", "door-frame width (no margin)", "Lee §2",
                (0.03, 0.04, 0.05, 0.07, 0.09, 0.1), level="bayes", criterion="bayes_accuracy",
                curves=BAYES, scale=1000, unit=" mm",
                fixed=(("bayes.frame_width_margin_m", 0.0),)),
    PaperChoice("bayes.depth_tolerance_m", "depth tolerance", "Lee §2 (value ours)",
                (0.01, 0.02, 0.03, 0.05, 0.08), level="bayes", criterion="bayes_accuracy",
                curves=BAYES, scale=1000, unit=" mm"),
    PaperChoice("bayes.entropy_threshold", "entropy threshold", "Lee §3 (value ours)",
                (0.2, 0.35, 0.5, 0.65, 0.8, 0.95), level="bayes", criterion="bayes_accuracy",
                curves=BAYES, unit=" bit"),
)  # fmt: skip


@dataclass(frozen=True)
class Plan:
    """The configurations of each choice (paper default plus its values), or why not."""

    choice: PaperChoice
    paper: Any
    values: tuple[Any, ...]
    configs: tuple[Any, ...]
    skipped: str = ""


def plan(base: Any, choices: Sequence[PaperChoice] = PAPERS_CHOICES) -> list[Plan]:
    """Configurations of every choice: ``base`` with the one threshold set to each value.

    The paper's value is the default of the parameter (added to the values if missing);
    values the parameter object refuses (e.g. a low Canny threshold above the high one)
    are left out; a parameter that does not exist is skipped with the reason."""
    out = []
    for c in choices:
        try:
            paper = c.value_of(type(base)())
        except DoorbenchError as exc:
            out.append(Plan(c, None, (), (), skipped=str(exc)))
            continue
        values = list(c.values)
        if paper not in values:
            values.append(paper)
            if all(isinstance(v, int | float) for v in values):
                values.sort()
        kept, configs = [], []
        for v in values:
            try:
                configs.append(c.set(base, v))
                kept.append(v)
            except DoorbenchError:
                continue
        out.append(Plan(c, paper, tuple(kept), tuple(configs)))
    return out


def _evaluators(plans: Sequence[Plan]) -> dict[Level, DoorbenchEvaluator]:
    levels = {p.choice.level for p in plans if not p.skipped}
    return {lv: DoorbenchEvaluator(("detection",) if lv == "detection" else ("detection", lv))
            for lv in levels}  # fmt: skip


def pending(plans: Sequence[Plan], source: FrameSource, store: ResultStore) -> int:
    """How many configurations are not yet in ``store`` for ``source``."""
    ev = _evaluators(plans)
    return sum(
        missing([c for p in plans if p.choice.level == lv and not p.skipped for c in p.configs],
                source, e, store)
        for lv, e in ev.items()
    )  # fmt: skip


@dataclass
class PapersChoicesResult:
    """One row per (choice, value) with its figures; ``frames`` and ``note`` say on what."""

    plans: list[Plan]
    rows: pd.DataFrame
    frames: str
    note: str = ""
    skipped: dict[str, str] = field(default_factory=dict)  # path -> reason


def run_papers_choices(
    base: Any,
    source: FrameSource,
    store: ResultStore,
    execution: Execution | None = None,
    frames: str = "",
    choices: Sequence[PaperChoice] = PAPERS_CHOICES,
    note: str = "",
) -> PapersChoicesResult:
    """Sweep every choice one at a time around its paper value (module docstring)."""
    plans = plan(base, choices)
    execution = execution or Execution()
    figures: dict[tuple[Level, str], dict[str, float]] = {}
    for level, evaluator in sorted(_evaluators(plans).items()):
        configs = [c for p in plans if p.choice.level == level and not p.skipped for c in p.configs]
        for cfg, f in zip(
            configs,
            run_sweep(
                configs, source, evaluator, store, execution, desc=f"papers' choices ({level})"
            ),
            strict=True,
        ):
            figures[(level, config_hash(cfg))] = f
    rows = []
    for p in plans:
        for v, cfg in zip(p.values, p.configs, strict=True):
            rows.append({"choice": p.choice.key, "value": p.choice.show(v), "paper": v == p.paper,
                         **figures[(p.choice.level, config_hash(cfg))]})  # fmt: skip
    return PapersChoicesResult(
        plans=plans,
        rows=pd.DataFrame(rows),
        frames=frames,
        note=note,
        skipped={p.choice.key: p.skipped for p in plans if p.skipped},
    )


# ---- verdicts --------------------------------------------------------------------------------
CRITERIA = {
    "f1": "F1",
    "confirmed_f1": "F1 of confirmed doors",
    "bayes_accuracy": "accuracy",
    "ekf_position_error_m": "EKF position error",
}


@dataclass(frozen=True)
class Verdict:
    paper_value: str
    paper_score: float
    best_value: str
    best_score: float
    text: str


def verdict(p: Plan, rows: pd.DataFrame) -> Verdict:
    """The best value by the choice's criterion (ties to the one nearest the paper's) and one
    sentence comparing the paper's value with it, computed from the numbers."""
    c = p.choice
    sub = rows[rows.choice == c.key].reset_index(drop=True)
    scores = sub[c.criterion].astype(float).to_numpy()
    paper_i = int(np.flatnonzero(sub.paper.to_numpy())[0])
    valid = ~np.isnan(scores)
    name = CRITERIA.get(c.criterion, c.criterion)
    if not valid.any():
        return Verdict(sub.value[paper_i], math.nan, "–", math.nan,
                       f"{name} not measurable on these frames: no verdict")  # fmt: skip
    signed = np.where(valid, -scores if c.lower_is_better else scores, -np.inf)
    top = signed.max()
    ties = np.flatnonzero(signed == top)
    best_i = int(ties[np.argmin(np.abs(ties - paper_i))])
    best, paper = float(scores[best_i]), float(scores[paper_i])
    unit = " m" if c.lower_is_better else ""
    at = f"({best:.3g}{unit} at {sub.value[best_i]})"
    pv = sub.value[paper_i]
    # where the paper names the threshold but gives no number, the value is doorbench's
    who = "doorbench's default" if "(value ours)" in c.source else "paper's"
    if not c.lower_is_better and best <= 0:
        text = f"{name} is 0 at every value on these frames: no verdict"
    elif best_i == paper_i:
        text = f"{who} {pv} is the best {name} {at}"
    elif math.isnan(paper):
        text = f"{who} {pv} gives no {name}; best {at}"
    else:
        gap = abs(paper - best) / abs(best) if best else math.inf
        worse = "above the lowest" if c.lower_is_better else "below the best"
        if gap <= CLOSE:
            text = f"{who} {pv} is within {CLOSE:.0%} of the best {name} {at}"
        else:
            text = f"{who} {pv} gives {name} {paper:.3g}{unit}, {gap:.0%} {worse} {at}"
    return Verdict(pv, paper, sub.value[best_i], best, text)


def verdicts(result: PapersChoicesResult) -> dict[str, Any]:
    """Every swept threshold's verdict as numbers (for metrics.json): the paper's value and
    score, the best value and score by the choice's criterion, and on what frames."""
    rows = []
    for p in result.plans:
        if p.skipped:
            continue
        v = verdict(p, result.rows)
        rows.append({
            "parameter": p.choice.key, "source": p.choice.source,
            "criterion": p.choice.criterion, "lower_is_better": p.choice.lower_is_better,
            "paper_value": v.paper_value, "paper_score": v.paper_score,
            "best_value": v.best_value, "best_score": v.best_score, "verdict": v.text,
        })  # fmt: skip
    return {"frames": result.frames, "note": result.note, "choices": rows,
            "not_swept": dict(sorted(result.skipped.items()))}  # fmt: skip
