"""Threshold tuning: the figures of one configuration, the objectives, and the searches
(grid, random, Optuna's TPE) with a held-out check, on top of :mod:`doorbench.tune.sweep`.

The figures of a configuration come from the same parts ``doorbench eval`` uses: the
detector (``doorbench.detect.pipeline``), the per-frame matching
(:func:`doorbench.evaluate.matching.match_doors`, ``match_frame`` on prepared doors), the tracker
(``doorbench.track.tracker.track_sequence``) and the Bayesian classifier. The detector runs
in two halves so that a sweep reuses work: ``upstream`` (edges and linked contours, Posada
§2.1) is cached per frame under the digest of the edge parameters, and the frame's
detections under the digest of all detector parameters (tracker or classifier sweeps then
never run the detector twice).

Objectives (all maximised):

- ``f1``: F1 of single-frame detections (2 TP / (2 TP + FP + FN)).
- ``recall@pP``: the largest recall over detection-score thresholds whose precision is at
  least ``P`` (0 when none reaches it); with constant scores, the recall if the
  configuration's precision reaches ``P``.
- ``f1_confirmed``: F1 of confirmed doors (tracker, Posada §3.1/§4).
- ``bayes_accuracy``: accuracy of the classifier's door/wall decisions (Lee §3).
- ``traverse_success`` / ``traverse_correct``: open doors passed / episodes done right (open
  passed, closed refused) in closed loop (Posada §4; :mod:`doorbench.tune.traversal`, on
  :class:`~doorbench.tune.traversal.Episodes` with ``TraverseParams``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import partial
from typing import Any, Literal

import numpy as np
import optuna
import pandas as pd
from sklearn.metrics import precision_recall_curve
from tqdm import tqdm

from doorbench.camera import Camera
from doorbench.detect.pipeline import StageKeys
from doorbench.errors import DoorbenchError
from doorbench.evaluate.matching import FrameDoors, match_doors
from doorbench.records import Detection, Frame
from doorbench.tune.sweep import (
    Evaluator,
    Execution,
    Figures,
    FrameSource,
    ResultStore,
    SearchSpace,
    StageCache,
    SweepData,
    apply,
    config_hash,
    get_path,
    run_sweep,
)
from doorbench.tune.traversal import TraversalEvaluator

Level = Literal["detection", "tracking", "bayes", "traversal"]
LEVELS: tuple[Level, ...] = ("detection", "tracking", "bayes", "traversal")
DEFAULT_FLOORS = (0.8, 0.9, 0.95)


# ---- figures of one configuration ------------------------------------------------------------
def _ratio(k: float, n: float) -> float:
    return k / n if n else 0.0


def f1_score(tp: float, fp: float, fn: float) -> float:
    return _ratio(2 * tp, 2 * tp + fp + fn)


def recall_at_precision(
    scores: Sequence[float], matched: Sequence[bool], positives: int, floors: Sequence[float]
) -> list[float]:
    """For each precision floor, the largest recall (over ``positives`` labelled doors) among
    score thresholds whose precision reaches it; equal scores stand or fall together."""
    n_tp = int(np.sum(matched))
    if not positives or not n_tp:
        return [0.0 for _ in floors]
    prec, rec, _ = precision_recall_curve(np.asarray(matched, bool), np.asarray(scores, float))
    out = []
    for floor in floors:
        ok = prec >= floor
        out.append(float(np.max(rec[ok]) * n_tp / positives) if ok.any() else 0.0)
    return out


def _detections(
    det: Any, keys: StageKeys, camera: Camera, frame: Frame, cache: StageCache
) -> list[Detection]:
    """The configured detector on one frame, each stage reused from the cache when the
    parameters it depends on are unchanged (see :class:`StageKeys`)."""
    from doorbench.detect.lines import line_stage
    from doorbench.detect.patterns import recognise_matches
    from doorbench.detect.pipeline import upstream

    contours = cache.get_or_compute(
        ("upstream", keys.upstream, frame.index), lambda: upstream(frame.image, camera, det)[1]
    )
    lines = cache.get_or_compute(
        ("lines", keys.lines, frame.index), lambda: line_stage(contours, camera, det.lines)
    )
    return [m.detection for m in recognise_matches(lines, camera, det.patterns)]


def _outcome(
    dets: Sequence[Detection], doors: FrameDoors, match: Any
) -> tuple[int, int, int, list[tuple[float, bool]]]:
    """(TP, FP, FN, (score, is TP) of every counted detection) of one frame."""
    m = match_doors(dets, doors, match)
    scored = [(dets[p.det].score, True) for p in m.true_positives]
    scored += [(dets[i].score, False) for i in m.false_positives]
    return len(m.true_positives), len(m.false_positives), len(m.false_negatives), scored


def _frame_outcome(
    dets: Sequence[Detection], frame: Frame, params: Any, match_key: str, cache: StageCache
) -> tuple[int, int, int, list[tuple[float, bool]]]:
    assert frame.labels is not None
    labels = frame.labels
    doors = cache.get_or_compute(
        ("doors", match_key, frame.index), lambda: FrameDoors.of(labels.doors, params.match)
    )
    return _outcome(dets, doors, params.match)


def _posts_and_scores(dets: Sequence[Detection]) -> list[tuple[Any, ...]]:
    """All a frame's :func:`_outcome` depends on besides the frame and the match parameters:
    :func:`match_doors` reads only the detections' post presence and bearings, and the
    outcome adds their scores (a cheap key: hashing whole detections is not)."""
    return [(d.post_present, d.post_bearing, d.score) for d in dets]


def detection_figures(
    params: Any,
    camera: Camera,
    frames: Sequence[Frame],
    cache: StageCache,
    floors: Sequence[float] = DEFAULT_FLOORS,
) -> tuple[Figures, list[list[Detection]]]:
    """Frame-by-frame figures (design notes, Metrics: Match) and each frame's detections.

    A frame's match is reused when its detections have the same posts and scores as for an
    earlier configuration (frequent when only a few lines change). Only labelled frames count;
    ``frames_evaluated`` says how many there were."""
    keys, match_key = StageKeys.of(params.detector), params.match.key
    tp = fp = fn = 0
    scored: list[tuple[float, bool]] = []
    per_frame: list[list[Detection]] = []
    evaluated = 0
    for frame in frames:
        dets: list[Detection] = cache.get_or_compute(
            ("detections", keys.detector, frame.index),
            partial(_detections, params.detector, keys, camera, frame, cache),
        )
        per_frame.append(dets)
        if frame.labels is None:
            continue
        evaluated += 1
        t, f, n, s = cache.get_or_compute(
            ("match", (match_key, *_posts_and_scores(dets)), frame.index),
            partial(_frame_outcome, dets, frame, params, match_key, cache),
        )
        tp, fp, fn = tp + t, fp + f, fn + n
        scored += s
    scores = [x for x, _ in scored]
    matched = [y for _, y in scored]
    figures: Figures = {
        "tp": float(tp),
        "fp": float(fp),
        "fn": float(fn),
        "precision": _ratio(tp, tp + fp),
        "recall": _ratio(tp, tp + fn),
        "f1": f1_score(tp, fp, fn),
        "frames_evaluated": float(evaluated),
    }
    at_floors = recall_at_precision(scores, matched, tp + fn, floors)
    figures |= {f"recall@p{f:g}": r for f, r in zip(floors, at_floors, strict=True)}
    return figures, per_frame


def tracking_figures(
    params: Any, frames: Sequence[Frame], detections: Sequence[Sequence[Detection]]
) -> Figures:
    """Figures of confirmed doors and of the EKF (Posada §3.1, §4), computed by the
    evaluation's multi-frame metrics on this configuration's detections.

    :func:`~doorbench.evaluate.multiframe.evaluate_tracks` tracks the ``split`` entry of each
    frame's detections: the configured extractor's detections are put there."""
    from doorbench.evaluate.multiframe import evaluate_tracks
    from doorbench.evaluate.tables import FrameResult

    results = [
        FrameResult.of(f, {"split": tuple(d)}) for f, d in zip(frames, detections, strict=True)
    ]
    mf = evaluate_tracks(results, params)
    # the evaluation's definitions (multiframe.track_metrics), read off its tables
    confirmed = mf.tracks[mf.tracks.status == "confirmed"]
    tp_p, n_p = int((confirmed.door_id != "").sum()), len(confirmed)
    tp_r, n_r = int(mf.doors.found.astype(bool).sum()), len(mf.doors)
    errors = mf.estimates.position_error_m.astype(float)
    headings = mf.estimates.heading_error_deg.astype(float)
    return {
        "confirmed_tracks": float(n_p),
        "confirmed_precision": _ratio(tp_p, n_p),
        "confirmed_recall": _ratio(tp_r, n_r),
        "confirmed_f1": _ratio(2 * tp_p * tp_r, tp_p * n_r + tp_r * n_p),
        "identity_switches": float(mf.switches),
        "ekf_position_error_m": float(errors.mean()) if len(errors) else math.nan,
        "ekf_heading_error_deg": float(headings.mean()) if len(headings) else math.nan,
    }


def bayes_figures(params: Any, data: SweepData) -> Figures:
    """Figures of the Bayesian classifier's door/wall decisions (Lee §3, §4.3) as the
    classifier's own report computes them: on the recording's wall-area truth, or (without
    it) on doors from the labels. The classifier runs its own vertical-line detection."""
    from doorbench.bayes.experiment import decision_figures

    truth = data.areas or None
    return dict(decision_figures(data.frames, data.camera, params.bayes, truth, params.detector))


@dataclass(frozen=True)
class DoorbenchEvaluator:
    """The figures of one composite ``Params`` configuration at the given levels
    (detection figures are always computed: the other levels start from them)."""

    levels: tuple[Level, ...] = ("detection",)
    floors: tuple[float, ...] = DEFAULT_FLOORS

    @property
    def name(self) -> str:
        return f"doorbench/{'+'.join(self.levels)}/floors={','.join(f'{f:g}' for f in self.floors)}"

    def group_key(self, params: Any) -> str:
        keys = StageKeys.of(params.detector)
        return keys.lines + keys.detector

    def __call__(self, params: Any, data: SweepData, cache: StageCache) -> Figures:
        figures, detections = detection_figures(
            params, data.camera, data.frames, cache, self.floors
        )
        if "tracking" in self.levels:
            figures |= tracking_figures(params, data.frames, detections)
        if "bayes" in self.levels:
            figures |= bayes_figures(params, data)
        return figures


# ---- objectives ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Objective:
    """A figure to maximise and the level that computes it."""

    name: str
    figure: str
    level: Level
    floor: float | None = None

    @classmethod
    def parse(cls, text: str) -> Objective:
        if text == "f1":
            return cls(text, "f1", "detection")
        if text == "f1_confirmed":
            return cls(text, "confirmed_f1", "tracking")
        if text == "bayes_accuracy":
            return cls(text, "bayes_accuracy", "bayes")
        if text in ("traverse_success", "traverse_correct"):
            return cls(text, text.removeprefix("traverse_"), "traversal")
        if text.startswith("recall@p"):
            try:
                floor = float(text.removeprefix("recall@p"))
            except ValueError:
                floor = math.nan
            if not 0.0 < floor <= 1.0:
                raise DoorbenchError(f"objective {text}: expected recall@pP with 0 < P <= 1")
            return cls(text, f"recall@p{floor:g}", "detection", floor)
        raise DoorbenchError(
            f"unknown objective {text!r} (known: f1, recall@p0.9 (any floor), f1_confirmed, "
            "bayes_accuracy, traverse_success, traverse_correct)"
        )

    def evaluator(self) -> Evaluator:
        if self.level == "traversal":
            return TraversalEvaluator()
        floors: tuple[float, ...] = DEFAULT_FLOORS
        if self.floor is not None and self.floor not in floors:
            floors = tuple(sorted((*floors, self.floor)))
        levels: tuple[Level, ...] = (
            ("detection",) if self.level == "detection" else ("detection", self.level)
        )
        return DoorbenchEvaluator(levels, floors)


# ---- searches --------------------------------------------------------------------------------
Method = Literal["grid", "random", "optuna"]


@dataclass(frozen=True)
class TuneSettings:
    method: Method = "grid"
    trials: int = 50  # random and optuna
    seed: int = 0
    optuna_batch: int = 8  # trials asked at once (fixed, so results do not depend on workers)
    holdout_top: int = 5  # best configurations checked on the held-out frames


@dataclass
class TuneResult:
    """Every configuration's figures, the best one, and the held-out check."""

    objective: Objective
    space: SearchSpace
    settings: TuneSettings
    base: Any
    table: pd.DataFrame  # one row per (configuration, split)
    best: Any  # full parameters of the best configuration on the training frames
    best_hash: str
    has_holdout: bool
    execution: str = ""

    def score(self, config: str, split: str) -> float | None:
        rows = self.table[(self.table.config == config) & (self.table.split == split)]
        return None if rows.empty else float(rows[self.objective.figure].iloc[0])


