"""``doorbench eval``: evaluate the detector on a labelled recording and write the reports."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from doorbench import config
from doorbench.argtypes import positive_int
from doorbench.commands.tune import scheduler_address
from doorbench.data.arguments import add_recording_arguments, spec_from_args
from doorbench.data.dataset_file import is_dataset, load_dataset
from doorbench.detect.registry import PAPER_DETECTOR, PLUGIN_GROUP, detector_names
from doorbench.errors import DoorbenchError
from doorbench.evaluate.summary import Evaluation
from doorbench.evaluation import evaluate, evaluate_dataset

DESCRIPTION = """\
Run the Posada et al. door detector (and the LSD and Hough baselines) over every frame of a
labelled MCAP recording, track doors over frames with odometry, and write to --out:
metrics.json (every figure with its counts), CSV tables (frames, labels, detections,
matches, tracks, ekf), report.html (self-contained) and report.pdf (same sections).
Parts the recording cannot support (no odometry, scans or ground truth) are skipped, and
the report says why.

REC may also be a dataset of many recordings: a YAML file listing them, each with its own
labels, camera, rig and topic options (see the README, "Datasets of many recordings"), or a
folder of recordings (one that is not itself a recording: no metadata.yaml, no images). Each
recording is evaluated on its own, --workers at a time or on the Dask cluster at
--scheduler, and the report gives one row per recording and the pooled figures; the other
recording options are every recording's defaults.

examples:
  doorbench eval data/default.mcap --out reports/default --workers 2
  doorbench eval my.mcap --labels labels/my.jsonl --params my.yaml --out reports/my
  doorbench eval data/default.mcap --preset paper-literal --out reports/paper-literal
  doorbench eval dataset.yaml --out reports/dataset --scheduler tcp://10.0.0.5:8786
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.epilog = (
        "detectors scored (registered, plug-ins of the entry-point group "
        f"{PLUGIN_GROUP!r} included): {', '.join(detector_names())}"
    )
    add_recording_arguments(p)
    p.add_argument("--params", type=Path, help="parameters (YAML; only the keys that change)")
    p.add_argument(
        "--preset",
        choices=sorted(config.PRESETS),
        help="start from a packaged parameter set (paper-literal: every reading at the "
        "papers' words, every non-paper gate off); --params keys override it",
    )
    p.add_argument("--out", type=Path, required=True, help="report folder, e.g. reports/NAME")
    p.add_argument("--workers", type=positive_int, default=2, help="worker processes (default 2)")
    p.add_argument(
        "--scheduler", type=scheduler_address, help="a dataset's recordings on the Dask "
        "scheduler at tcp://HOST:PORT instead of --workers local processes"
    )  # fmt: skip
    p.add_argument(
        "--detections", type=Path, metavar="D.mcap|D.jsonl", help="another detector's output "
        "to score beside doorbench's (DoorDetections MCAP as `doorbench detect --out` writes, "
        "or JSON Lines; see the README)"
    )  # fmt: skip
    p.add_argument(
        "--sweep-store", type=Path, metavar="RESULTS.jsonl", help="the stored papers'-choices "
        "sweep to read (default: tune/results.jsonl beside --out, where `make tune` writes)"
    )  # fmt: skip
    p.add_argument(
        "--reduced-sweep", action="store_true", help="when the sweep store lacks the papers' "
        "choices, sweep them on 30 frames only (quick, and the verdicts say so) instead of all"
    )  # fmt: skip


