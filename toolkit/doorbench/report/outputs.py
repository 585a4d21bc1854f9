"""Everything ``doorbench eval`` leaves in its report folder: metrics.json, the tidy tables,
params.yaml, report.html and report.pdf, written from one evaluation and its sections."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from doorbench import config
from doorbench.config import Params
from doorbench.evaluate.summary import Evaluation
from doorbench.report.html import write_html
from doorbench.report.pdf import write_pdf
from doorbench.report.section import Section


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


def write_outputs(
    out: Path,
    ev: Evaluation,
    params: Params,
    title: str,
    sections: Sequence[Section],
    meta: Sequence[tuple[str, str]],
) -> None:
    """metrics.json, params.yaml, the tidy tables, report.html and report.pdf in ``out``."""
    write_metrics(out / "metrics.json", ev.metrics)
    config.save(params, out / "params.yaml")
    write_tables(out, ev)
    write_html(out / "report.html", title, sections, meta)
    write_pdf(out / "report.pdf", title, sections, meta)
