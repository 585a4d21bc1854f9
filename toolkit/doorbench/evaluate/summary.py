"""Every figure of an evaluation in one place: the tables, the metrics and what was skipped.

:func:`summarise` turns a :class:`~doorbench.evaluate.dataset.DatasetResult` into an
:class:`Evaluation`; ``Evaluation.metrics`` is what ``metrics.json`` holds (numbers with their
counts, nothing that depends on timing or on the number of workers).

A part the recording cannot support is skipped with the reason (:func:`skip_reasons`): with
no labels the evaluation is of detections only (counts, no rates, no verdicts); with no
odometry there is no tracking; with fewer than :data:`MIN_VERDICT_FRAMES` labelled frames
the verdicts are marked as resting on too few frames. Label fields a person left unknown are
counted (``unknown``), and each figure that needs one counts only the known values.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from doorbench.data.damage import stamp_counts
from doorbench.detect.registry import PAPER_DETECTOR, detector_names, scored_patterns
from doorbench.evaluate.dataset import DatasetResult
from doorbench.evaluate.metrics import (
    PAPER_FALSE_NEGATIVES,
    PAPER_FALSE_POSITIVES,
    frame_metrics,
    precision,
    recall,
)
from doorbench.evaluate.mot import mot_table
from doorbench.evaluate.multiframe import (
    MultiframeResult,
    evaluate_tracks,
    state_metrics,
    track_metrics,
)
from doorbench.evaluate.precision_recall import PrCurve, curves, scored_matches
from doorbench.evaluate.readings import ReadingsResult
from doorbench.evaluate.readings import measure as measure_readings
from doorbench.evaluate.rejections import rejection_counts
from doorbench.evaluate.tables import MATCH_COLUMNS, frame_match_rows, table_of
from doorbench.evaluate.trajectory import error_statistics
from doorbench.label_rules import UNKNOWABLE, unknown_fields
from doorbench.params import to_mapping
from doorbench.records import PATTERNS

NO_LABELS = (
    "no labels: the recording has no door labels (no /doors/labels messages and no --labels "
    "file), so only detections are counted"
)
# Below this many labelled frames a verdict (a claim of the paper held or not) is marked as
# resting on too few frames: Posada §4 reports its rates on 1000 labelled images.
MIN_VERDICT_FRAMES = 100


@dataclass
class Evaluation:
    dataset: DatasetResult
    frames: pd.DataFrame
    labels: pd.DataFrame
    detections: pd.DataFrame
    matches: pd.DataFrame
    multiframe: MultiframeResult | None
    skipped: dict[str, str]  # part -> reason it could not be evaluated
    curves: dict[str, dict[str, PrCurve]] = field(default_factory=dict)  # detector -> pattern
    mot: pd.DataFrame | None = None  # CLEAR MOT, IDF1, HOTA per run and combined
    readings: ReadingsResult | None = None  # the papers' readings measured both ways
    metrics: dict[str, Any] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)  # wall time per part (not in metrics)

    @property
    def labelled_frames(self) -> pd.DataFrame:
        return self.frames[self.frames.labelled]

    @property
    def verdict_caveat(self) -> str:
        """'' or why the verdicts cannot be trusted: "too few frames (N)"."""
        n = int(self.frames.labelled.sum()) if len(self.frames) else 0
        return f"too few frames ({n})" if 0 < n < MIN_VERDICT_FRAMES else ""


def skip_reasons(frames: pd.DataFrame, labels: pd.DataFrame) -> dict[str, str]:
    """Which parts cannot be evaluated on this recording, and why."""
    out: dict[str, str] = {}
    if not len(frames) or not frames.labelled.any():
        out["frame-by-frame"] = NO_LABELS
    if not len(frames) or not frames.has_odom.any():
        out["ekf"] = "the recording has no odometry: the EKF (Posada §3.1) needs it to predict"
        out["multiframe"] = (
            "the recording has no odometry: tracking (Posada §3.1) predicts each door's bearing "
            "from the robot's motion"
        )
    elif (
        not frames.has_ground_truth.any()
        and not labels[["robot_x", "robot_y"]].abs().to_numpy().any()
    ):
        out["ekf"] = "neither ground-truth poses nor labelled robot-in-door poses to compare with"
    if "frame-by-frame" in out:
        out["multiframe"] = out["state"] = out["baselines"] = out["frame-by-frame"]
        out["papers-choices"] = out["frame-by-frame"]
    if not len(frames) or not frames.has_scan.any():
        out["scan-failsafe"] = "the recording has no range scans: door state from texture only"
    return out


def summarise(result: DatasetResult, tracks: MultiframeResult | None = None) -> Evaluation:
    """Tables, tracks and metrics of a dataset run; ``tracks``: the tracks when made
    elsewhere (many recordings pooled, each tracked on its own), else they are made here."""
    frames = result.frames_table()
    labels = result.labels_table()
    matches = result.matches_table()
    skipped = skip_reasons(frames, labels)
    multiframe = None
    if "multiframe" not in skipped:
        multiframe = tracks if tracks is not None else evaluate_tracks(result.frames, result.params)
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
    if "frame-by-frame" not in skipped:
        scored = scored_matches(matches, ev.detections)
        ev.curves = {e: curves(scored, e) for e in detector_names()}
    if multiframe is not None:
        ev.mot = mot_table(multiframe.runs, result.params.match)
    ev.metrics = _metrics(ev)
    return ev


TOLERANCES_DEG = (1.0, 2.0, 3.0, 4.0, 6.0, 8.0)  # around the design notes' 3°


def tolerance_sensitivity(r: DatasetResult) -> list[dict[str, Any]]:
    """Precision and recall of the configured split detector as the matching tolerance
    varies: how much the headline depends on the 3° choice."""
    out = []
    for tol in TOLERANCES_DEG:
        match = dataclasses.replace(r.params.match, bearing_tolerance_deg=tol)
        rows = (
            row
            for f in r.frames
            for row in frame_match_rows(f, PAPER_DETECTOR, "configured", r.enabled, match)
        )
        m = table_of(rows, MATCH_COLUMNS)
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
        "damage": {
            "damaged": bool(r.damage),
            "frames_skipped": sum(line.startswith("skipped frame") for line in r.damage),
            "report": list(r.damage),
            "stamps": stamp_counts(r.damage),
        },
    }
    if r.external_labels:
        out["external_labels"] = dict(r.external_labels)
    if ev.verdict_caveat:
        out["verdicts"] = f"{ev.verdict_caveat}: fewer than {MIN_VERDICT_FRAMES} labelled frames"
    out["unknown"] = unknown_counts(r)
    out["rejections"] = rejection_counts(r.frames, r.enabled, p.match)
    if "frame-by-frame" in ev.skipped:
        out["detections_only"] = detection_counts(ev.detections, len(ev.frames))
    else:
        labelled = ev.labelled_frames
        out["frame_by_frame"] = {
            e: frame_metrics(
                ev.matches[ev.matches.extractor == e], labelled, scored_patterns(e, r.enabled),
                p.match,
            )
            | {"average_precision": {k: c.to_json() for k, c in ev.curves[e].items()}}
            for e in detector_names()
        }
        paper = ev.matches.extractor == PAPER_DETECTOR
        split = ev.matches[paper & (ev.matches.run == "configured")]
        out["state"] = state_metrics(split, p.match)
        out["tolerance_sensitivity"] = tolerance_sensitivity(r)
    if ev.multiframe is not None:
        out["multiframe"] = track_metrics(ev.multiframe, p.match)
        errors = ev.multiframe.estimates.get("position_error_m", pd.Series(dtype=float))
        out["multiframe"]["ekf"]["position_error_m_stats"] = {
            k: round(v, 6) for k, v in error_statistics(errors.to_numpy(float)).items()
        }
        if ev.mot is not None:
            out["multiframe"]["mot"] = ev.mot.round(6).to_dict("records")
    if ev.readings is not None:
        out["readings"] = ev.readings.to_json()
    return out


def unknown_counts(r: DatasetResult) -> dict[str, int]:
    """Door views (a door in a labelled frame) whose label leaves each field unknown."""
    views = [d for f in r.frames if f.labels for d in f.labels.doors]
    unknown = [unknown_fields(d) for d in views]
    return {"door_views": len(views), **{k: sum(k in u for u in unknown) for k in UNKNOWABLE}}


def detection_counts(detections: pd.DataFrame, frames: int) -> dict[str, Any]:
    """Per extractor, what was found without labels to score it: detections, frames with one,
    detections per pattern (configured patterns only)."""
    out: dict[str, Any] = {"frames": frames}
    for e in detector_names():
        d = detections[(detections.extractor == e) & detections.enabled]
        out[e] = {
            "detections": len(d),
            "frames_with_detections": int(d.frame.nunique()),
            "per_pattern": {p: int((d.pattern == p).sum()) for p in PATTERNS},
        }
    return out