def summary_lines(ev: Evaluation, out: Path, seconds: float) -> list[str]:
    """The one-screen summary printed at the end."""
    m = ev.metrics
    lines = [
        f"doorbench eval: {m['recording']}: {m['frames']} frames, "
        f"{m['labelled_frames']} labelled, {seconds:.1f} s"
    ]
    fbf = m.get("frame_by_frame")
    if fbf:
        heads = ("precision", "recall", "img false door", "img missed door")
        lines.append(f"  {'extractor':<9} " + " ".join(f"{h:>16}" for h in heads))
        for e, r in fbf.items():
            pr = r["paper_rates"]
            cells = (r["precision"], r["recall"], pr["images_with_false_door"],
                     pr["images_with_missed_door"])  # fmt: skip
            lines.append(f"  {e:<9} " + " ".join(f"{_rate(c):>16}" for c in cells))
        split = fbf["split"]["paper_rates"]
        lines.append(
            "  paper (Posada §4): 3 % false positives, 5 % false negatives; per detection "
            f"{_rate(split['false_positive_detections'])} / {_rate(split['false_negative_doors'])}"
        )
    only = m.get("detections_only")
    if only:
        lines.append(
            "  no labels, detections only: "
            + ", ".join(
                f"{e} {only[e]['detections']} in {only[e]['frames_with_detections']} frames"
                for e in ("split", "lsd", "hough")
            )
        )
    mf = m.get("multiframe")
    if mf:
        lines.append(
            f"  tracks: precision {_rate(mf['precision'])}, recall {_rate(mf['recall'])}, "
            f"{mf['identity_switches']} identity switches"
        )
    lines.append(
        "  time: " + ", ".join(f"{k} {v:.1f} s" for k, v in ev.seconds.items() if v >= 0.5)
    )
    for part, reason in m["skipped"].items():
        lines.append(f"  skipped {part}: {reason}")
    damage = m.get("damage", {}).get("report", [])
    if damage:
        lines.append(f"  damage: {len(damage)} problem(s) in the recording, e.g. {damage[0]}")
    stamps = m.get("damage", {}).get("stamps", {})
    if any(stamps.values()):
        conflicts = ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in stamps.items())
        lines.append(f"  stamps in conflict (frames skipped): {conflicts}")
    lines += [f"  {note}" for note in ev.dataset.label_notes]
    if "verdicts" in m:
        lines.append(f"  verdicts: {m['verdicts']}")
    told = {k: n for k, n in m.get("unknown", {}).items() if k != "door_views" and n}
    if told:
        lines.append(
            "  unknown in the labels: "
            + ", ".join(f"{k} {n}" for k, n in told.items())
            + f" (of {m['unknown']['door_views']} door views; counted only where known)"
        )
    lines += dataset_lines(m)
    lines += [
        f"  report: {out / 'report.html'}",
        f"  report: {out / 'report.pdf'}",
        f"  metrics: {out / 'metrics.json'}",
    ]
    return lines


def dataset_lines(m: dict[str, Any]) -> list[str]:
    """A dataset's recordings, one line each, and the pooled line."""
    block = m.get("dataset")
    if not block:
        return []
    out = [f"  {'recording':<24} {'frames':>7} {PAPER_DETECTOR + ' precision':>22} {'recall':>16}"]
    for row in [*block["recordings"], block["pooled"]]:
        d = row[PAPER_DETECTOR]
        out.append(
            f"  {row['recording'][:24]:<24} {row['frames']:>7} {_rate(d['precision']):>22} "
            f"{_rate(d['recall']):>16}"
        )
    return out


def _rate(j: dict[str, Any]) -> str:
    return "–" if j["value"] is None else f"{j['value']:.2f} ({j['k']}/{j['n']})"


def run(args: argparse.Namespace) -> int:
    params = config.load(args.params, args.preset)
    start = time.perf_counter()
    if is_dataset(args.recording):
        ev = _dataset(args, params)
        print("\n".join(summary_lines(ev, args.out, time.perf_counter() - start)))
        return 1 if args.strict and ev.metrics["damage"]["damaged"] else 0
    if args.scheduler:
        raise DoorbenchError("--scheduler: only a dataset's recordings run on a Dask cluster")
    ev = evaluate(
        spec_from_args(args), args.out, params, args.workers, not args.no_progress,
        sweep_store=args.sweep_store, detections=args.detections,
        reduced_sweep=args.reduced_sweep,
    )  # fmt: skip
    print("\n".join(summary_lines(ev, args.out, time.perf_counter() - start)))
    return 1 if args.strict and ev.metrics["damage"]["damaged"] else 0


def _dataset(args: argparse.Namespace, params: config.Params) -> Evaluation:
    for option in ("detections", "sweep_store"):
        if getattr(args, option) is not None:
            raise DoorbenchError(
                f"--{option.replace('_', '-')}: one recording's; evaluate that recording on its own"
            )
    entries = load_dataset(args.recording, spec_from_args(args))
    return evaluate_dataset(
        args.recording, entries, args.out, params, args.workers, not args.no_progress,
        scheduler=args.scheduler,
    )  # fmt: skip
