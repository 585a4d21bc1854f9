"""Everything ``doorbench eval`` leaves in its report folder: metrics.json, the tidy tables,
params.yaml, report.html and report.pdf, built from one evaluation run."""

from __future__ import annotations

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


def jsonable(value: Any) -> Any:
    """Plain JSON values; NaN becomes null so the file stays valid JSON."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_metrics(path: Path, metrics: dict[str, Any]) -> None:
    path.write_text(json.dumps(jsonable(metrics), indent=1, sort_keys=True) + "\n")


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


def evaluate(
    recording: Path,
    out: Path,
    params: config.Params,
    labels: Path | None = None,
    workers: int = 2,
    progress: bool = True,
    providers: Sequence[SectionProvider] = PROVIDERS,
    label_tolerance_s: float | None = None,
) -> Evaluation:
    """Run, summarise and write every output; returns the evaluation."""
    if not recording.exists():
        raise DoorbenchError(f"{recording}: no such recording")
    if workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {workers}")
    start = time.perf_counter()
    result = run_dataset(
        recording,
        params,
        labels=labels,
        workers=workers,
        progress=progress,
        label_tolerance_s=label_tolerance_s,
    )
    ev = summarise(result)
    ev.seconds["detection and metrics"] = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    rec = open_recording(recording, labels=labels, label_tolerance_s=label_tolerance_s)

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