def _ranked(score: float) -> float:
    """An objective value for ranking: not measurable (NaN) ranks below everything."""
    return -math.inf if math.isnan(score) else score


def _rows(
    configs: Sequence[Any],
    assignments: Sequence[dict[str, Any]],
    figures: Sequence[Figures],
    split: str,
    names: Sequence[str],
) -> list[dict[str, Any]]:
    rows = []
    for p, a, f in zip(configs, assignments, figures, strict=True):
        row: dict[str, Any] = {"config": config_hash(p)[:12], "split": split}
        row |= {n: _cell(a[n]) for n in names}
        row |= f
        rows.append(row)
    return rows


def _cell(value: Any) -> Any:
    return str(list(value)) if isinstance(value, tuple | list) else value


def _search(
    space: SearchSpace,
    objective: Objective,
    base: Any,
    source: FrameSource,
    store: ResultStore,
    settings: TuneSettings,
    execution: Execution,
) -> tuple[list[Any], list[dict[str, Any]], list[Figures]]:
    evaluator = objective.evaluator()
    if settings.method == "grid":
        assignments = space.grid()
    elif settings.method == "random":
        assignments = space.sample(settings.trials, settings.seed)
    else:
        return _optuna(space, objective, base, source, store, settings, execution)
    configs = [apply(base, a) for a in assignments]
    figures = run_sweep(configs, source, evaluator, store, execution, desc="tune")
    return configs, assignments, figures


