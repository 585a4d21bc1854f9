"""The real evaluator (detector + matching) through the sweep: the cached path against
recomputing from scratch and against the detector called directly; objectives and recall at
a precision floor against hand computation; a small tuning run with a held-out split."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.config import Params
from doorbench.detect.pipeline import detect
from doorbench.errors import DoorbenchError
from doorbench.evaluate.matching import match_frame
from doorbench.records import DoorLabel, Frame, FrameLabels
from doorbench.tune.sweep import (
    Execution,
    InMemoryFrames,
    MemoryStore,
    NoCache,
    SearchSpace,
    StageCache,
    apply,
)
from doorbench.tune.tuning import (
    DoorbenchEvaluator,
    Objective,
    TuneSettings,
    recall_at_precision,
    tune,
)

sys.path.insert(0, str(Path(__file__).parents[1] / "detect"))
from detect_scenes import Door, render  # noqa: E402  (the detector tests' geometry-built images)

CAMERA = OmniCamera()
QUIET = Execution(progress=False)


def _frames(seed: int, n: int = 3) -> InMemoryFrames:
    rng = np.random.default_rng(seed)
    frames = []
    for i in range(n):
        doors = [
            Door(float(rng.uniform(-150, 150)), float(rng.uniform(1.4, 2.6)), frame_m=0.06),
            Door(float(rng.uniform(-150, 150)), float(rng.uniform(1.4, 2.6))),
        ]
        labels = FrameLabels(
            doors=tuple(
                DoorLabel(
                    id=f"d{k}", post_bearing=d.post_bearings(), pattern="a" if k == 0 else "d"
                )
                for k, d in enumerate(doors)
            )
        )
        image = render(CAMERA, doors, seed=seed * 100 + i)
        frames.append(Frame(index=i, stamp_ns=i * 50_000_000, image=image, labels=labels))
    return InMemoryFrames(CAMERA, tuple(frames), name=f"drawn-{seed}")


SPACE = SearchSpace.from_mapping(
    {
        "detector.lines.vertical_max_deg": {"grid": [10.0, 15.0, 25.0]},
        "detector.patterns.patterns_enabled": {"choice": ["abcdefgh", "abcdefghij"]},
    }
)


def test_cached_path_equals_recomputing_and_the_detector_itself() -> None:
    source = _frames(1)
    evaluator = DoorbenchEvaluator()
    configs = [apply(Params(), g) for g in SPACE.grid()]
    cache = StageCache(100)
    cached = [evaluator(p, source.load(), cache) for p in configs]
    fresh = [evaluator(p, source.load(), NoCache()) for p in configs]
    assert cached == fresh
    # upstream ran once per frame for all six configurations; lines once per line setting
    assert cache.entries("upstream") == 3 and cache.entries("lines") == 3 * 3
    assert cache.entries("detections") == 3 * 6 and 3 <= cache.entries("match") <= 3 * 6
    assert cache.hits > 0
    # the figures are those of the detector called directly, matched by the evaluation
    for p, f in zip(configs, cached, strict=True):
        tp = fp = fn = 0
        for fr in source.frames:
            m = match_frame(detect(fr.image, CAMERA, p.detector), fr.labels.doors, p.match)
            tp, fp, fn = (
                tp + len(m.true_positives),
                fp + len(m.false_positives),
                fn + len(m.false_negatives),
            )
        assert (f["tp"], f["fp"], f["fn"]) == (tp, fp, fn)
        assert f["f1"] == pytest.approx(2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 0.0)


def test_recall_at_precision_by_hand() -> None:
    # scores 0.9 tp, 0.8 tp, 0.7 fp, 0.6 tp, 0.5 fp; 5 labelled doors.
    scores, matched = [0.9, 0.8, 0.7, 0.6, 0.5], [True, True, False, True, False]
    # thresholds: >=0.9 P=1 R=1/5; >=0.8 P=1 R=2/5; >=0.7 P=2/3; >=0.6 P=3/4 R=3/5; all P=3/5
    assert recall_at_precision(scores, matched, 5, [1.0, 0.75, 0.6, 0.5]) == pytest.approx(
        [2 / 5, 3 / 5, 3 / 5, 3 / 5]
    )
    # ties stand or fall together: both at 0.8, one tp one fp -> P 1/2 at that threshold
    assert recall_at_precision([0.9, 0.8, 0.8], [True, True, False], 4, [0.9]) == [1 / 4]
    assert recall_at_precision([1.0, 1.0], [False, False], 3, [0.5]) == [0.0]


def test_objective_names() -> None:
    assert Objective.parse("recall@p0.9").figure == "recall@p0.9"
    assert Objective.parse("recall@p0.85").evaluator().floors == (0.8, 0.85, 0.9, 0.95)
    assert Objective.parse("f1_confirmed").level == "tracking"
    with pytest.raises(DoorbenchError, match="unknown objective"):
        Objective.parse("accuracy")
    with pytest.raises(DoorbenchError, match="recall@pP"):
        Objective.parse("recall@p2")


@pytest.mark.parametrize("method", ["grid", "optuna"])
def test_tune_with_holdout(method: str) -> None:
    train, held = _frames(2, n=2), _frames(3, n=2)
    store = MemoryStore()
    settings = TuneSettings(method=method, trials=4, optuna_batch=2, holdout_top=2)
    result = tune(SPACE, Objective.parse("f1"), Params(), train, store, held, settings, QUIET)
    t = result.table
    train_rows = t[t.split == "train"]
    assert result.score(result.best_hash, "train") == train_rows.f1.max()
    assert set(t[t.split == "holdout"].config) >= {result.best_hash}
    assert t.paper_default.any()  # the paper's configuration is in the table on both splits
    assert len(t[(t.split == "holdout") & t.paper_default]) == 1
    # resumed: the same search (Optuna asks the same trials again) computes nothing new
    n = len(store.records)
    again = tune(SPACE, Objective.parse("f1"), Params(), train, store, held, settings, QUIET)
    assert len(store.records) == n and again.table.equals(t)


def test_confirmed_door_figures_agree_with_the_evaluations_metrics() -> None:
    """Tracking level: the same precision and recall as ``multiframe.track_metrics`` on a
    static robot seeing the same two doors in six frames."""
    from doorbench.evaluate.multiframe import evaluate_tracks, track_metrics
    from doorbench.evaluate.tables import FrameResult
    from doorbench.tune.tuning import tracking_figures

    doors = [Door(40.0, 1.8, frame_m=0.06), Door(-120.0, 2.2, frame_m=0.06)]
    labels = FrameLabels(
        doors=tuple(
            DoorLabel(id=f"d{k}", post_bearing=d.post_bearings(), pattern="a")
            for k, d in enumerate(doors)
        ),
        sequence="static",
    )
    frames = tuple(
        Frame(index=i, stamp_ns=i * 50_000_000, image=render(CAMERA, doors, seed=i), labels=labels)
        for i in range(6)
    )
    data = InMemoryFrames(CAMERA, frames).load()
    for confirm in (2, 3, 7):
        p = apply(Params(), {"tracker.confirm_frames": confirm})
        dets = [detect(f.image, CAMERA, p.detector) for f in frames]
        ours = tracking_figures(p, data.frames, dets)
        if confirm == 7:  # nothing can be confirmed in six frames
            assert ours["confirmed_tracks"] == 0 and ours["confirmed_recall"] == 0
            continue
        results = [
            FrameResult(f.index, f.stamp_ns, f.labels, None, None, False, (), {"split": tuple(d)})
            for f, d in zip(frames, dets, strict=True)
        ]
        theirs = track_metrics(evaluate_tracks(results, p), p.match)
        assert ours["confirmed_precision"] == pytest.approx(theirs["precision"]["value"] or 0.0)
        assert ours["confirmed_recall"] == pytest.approx(theirs["recall"]["value"] or 0.0)
        assert ours["confirmed_tracks"] == theirs["confirmed_tracks"] > 0
