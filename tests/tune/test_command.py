"""``doorbench tune`` end to end on tiny MCAP recordings: outputs, best parameters that
``doorbench eval --params`` loads, a held-out split, a rerun that computes nothing, and
clear errors for bad input."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from doorbench import config
from doorbench.cli import main
from doorbench.data.writer import RecordingWriter
from doorbench.provenance import validate

sys.path.insert(0, str(Path(__file__).parent))
from test_tuning import CAMERA, _frames  # noqa: E402


def _recording(path: Path, seed: int, n: int = 2) -> Path:
    with RecordingWriter(path, CAMERA, {"seed": str(seed)}, image_format="png") as w:
        for frame in _frames(seed, n=n).frames:
            w.write_frame(frame)
    return path


SPACE = """\
detector.lines.vertical_max_deg: {grid: [10, 15, 20]}
detector.patterns.patterns_enabled: {choice: [abcdefgh, abcdefghij]}
"""


def test_tune_writes_results_best_params_and_resumes(tmp_path: Path, capsys) -> None:
    train, held = _recording(tmp_path / "train.mcap", 5), _recording(tmp_path / "held.mcap", 6)
    space = tmp_path / "space.yaml"
    space.write_text(SPACE)
    args = ["tune", str(train), "--holdout", str(held), "--space", str(space), "--objective",
            "f1", "--out", str(tmp_path / "tuned.yaml"), "--workers", "1",
            "--no-progress"]  # fmt: skip
    assert main(args) == 0
    out = tmp_path / "tuned"
    best = config.load(tmp_path / "tuned.yaml")  # what `doorbench eval --params` reads
    table = pd.read_csv(out / "results.csv")
    train_rows = table[table.split == "train"]
    assert len(train_rows) == 6  # the grid, which holds the paper defaults (15°, a-h)
    assert train_rows.paper_default.sum() == 1
    top = train_rows.sort_values("f1", ascending=False, kind="stable").iloc[0]
    assert best.detector.lines.vertical_max_deg == top["detector.lines.vertical_max_deg"]
    n_held = int((table.split == "holdout").sum())
    held_rows = table[table.split == "holdout"]
    ranked = train_rows.sort_values("f1", ascending=False, kind="stable")
    top5 = set(ranked.config.head(5))
    paper = train_rows.config[train_rows.paper_default].iloc[0]
    assert set(held_rows.config) == top5 | {paper}  # the five best, and the paper defaults
    assert n_held == len(top5 | {paper})
    assert (out / "report.html").stat().st_size > 1000 and (out / "report.pdf").exists()
    metrics = json.loads((out / "metrics.json").read_text())
    validate(metrics)  # the shipped schema, tune-metrics-1
    assert metrics["search"]["configurations"] == 6
    assert metrics["search"]["best_train"] == pytest.approx(float(top["f1"]))
    stored = (out / "results.jsonl").read_text().splitlines()
    assert "held-out (held.mcap)" in capsys.readouterr().out

    assert main(args) == 0  # a rerun finds everything in the store
    assert (out / "results.jsonl").read_text().splitlines() == stored
    keys = [(json.loads(line)["context"], json.loads(line)["config"]) for line in stored]
    assert len(set(keys)) == len(keys) == 6 + n_held


def test_bad_space_and_missing_recording_are_clear_errors(tmp_path: Path, capsys) -> None:
    rec = _recording(tmp_path / "r.mcap", 7)
    space = tmp_path / "space.yaml"
    space.write_text("detector.lines.vertical_angle: {grid: [10]}\n")
    assert main(["tune", str(rec), "--space", str(space), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("doorbench tune: error: ") and len(err.splitlines()) == 1
    assert "space.yaml" in err and "detector.lines.vertical_angle" in err
    assert main(["tune", str(tmp_path / "nope.mcap"), "--papers-choices", "--out", "o"]) == 2
    assert "nope.mcap: no such recording" in capsys.readouterr().err
    with pytest.raises(SystemExit) as usage:  # argparse's usage error
        main(["tune", str(rec), "--out", str(tmp_path / "o"), "--method", "annealing"])
    assert usage.value.code == 2 and "invalid choice: 'annealing'" in capsys.readouterr().err


@pytest.mark.xdist_group("dask")
def test_dask_cluster_runs_the_real_evaluator_like_local_processes(
    tmp_path: Path, dask_scheduler: str
) -> None:
    """Workers of a real LocalCluster (own processes, loopback TCP) open the recording
    themselves and run the detector: the same figures as this process."""
    from doorbench.data.spec import RecordingSpec
    from doorbench.tune.store import RecordingFrames
    from doorbench.tune.sweep import Execution, MemoryStore, apply, run_sweep
    from doorbench.tune.tuning import DoorbenchEvaluator

    source = RecordingFrames(RecordingSpec(_recording(tmp_path / "r.mcap", 8)))
    configs = [
        apply(
            config.Params(), {"detector.lines.lintel_length": ll, "detector.edges.canny_sigma": s}
        )
        for ll in ([0.05, 0.2], [0.1, 0.2])
        for s in (1.0, 1.85)
    ]
    local = run_sweep(
        configs, source, DoorbenchEvaluator(), MemoryStore(), Execution(progress=False)
    )
    remote = run_sweep(
        configs, source, DoorbenchEvaluator(), MemoryStore(),
        Execution(scheduler=dask_scheduler, progress=False),
    )  # fmt: skip
    assert remote == local
    assert len({tuple(sorted(f.items())) for f in local}) > 1  # configurations differ


def test_eval_report_section_reads_the_stored_sweep(tmp_path: Path) -> None:
    """The eval report's papers' choices: without `make tune`'s store a reduced sweep runs
    (and is stored); with every configuration stored, nothing is computed again."""
    from doorbench.data.spec import RecordingSpec
    from doorbench.report.papers_choices import sections as draw
    from doorbench.tune.papers_choices import PAPERS_CHOICES
    from doorbench.tune.threshold_study import study

    def sections(rec: Path, params: config.Params, tune_dir: Path, **kw: Any) -> list[Any]:
        return draw(study(RecordingSpec(rec), params, tune_dir / "results.jsonl", **kw))

    rec = _recording(tmp_path / "r.mcap", 9, n=3)
    chosen = [c for c in PAPERS_CHOICES if c.path in ("detector.lines.vertical_max_deg",
                                                       "bayes.entropy_threshold")]  # fmt: skip
    tune_dir = tmp_path / "reports" / "tune"
    (first,) = sections(rec, config.Params(), workers=1, tune_dir=tune_dir, progress=False,
                        choices=chosen, reduced=True)  # fmt: skip
    assert "reduced sweep" in " ".join(first.paragraphs)
    assert len(first.figures) == 1  # Lee's threshold is left to make tune
    store = tune_dir / "results.jsonl"
    assert len(store.read_text().splitlines()) == 6  # the vertical-angle values

    out = tmp_path / "tuned"  # `make tune` on the same recording
    args = ["tune", str(rec), "--papers-choices", "--out", str(out), "--workers", "1",
            "--no-progress"]  # fmt: skip
    assert main(args) == 0
    store.write_text((out / "results.jsonl").read_text())
    n = len(store.read_text().splitlines())
    (second,) = sections(rec, config.Params(), workers=1, tune_dir=tune_dir, progress=False,
                         choices=chosen, reduced=True)  # fmt: skip
    assert "read from" in " ".join(second.paragraphs)
    assert len(second.figures) == 2 and len(store.read_text().splitlines()) == n


def test_eval_sweeps_every_frame_by_default_and_reads_it_back(tmp_path: Path) -> None:
    """Without --reduced-sweep the study runs on all frames (Lee's thresholds included),
    keeps the figures in the store, and a second eval computes nothing."""
    from doorbench.data.spec import RecordingSpec
    from doorbench.tune.papers_choices import PAPERS_CHOICES
    from doorbench.tune.threshold_study import study

    rec = _recording(tmp_path / "r.mcap", 9, n=3)
    chosen = [c for c in PAPERS_CHOICES if c.path in ("detector.lines.vertical_max_deg",
                                                       "bayes.entropy_threshold")]  # fmt: skip
    store = tmp_path / "tune" / "results.jsonl"
    first = study(RecordingSpec(rec), config.Params(), store, workers=1, progress=False,
                  choices=chosen)  # fmt: skip
    assert first.frames == "all 3 frames of r.mcap" and "computed now" in first.note
    assert {p.choice.level for p in first.plans if not p.skipped} >= {"detection"}
    n = len(store.read_text().splitlines())
    second = study(RecordingSpec(rec), config.Params(), store, workers=1, progress=False,
                   choices=chosen)  # fmt: skip
    assert "read from" in second.note and len(store.read_text().splitlines()) == n
    figures = ["choice", "value", "f1", "precision", "recall"]
    assert second.rows[figures].equals(first.rows[figures])