def _optuna(
    space: SearchSpace,
    objective: Objective,
    base: Any,
    source: FrameSource,
    store: ResultStore,
    settings: TuneSettings,
    execution: Execution,
) -> tuple[list[Any], list[dict[str, Any]], list[Figures]]:
    """TPE (seeded), asked ``optuna_batch`` trials at a time. A resumed run asks the same
    trials again (same seed, same history) and finds them in the store."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        direction="maximize", sampler=optuna.samplers.TPESampler(seed=settings.seed)
    )
    evaluator = objective.evaluator()
    configs: list[Any] = []
    assignments: list[dict[str, Any]] = []
    figures: list[Figures] = []
    quiet = replace(execution, progress=False)
    with tqdm(
        total=settings.trials, desc="tune (optuna)", unit="trial",
        disable=None if execution.progress else True,
    ) as bar:
        while len(configs) < settings.trials:
            trials = [
                study.ask()
                for _ in range(min(settings.optuna_batch, settings.trials - len(configs)))
            ]
            batch_assign = [space.suggest(t) for t in trials]
            batch = [apply(base, a) for a in batch_assign]
            batch_figs = run_sweep(batch, source, evaluator, store, quiet)
            for t, f in zip(trials, batch_figs, strict=True):
                study.tell(t, _ranked(f[objective.figure]))
            configs += batch
            assignments += batch_assign
            figures += batch_figs
            bar.update(len(batch))
    return configs, assignments, figures


def tune(
    space: SearchSpace,
    objective: Objective,
    base: Any,
    train: FrameSource,
    store: ResultStore,
    holdout: FrameSource | None = None,
    settings: TuneSettings | None = None,
    execution: Execution | None = None,
) -> TuneResult:
    """Search ``space`` on ``train``; check the best configurations and ``base`` on ``holdout``."""
    settings = settings or TuneSettings()
    execution = execution or Execution()
    space.check(base)
    configs, assignments, figures = _search(
        space, objective, base, train, store, settings, execution
    )
    names = space.names
    base_assign = {n: get_path(base, n) for n in names}
    rows = _rows(configs, assignments, figures, "train", names)
    base_figs = run_sweep(
        [base], train, objective.evaluator(), store, replace(execution, progress=False)
    )
    rows += _rows([base], [base_assign], base_figs, "train", names)
    scores = [_ranked(f[objective.figure]) for f in figures]
    if all(math.isinf(x) for x in scores):
        raise DoorbenchError(
            f"objective {objective.name}: not measurable on these frames for any configuration "
            f"(e.g. no labelled doors, or no wall-area truth for bayes_accuracy)"
        )
    # Best by the objective; ties go to the earliest configuration (deterministic).
    order = sorted(range(len(configs)), key=lambda i: (-scores[i], i))
    best = configs[order[0]]
    if holdout is not None:
        top: list[int] = []
        for i in order:  # distinct configurations only
            if config_hash(configs[i]) not in {config_hash(configs[j]) for j in top}:
                top.append(i)
            if len(top) == settings.holdout_top:
                break
        check = [configs[i] for i in top] + [base]
        check_assign = [assignments[i] for i in top] + [base_assign]
        held = run_sweep(check, holdout, objective.evaluator(), store, execution, desc="held-out")
        rows += _rows(check, check_assign, held, "holdout", names)
    table = pd.DataFrame(rows).drop_duplicates(subset=["config", "split"], keep="first")
    table.insert(2, "paper_default", table.config == config_hash(base)[:12])
    return TuneResult(
        objective=objective,
        space=space,
        settings=settings,
        base=base,
        table=table.reset_index(drop=True),
        best=best,
        best_hash=config_hash(best)[:12],
        has_holdout=holdout is not None,
        execution=execution.describe(),
    )


