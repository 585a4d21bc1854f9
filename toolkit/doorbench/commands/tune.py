"""``doorbench tune``: search thresholds, check them on held-out frames, and sweep the papers'
choices; resumable, on local processes or a Dask cluster."""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from doorbench import config
from doorbench.argtypes import non_negative_int, positive_int
from doorbench.data.sweep_store import JsonlStore, RecordingFrames
from doorbench.errors import DoorbenchError
from doorbench.evaluate import papers_choices, tuning
from doorbench.evaluate.sweep import Execution, SearchSpace, frame_blocks
from doorbench.report.html import write_html
from doorbench.report.pdf import write_pdf
from doorbench.report.section import Section

FRAME_BLOCK = 20  # --frames takes blocks of consecutive frames: the tracker needs sequences
HELP = "tune thresholds (grid, random, Optuna) and sweep the papers' choices"
DESCRIPTION = """\
Search detector, tracker or classifier thresholds on a labelled recording, check the best
ones on a held-out recording, and sweep every threshold the papers chose one at a time.

The search space is YAML, dotted parameter names to domains:
  detector.lines.vertical_max_deg: {grid: [10, 15, 20]}
  detector.lines.split_tolerance: {uniform: [1.0, 3.0], steps: 5}   # steps: for grid search
  detector.patterns.patterns_enabled: {choice: [abcdefgh, abcdefghij]}
  tracker.confirm_frames: {int: [2, 6]}
Objectives: f1 (single-frame detections), recall@p0.9 (recall at a precision floor),
f1_confirmed (tracked, confirmed doors), bayes_accuracy (Lee's classifier).

Writes to --out (a folder; or NAME.yaml: best parameters there, the rest in NAME/):
results.csv (every configuration's figures, both splits), best.yaml (takes
`doorbench eval --params`), results.jsonl (the resumable store: rerun the same command
after an interruption and finished configurations are not computed again),
papers_choices.csv, report.html and report.pdf.

Local worker processes by default (--workers). With --scheduler the configurations run on
an existing Dask cluster; its workers open the recording themselves, at the same path (a
shared file system), and keep their frames and stage caches between configurations.

examples:
  doorbench tune data/default.mcap --space space.yaml --objective f1 --out tuned.yaml
  doorbench tune train.mcap --holdout held.mcap --space space.yaml --method optuna \\
      --trials 100 --out reports/tune-optuna --workers 2
  doorbench tune data/default.mcap --papers-choices --out reports/tune --workers 2
  doorbench tune data/default.mcap --space space.yaml --scheduler tcp://10.0.0.5:8786 --out t
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", type=Path, help="labelled MCAP recording to tune on")
    p.add_argument("--holdout", type=Path, help="held-out recording to check the best ones on")
    p.add_argument("--labels", type=Path, help="external JSON Lines labels of the recording")
    p.add_argument("--holdout-labels", type=Path, help="external labels of the held-out one")
    p.add_argument("--space", type=Path, help="search space YAML (see above)")
    p.add_argument(
        "--objective", default="f1", help="f1, recall@p0.9, f1_confirmed or bayes_accuracy"
    )
    p.add_argument("--method", choices=("grid", "random", "optuna"), default="grid")
    p.add_argument(
        "--trials", type=positive_int, default=50, help="configurations for random/optuna"
    )
    p.add_argument(
        "--seed", type=non_negative_int, default=0, help="seed of random and Optuna searches"
    )
    p.add_argument(
        "--params", type=Path, help="base parameters of the search (default: the papers'); the "
        "papers' choices always sweep around the papers' values, with its matching settings"
    )  # fmt: skip
    p.add_argument("--papers-choices", action="store_true", help="sweep the papers' thresholds")
    p.add_argument(
        "--frames", type=non_negative_int, default=0, help="use about N frames, in blocks of "
        f"{FRAME_BLOCK} consecutive frames spread over the recording (0: all)"
    )  # fmt: skip
    p.add_argument("--out", type=Path, required=True, help="output folder (or NAME.yaml)")
    p.add_argument(
        "--workers", type=positive_int, default=2, help="local worker processes (default 2)"
    )
    p.add_argument("--scheduler", help="address of an existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument(
        "--batch-size", type=positive_int, default=1, help="configurations per task (default 1)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _source(path: Path, labels: Path | None, frames: int) -> RecordingFrames:
    if not path.exists():
        raise DoorbenchError(f"{path}: no such recording")
    if labels is not None and not labels.exists():
        raise DoorbenchError(f"{labels}: no such labels file")
    indices = None
    if frames:
        from doorbench.data.reader import open_recording

        indices = frame_blocks(len(open_recording(path, labels=labels)), frames, FRAME_BLOCK)
    return RecordingFrames(path, indices, labels)


def _load_space(path: Path, base: config.Params) -> SearchSpace:
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise DoorbenchError(f"{path}: cannot read the search space ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise DoorbenchError(f"{path}: not valid YAML ({exc})") from exc
    return SearchSpace.from_mapping(data, where=str(path), base=base)


def run(args: argparse.Namespace) -> int:
    if not args.space and not args.papers_choices:
        raise DoorbenchError("give --space SPACE.yaml, --papers-choices, or both")
    if args.workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {args.workers}")
    base = config.load(args.params) if args.params else config.Params()
    out, best_path = args.out, args.out / "best.yaml"
    if out.suffix in (".yaml", ".yml"):
        out, best_path = out.with_suffix(""), out
    out.mkdir(parents=True, exist_ok=True)
    store = JsonlStore(out / "results.jsonl")
    if store.dropped_partial_line:
        print(f"{store.path}: dropped a half-written last line (an interrupted run)")
    execution = Execution(
        workers=args.workers,
        scheduler=args.scheduler,
        batch_size=args.batch_size,
        progress=not args.no_progress,
    )
    train = _source(args.recording, args.labels, args.frames)
    print(
        f"{len(store)} stored results in {store.path} (reused where the frames, figures and "
        f"doorbench's code are the same; progress bars start at those); on "
        f"{execution.describe()}"
    )
    sections: list[Section] = []
    lines = []
    if args.space:
        space = _load_space(args.space, base)
        held = _source(args.holdout, args.holdout_labels, args.frames) if args.holdout else None
        settings = tuning.TuneSettings(method=args.method, trials=args.trials, seed=args.seed)
        objective = tuning.Objective.parse(args.objective)
        result = tuning.tune(space, objective, base, train, store, held, settings, execution)
        result.table.to_csv(out / "results.csv", index=False)
        config.save(result.best, best_path)
        sections += tuning.sections(result)
        lines += [
            f"best {objective.name} on {args.recording.name}: "
            f"{result.score(result.best_hash, 'train'):.3f} ({result.best_hash})",
            f"  best parameters: {best_path}",
            f"  results: {out / 'results.csv'}",
        ]
        if held is not None:
            score = result.score(result.best_hash, "holdout")
            lines.insert(1, f"  held-out ({args.holdout.name}): {score:.3f}")
    if args.papers_choices:
        frames = "all" if train.indices is None else f"{len(train.indices)} (in blocks)"
        pc = papers_choices.run_papers_choices(
            config.Params(match=base.match), train, store, execution,
            frames=f"{frames} frames of {args.recording.name}",
        )  # fmt: skip
        pc.rows.to_csv(out / "papers_choices.csv", index=False)
        sections += papers_choices.sections(pc)
        for p in pc.plans:
            if not p.skipped:
                lines.append(f"  {p.choice.label}: {papers_choices.verdict(p, pc.rows).text}")
        lines.insert(0, f"papers' choices: {out / 'papers_choices.csv'}")
    title = f"doorbench tuning: {args.recording.name}"
    meta = [("recording", str(args.recording)), ("held-out", str(args.holdout or "–")),
            ("run on", execution.describe())]  # fmt: skip
    write_html(out / "report.html", title, sections, meta)
    write_pdf(out / "report.pdf", title, sections, meta)
    lines += [f"  report: {out / 'report.html'}", f"  report: {out / 'report.pdf'}"]
    print("\n".join(lines))
    return 0
