"""``doorbench eval``: evaluate the detector on a labelled recording and write the reports."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from doorbench import config
from doorbench.evaluate.summary import Evaluation
from doorbench.report.outputs import evaluate

HELP = "evaluate door detection on a labelled recording; write HTML and PDF reports"
DESCRIPTION = """\
Run the Posada et al. door detector (and the LSD and Hough baselines) over every frame of a
labelled MCAP recording, track doors over frames with odometry, and write to --out:
metrics.json (every figure with its counts), CSV tables (frames, labels, detections,
matches, tracks, ekf), report.html (self-contained) and report.pdf (same sections).
Parts the recording cannot support (no odometry, scans or ground truth) are skipped, and
the report says why.

examples:
  doorbench eval data/default.mcap --out reports/default --workers 2
  doorbench eval my.mcap --labels labels/my.jsonl --params my.yaml --out reports/my
  doorbench eval data/default.mcap --preset paper-literal --out reports/paper-literal
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", type=Path, help="MCAP recording (ros2 profile)")
    p.add_argument(
        "--labels", type=Path, help="external labels (JSON Lines); override in-file labels"
    )
    p.add_argument("--params", type=Path, help="parameters (YAML; only the keys that change)")
    p.add_argument(
        "--preset",
        choices=sorted(config.PRESETS),
        help="start from a packaged parameter set (paper-literal: every reading at the "
        "papers' words, every non-paper gate off); --params keys override it",
    )
    p.add_argument("--out", type=Path, required=True, help="report folder, e.g. reports/NAME")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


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
    lines += [
        f"  report: {out / 'report.html'}",
        f"  report: {out / 'report.pdf'}",
        f"  metrics: {out / 'metrics.json'}",
    ]
    return lines


def _rate(j: dict[str, Any]) -> str:
    return "–" if j["value"] is None else f"{j['value']:.2f} ({j['k']}/{j['n']})"


def run(args: argparse.Namespace) -> int:
    params = config.load(args.params, args.preset)
    start = time.perf_counter()
    ev = evaluate(args.recording, args.out, params, args.labels, args.workers, not args.no_progress)
    print("\n".join(summary_lines(ev, args.out, time.perf_counter() - start)))
    return 0
