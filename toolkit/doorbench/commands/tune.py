"""``doorbench tune``: search thresholds, check them on held-out frames, and sweep the papers'
choices; resumable, on local processes or a Dask cluster."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from doorbench import config
from doorbench.argtypes import non_negative_int, positive_int
from doorbench.data.arguments import add_recording_arguments, spec_from_args
from doorbench.data.spec import RecordingSpec
from doorbench.errors import DoorbenchError
from doorbench.params import read_yaml
from doorbench.provenance import provenance
from doorbench.report import papers_choices as papers_choices_report
from doorbench.report import tuning as tuning_report
from doorbench.report.folder import check_output_folder
from doorbench.report.html import write_html
from doorbench.report.outputs import write_metrics
from doorbench.report.pdf import write_pdf
from doorbench.report.section import Section
from doorbench.tune import papers_choices, tuning
from doorbench.tune.store import JsonlStore, RecordingFrames
from doorbench.tune.sweep import Execution, SearchSpace, frame_blocks

FRAME_BLOCK = 20  # --frames takes blocks of consecutive frames: the tracker needs sequences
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
    add_recording_arguments(p)
    p.add_argument(
        "--holdout", type=Path, help="held-out recording to check the best ones on (read with "
        "the same topics and pairing options)"
    )  # fmt: skip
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
    p.add_argument(
        "--scheduler", type=scheduler_address, help="address of an existing Dask scheduler, "
        "tcp://HOST:PORT"
    )  # fmt: skip
    p.add_argument(
        "--batch-size", type=positive_int, default=1, help="configurations per task (default 1)"
    )


def scheduler_address(text: str) -> str:
    """``tcp://HOST:PORT`` (or ``HOST:PORT``) with a port number, else a usage error."""
    address = text if "://" in text else f"tcp://{text}"
    scheme, _, rest = address.partition("://")
    host, _, port = rest.rpartition(":")
    if scheme not in ("tcp", "tls", "inproc", "ucx") or not host or not port.isdigit():
        raise argparse.ArgumentTypeError(f"{text!r} is not a scheduler address tcp://HOST:PORT")
    return address


def _source(spec: RecordingSpec, frames: int) -> RecordingFrames:
    if not spec.path.exists():
        raise DoorbenchError(f"{spec.path}: no such recording")
    if spec.labels is not None and not spec.labels.exists():
        raise DoorbenchError(f"{spec.labels}: no such labels file")
    indices = frame_blocks(len(spec.open()), frames, FRAME_BLOCK) if frames else None
    return RecordingFrames(spec, indices)


def _load_space(path: Path, base: config.Params) -> SearchSpace:
    data = read_yaml(path, "the search space")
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
    check_output_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    store = JsonlStore(out / "results.jsonl")
    with store.locked():
        if store.dropped_partial_line:
            print(f"{store.path}: dropped a half-written last line (an interrupted run)")
        written = _tune(args, base, out, best_path, store)
    for name in OUTPUTS:  # an earlier search's files this one did not write again
        if out / name not in written and (out / name).exists():
            (out / name).unlink()
    return 0


OUTPUTS = ("results.csv", "best.yaml", "papers_choices.csv", "metrics.json", "report.html",
           "report.pdf")  # fmt: skip


def _tune(
    args: argparse.Namespace, base: config.Params, out: Path, best_path: Path, store: JsonlStore
) -> set[Path]:
    """The search and the papers' choices; returns the files written."""
    written = {out / "metrics.json", out / "report.html", out / "report.pdf"}
    execution = Execution(
        workers=args.workers,
        scheduler=args.scheduler,
        batch_size=args.batch_size,
        progress=not args.no_progress,
    )
    spec = spec_from_args(args)
    train = _source(spec, args.frames)
    metrics: dict[str, Any] = provenance(
        "tune", {"recording": args.recording, "labels": args.labels, "holdout": args.holdout}
    )
    print(
        f"{len(store)} stored results in {store.path} (reused where the frames, figures and "
        f"doorbench's code are the same; progress bars start at those); on "
        f"{execution.describe()}"
    )
    sections: list[Section] = []
    lines = []
    if args.space:
        space = _load_space(args.space, base)
        held = (
            _source(spec.with_path(args.holdout, args.holdout_labels), args.frames)
            if args.holdout
            else None
        )
        settings = tuning.TuneSettings(method=args.method, trials=args.trials, seed=args.seed)
        objective = tuning.Objective.parse(args.objective)
        result = tuning.tune(space, objective, base, train, store, held, settings, execution)
        result.table.to_csv(out / "results.csv", index=False)
        written.add(out / "results.csv")
        config.save(result.best, best_path)
        written.add(best_path)
        metrics["search"] = {
            "objective": objective.name, "method": args.method, "configurations": len(
                result.table[result.table.split == "train"]),
            "best_config": result.best_hash,
            "best_train": result.score(result.best_hash, "train"),
            "best_holdout": result.score(result.best_hash, "holdout") if held else None,
        }  # fmt: skip
        sections += tuning_report.sections(result)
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
        written.add(out / "papers_choices.csv")
        metrics["papers_choices"] = papers_choices.verdicts(pc)
        sections += papers_choices_report.sections(pc)
        for p in pc.plans:
            if not p.skipped:
                lines.append(f"  {p.choice.label}: {papers_choices.verdict(p, pc.rows).text}")
        lines.insert(0, f"papers' choices: {out / 'papers_choices.csv'}")
    title = f"doorbench tuning: {args.recording.name}"
    meta = [("recording", str(args.recording)), ("held-out", str(args.holdout or "–")),
            ("run on", execution.describe())]  # fmt: skip
    write_metrics(out / "metrics.json", metrics)
    write_html(out / "report.html", title, sections, meta)
    write_pdf(out / "report.pdf", title, sections, meta)
    lines += [f"  report: {out / 'report.html'}", f"  report: {out / 'report.pdf'}"]
    print("\n".join(lines))
    return written
