"""``doorbench eval``: evaluate the detector on a labelled recording and write the reports."""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from doorbench import config
from doorbench.data.reader import open_recording
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.summary import Evaluation, summarise
from doorbench.report.evaluation import (
    PROVIDERS,
    ReportInput,
    SectionProvider,
    build_sections,
    figure_index,
)
from doorbench.report.html import write_html
from doorbench.report.pdf import write_pdf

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
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", type=Path, help="MCAP recording (ros2 profile)")
    p.add_argument(
        "--labels", type=Path, help="external labels (JSON Lines); override in-file labels"
    )
    p.add_argument("--params", type=Path, help="parameters (YAML; only the keys that change)")
    p.add_argument("--out", type=Path, required=True, help="report folder, e.g. reports/NAME")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _jsonable(value: Any) -> Any:
    """Plain JSON values; NaN becomes null so the file stays valid JSON."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_metrics(path: Path, metrics: dict[str, Any]) -> None:
    path.write_text(json.dumps(_jsonable(metrics), indent=1, sort_keys=True) + "\n")


def write_tables(out: Path, ev: Evaluation) -> list[Path]:
    tables = {
        "frames": ev.frames,
        "labels": ev.labels,
        "detections": ev.detections,
        "matches": ev.matches,
    }
    if ev.multiframe is not None:
        tables["tracks"] = ev.multiframe.tracks
        tables["ekf"] = ev.multiframe.estimates
    paths = []
    for name, frame in tables.items():
        path = out / f"{name}.csv"
        frame.to_csv(path, index=False)
        paths.append(path)
    return paths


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


def evaluate(
    recording: Path,
    out: Path,
    params: config.Params,
    labels: Path | None = None,
    workers: int = 2,
    progress: bool = True,
    providers: Sequence[SectionProvider] = PROVIDERS,
) -> Evaluation:
    """Run, summarise and write every output; returns the evaluation."""
    if not recording.exists():
        raise DoorbenchError(f"{recording}: no such recording")
    if workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {workers}")
    start = time.perf_counter()
    result = run_dataset(recording, params, labels=labels, workers=workers, progress=progress)
    ev = summarise(result)
    ev.seconds["detection and metrics"] = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    rec = open_recording(recording, labels=labels)

    def images(indices: Sequence[int]) -> dict[int, np.ndarray]:
        return {f.index: f.image for f in rec.frames(list(indices))}

    inp = ReportInput(ev, recording, labels, images, progress, workers, out)
    sections = []
    for provider in providers:
        start = time.perf_counter()
        sections += build_sections(inp, [provider])
        ev.seconds[f"section {sections[-1].id}" if sections else "section"] = (
            time.perf_counter() - start
        )
    ev.metrics["figures"] = figure_index(sections)
    ev.metrics["sections"] = [
        {"id": s.id, "title": s.title, "skipped": s.skipped} for s in sections
    ]
    write_metrics(out / "metrics.json", ev.metrics)
    config.save(params, out / "params.yaml")
    write_tables(out, ev)
    title = f"doorbench evaluation: {recording.name}"
    meta = [
        ("recording", str(recording)),
        ("labels", str(labels) if labels else "in-file"),
        ("patterns enabled", result.enabled),
    ]
    write_html(out / "report.html", title, sections, meta)
    write_pdf(out / "report.pdf", title, sections, meta)
    return ev


def run(args: argparse.Namespace) -> int:
    params = config.load(args.params) if args.params else config.Params()
    start = time.perf_counter()
    ev = evaluate(args.recording, args.out, params, args.labels, args.workers, not args.no_progress)
    print("\n".join(summary_lines(ev, args.out, time.perf_counter() - start)))
    return 0
