"""Every figure of an evaluation in one place: the tables, the metrics and what was skipped.

:func:`summarise` turns a :class:`~doorbench.evaluate.dataset.DatasetResult` into an
:class:`Evaluation`; ``Evaluation.metrics`` is what ``metrics.json`` holds (numbers with their
counts, nothing that depends on timing or on the number of workers).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from doorbench.evaluate.dataset import DatasetResult
from doorbench.evaluate.metrics import (
    PAPER_FALSE_NEGATIVES,
    PAPER_FALSE_POSITIVES,
    frame_metrics,
    precision,
    recall,
)
from doorbench.evaluate.multiframe import (
    MultiframeResult,
    evaluate_tracks,
    state_metrics,
    track_metrics,
)
from doorbench.evaluate.readings import ReadingsResult
from doorbench.evaluate.readings import measure as measure_readings
from doorbench.evaluate.tables import EXTRACTORS, MATCH_COLUMNS, frame_match_rows
from doorbench.params import to_mapping


@dataclass
class Evaluation:
    dataset: DatasetResult
    frames: pd.DataFrame
    labels: pd.DataFrame
    detections: pd.DataFrame
    matches: pd.DataFrame
    multiframe: MultiframeResult | None
    skipped: dict[str, str]  # part -> reason it could not be evaluated
    readings: ReadingsResult | None = None  # the papers' readings measured both ways
    metrics: dict[str, Any] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)  # wall time per part (not in metrics)

    @property
    def labelled_frames(self) -> pd.DataFrame:
        return self.frames[self.frames.labelled]


def skip_reasons(frames: pd.DataFrame, labels: pd.DataFrame) -> dict[str, str]:
    """Which parts cannot be evaluated on this recording, and why."""
    out: dict[str, str] = {}
    if not frames.labelled.any():
        out["frame-by-frame"] = (
            "the recording has no door labels (no /doors/labels messages and no --labels file)"
        )
    if not frames.has_odom.any():
        out["ekf"] = "the recording has no odometry: the EKF (Posada §3.1) needs it to predict"
    elif (
        not frames.has_ground_truth.any()
        and not labels[["robot_x", "robot_y"]].abs().to_numpy().any()
    ):
        out["ekf"] = "neither ground-truth poses nor labelled robot-in-door poses to compare with"
    if "frame-by-frame" in out:
        out["multiframe"] = out["state"] = out["baselines"] = out["frame-by-frame"]
    if not frames.has_scan.any():
        out["scan-failsafe"] = "the recording has no range scans: door state from texture only"
    return out


def summarise(result: DatasetResult) -> Evaluation:
    """Tables, tracks and metrics of a dataset run."""
    frames = result.frames_table()
    labels = result.labels_table()
    matches = result.matches_table()
    skipped = skip_reasons(frames, labels)
    multiframe = None if "multiframe" in skipped else evaluate_tracks(result.frames, result.params)
    ev = Evaluation(
        dataset=result,
        frames=frames,
        labels=labels,
        detections=result.detections_table(),
        matches=matches,
        multiframe=multiframe,
        skipped=skipped,
        readings=measure_readings(result, multiframe),
    )
    ev.metrics = _metrics(ev)
    return ev


TOLERANCES_DEG = (1.0, 2.0, 3.0, 4.0, 6.0, 8.0)  # around the design notes' 3°


def tolerance_sensitivity(r: DatasetResult) -> list[dict[str, Any]]:
    """Precision and recall of the configured split detector as the matching tolerance
    varies: how much the headline depends on the 3° choice."""
    out = []
    for tol in TOLERANCES_DEG:
        match = dataclasses.replace(r.params.match, bearing_tolerance_deg=tol)
        rows = [
            row
            for f in r.frames
            for row in frame_match_rows(f, "split", "configured", r.enabled, match)
        ]
        m = pd.DataFrame(rows, columns=MATCH_COLUMNS)
        c = match.confidence
        out.append(
            {
                "tolerance_deg": tol,
                "precision": precision(m, c).to_json(),
                "recall": recall(m, c).to_json(),
            }
        )
    return out


def _metrics(ev: Evaluation) -> dict[str, Any]:
    r, p = ev.dataset, ev.dataset.params
    out: dict[str, Any] = {
        "recording": r.recording.rsplit("/", 1)[-1],
        "frames": len(ev.frames),
        "labelled_frames": int(ev.frames.labelled.sum()),
        "detectable_doors": int(ev.labels.detectable.sum()) if len(ev.labels) else 0,
        "paper": {
            "false_positives": PAPER_FALSE_POSITIVES,
            "false_negatives": PAPER_FALSE_NEGATIVES,
        },
        "params": to_mapping(p),
        "skipped": dict(sorted(ev.skipped.items())),
    }
    if "frame-by-frame" not in ev.skipped:
        labelled = ev.labelled_frames
        out["frame_by_frame"] = {
            e: frame_metrics(ev.matches[ev.matches.extractor == e], labelled, r.enabled, p.match)
            for e in EXTRACTORS
        }
        split = ev.matches[(ev.matches.extractor == "split") & (ev.matches.run == "configured")]
        out["state"] = state_metrics(split, p.match)
        out["tolerance_sensitivity"] = tolerance_sensitivity(r)
    if ev.multiframe is not None:
        out["multiframe"] = track_metrics(ev.multiframe, p.match)
    if ev.readings is not None:
        out["readings"] = ev.readings.to_json()
    return out
