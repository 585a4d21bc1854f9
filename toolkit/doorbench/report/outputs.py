"""Everything ``doorbench eval`` leaves in its report folder: metrics.json, the tidy tables,
params.yaml, report.html and report.pdf, written from one evaluation and its sections."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from doorbench import config
from doorbench.config import Params
from doorbench.evaluate.summary import Evaluation
from doorbench.evaluate.trajectory import tum_text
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
    if ev.mot is not None:
        tables["tracking_detailed"] = ev.mot  # TrackEval's per-sequence file
    paths = []
    for name, frame in tables.items():
        path = out / f"{name}.csv"
        with_units(frame).to_csv(path, index=False)
        paths.append(path)
    if ev.mot is not None and len(ev.mot):
        paths.append(write_tracking_summary(out / "tracking_summary.txt", ev.mot))
    if ev.multiframe is not None and len(ev.multiframe.estimates):
        paths += write_tum(ev.multiframe.estimates, out / "trajectories")
    return paths


# one convention in every file a user reads: metres and degrees, the unit in the column name
RADIANS = ("post_bearing_0", "post_bearing_1", "robot_theta", "theta", "z_theta", "true_theta")
METRES = ("robot_x", "robot_y", "x", "y", "z_x", "z_y", "true_x", "true_y")


def with_units(table: pd.DataFrame) -> pd.DataFrame:
    """The table as written: angles in degrees and lengths in metres, each column named with
    its unit (the tables in memory keep radians, as the code computes)."""
    names = {c: f"{c}_deg" for c in RADIANS} | {c: f"{c}_m" for c in METRES}
    degrees = {c: np.degrees(table[c].astype(float)) for c in RADIANS if c in table}
    # assign: only the converted columns are new, the rest are the table's (no copy of it)
    return table.assign(**degrees).rename(columns={c: n for c, n in names.items() if c in table})


def write_tracking_summary(path: Path, mot: pd.DataFrame) -> Path:
    """TrackEval's ``*_summary.txt``: the combined figures, names on one line, values below."""
    combined = mot[mot.sequence == "COMBINED"].drop(columns="sequence").iloc[0]
    path.write_text(
        " ".join(combined.index) + "\n" + " ".join(f"{v:.6g}" for v in combined) + "\n"
    )
    return path


def write_tum(estimates: pd.DataFrame, folder: Path) -> list[Path]:
    """``run<R>-track<T>-<door>.est.tum`` and ``.true.tum`` per tracked door; their stamps
    are seconds from the run's first frame."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for (run, track, door), g in estimates.groupby(["run", "track", "door_id"], sort=True):
        g = g.sort_values("t_s", kind="stable").drop_duplicates("t_s")
        safe = re.sub(r"[^A-Za-z0-9._-]+", "_", str(door)).strip("_") or "door"
        stem = folder / f"run{run}-track{track}-{safe}"
        for suffix, cols in ((".est.tum", ("x", "y", "theta")),
                             (".true.tum", ("true_x", "true_y", "true_theta"))):  # fmt: skip
            path = stem.with_name(stem.name + suffix)
            path.write_text(tum_text(g.t_s.to_numpy(), *(g[c].to_numpy() for c in cols)))
            written.append(path)
    return written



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
