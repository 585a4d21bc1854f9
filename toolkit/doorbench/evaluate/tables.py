"""Tidy tables of a dataset run (pandas): frames, labelled doors, detections and matches.

One row per frame, per labelled door, per detection and per match outcome, with plain
columns, so they can be saved as CSV and read back in a notebook. :func:`matches_table` is
where the matching rules of :mod:`doorbench.evaluate.matching` and the causes of
:mod:`doorbench.evaluate.metrics` are applied to every frame.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import islice
from typing import TYPE_CHECKING, Any

import pandas as pd

from doorbench.detect.registry import PAPER_DETECTOR, Rejection, detector_names, scored_patterns
from doorbench.evaluate.matching import MatchParams, match_frame
from doorbench.evaluate.metrics import bearing_error_deg, fn_cause, fp_cause
from doorbench.records import PATTERNS, Detection, DoorLabel, Frame, FrameLabels, Pose2D

if TYPE_CHECKING:
    from doorbench.bayes.experiment import FrameAreas


@dataclass(frozen=True)
class FrameResult:
    """What one frame contributes: its labels, poses and every extractor's detections."""

    index: int
    stamp_ns: int
    labels: FrameLabels | None
    odom: Pose2D | None
    ground_truth: Pose2D | None
    has_scan: bool
    flags: tuple[str, ...]
    detections: dict[str, tuple[Detection, ...]]  # extractor -> detections (all patterns)
    states: tuple[str, ...] = ()  # door_state of each split detection ('' if not assessed)
    # Lee's wall areas seen in the frame (doorbench.bayes.experiment.observe), or why the
    # frame is not used; None when the recording has no wall-area truth to score them on
    bayes: FrameAreas | str | None = None
    # the same frame under the papers' other readings (doorbench.evaluate.readings): a
    # recognition option's detections, or a pose option's wall areas, by option id
    readings: dict[str, tuple[Detection, ...] | FrameAreas | str] = field(default_factory=dict)
    # the candidates a checking detector rejected (all patterns), by detector
    rejected: dict[str, tuple[Rejection, ...]] = field(default_factory=dict)

    @classmethod
    def of(
        cls,
        frame: Frame,
        detections: dict[str, tuple[Detection, ...]],
        states: tuple[str, ...] = (),
        bayes: FrameAreas | str | None = None,
        readings: dict[str, tuple[Detection, ...] | FrameAreas | str] | None = None,
        rejected: dict[str, tuple[Rejection, ...]] | None = None,
    ) -> FrameResult:
        """The frame's labels, poses and flags with what was detected in it."""
        return cls(
            index=frame.index,
            stamp_ns=frame.stamp_ns,
            labels=frame.labels,
            odom=frame.odom.pose if frame.odom is not None else None,
            ground_truth=frame.ground_truth,
            has_scan=frame.scan is not None,
            flags=tuple(frame.flags),
            detections=detections,
            states=states,
            bayes=bayes,
            readings=readings or {},
            rejected=rejected or {},
        )


DETECTION_COLUMNS = [
    "extractor", "frame", "det", "pattern", "enabled", "post_present_0", "post_present_1",
    "post_bearing_0", "post_bearing_1", "has_lintel", "score", "state",
]  # fmt: skip
MATCH_COLUMNS = [
    "extractor", "run", "frame", "sequence", "det", "door_id", "outcome", "error_deg",
    "det_pattern", "label_pattern", "distance_m", "cause", "label_state", "det_state",
]  # fmt: skip


CHUNK = 64  # frames per part of a table as it is built, and per file of the frame spool (~3 MB)


def parts(frames: Sequence[FrameResult]) -> Iterator[Sequence[FrameResult]]:
    """``frames`` :data:`CHUNK` at a time (slices: a frame spool reads each from disk)."""
    for i in range(0, len(frames), CHUNK):
        yield frames[i : i + CHUNK]


def built(parts: Iterable[list[dict[str, Any]]], columns: list[str] | None) -> pd.DataFrame:
    """One table from its rows given part by part, so that only one part's rows (Python
    dicts, many times the size of the table they make) are in memory at a time. Each part's
    column types are inferred alone and then together, as if the rows had come at once."""
    return joined([pd.DataFrame(rows, columns=columns) for rows in parts if rows], columns)


ROWS = 4096  # rows per part of a table built from a stream of rows (:func:`table_of`)


def table_of(rows: Iterable[dict[str, Any]], columns: list[str]) -> pd.DataFrame:
    """A table of a stream of rows, built :data:`ROWS` rows at a time (:func:`built`)."""
    it = iter(rows)
    return built(iter(lambda: list(islice(it, ROWS)), []), columns)


def joined(tables: Sequence[pd.DataFrame], columns: list[str] | None) -> pd.DataFrame:
    """The tables one after the other, typed as one table of all their rows would be."""
    tables = [t for t in tables if len(t)]
    if len(tables) <= 1:
        return tables[0] if tables else pd.DataFrame([], columns=columns)
    return pd.concat(tables, ignore_index=True).infer_objects()


def frames_table(frames: Sequence[FrameResult]) -> pd.DataFrame:
    return built(([_frame_row(f) for f in part] for part in parts(frames)), None)


def _frame_row(f: FrameResult) -> dict[str, Any]:
    doors = f.labels.doors if f.labels else ()
    return {
        "frame": f.index,
        "stamp_ns": f.stamp_ns,
        "sequence": f.labels.sequence if f.labels else "",
        "pass_index": f.labels.pass_index if f.labels else 0,
        "labelled": f.labels is not None,
        "n_doors": len(doors),
        "n_detectable": sum(d.detectable for d in doors),
        "has_odom": f.odom is not None,
        "has_scan": f.has_scan,
        "has_ground_truth": f.ground_truth is not None,
        "flags": ";".join(f.flags),
        **{f"n_{e}": len(ds) for e, ds in f.detections.items()},
    }


def _door_row(frame: int, d: DoorLabel) -> dict[str, Any]:
    return {
        "frame": frame,
        "door_id": d.id,
        "pattern": d.pattern,
        "detectable": d.detectable,
        "state": d.state,
        "distance_m": d.distance,
        "width_m": d.width,
        "contrast": d.contrast,
        "occlusion": d.occlusion,
        "occluded_by": d.occluded_by,
        "post_bearing_0": d.post_bearing[0],
        "post_bearing_1": d.post_bearing[1],
        "post_visible_0": d.post_visible[0],
        "post_visible_1": d.post_visible[1],
        "robot_x": d.robot_in_door.x,
        "robot_y": d.robot_in_door.y,
        "robot_theta": d.robot_in_door.theta,
    }


def labels_table(frames: Sequence[FrameResult]) -> pd.DataFrame:
    rows = ([_door_row(f.index, d) for f in part if f.labels for d in f.labels.doors]
            for part in parts(frames))  # fmt: skip
    return built(rows, list(_door_row(0, DoorLabel("", (0.0, 0.0)))))


def detections_table(frames: Sequence[FrameResult], enabled: str) -> pd.DataFrame:
    rows = ([r for f in part for r in _detection_rows(f, enabled)] for part in parts(frames))
    return built(rows, DETECTION_COLUMNS)


def _detection_rows(f: FrameResult, enabled: str) -> Iterator[dict[str, Any]]:
    for extractor, dets in f.detections.items():
        scored = scored_patterns(extractor, enabled)
        for i, d in enumerate(dets):
            yield {
                "extractor": extractor,
                "frame": f.index,
                "det": i,
                "pattern": d.pattern,
                "enabled": d.pattern in scored,
                "post_present_0": d.post_present[0],
                "post_present_1": d.post_present[1],
                "post_bearing_0": d.post_bearing[0],
                "post_bearing_1": d.post_bearing[1],
                "has_lintel": d.has_lintel,
                "score": d.score,
                "state": f.states[i] if extractor == PAPER_DETECTOR and f.states else "",
            }


def frame_match_rows(
    f: FrameResult, extractor: str, run: str, enabled: str, params: MatchParams
) -> Iterator[dict[str, Any]]:
    """Match rows of one frame for one extractor; ``run`` 'configured' keeps only detections
    of enabled patterns (the detector's own, when it declares them), 'all' keeps a–j."""
    if f.labels is None:
        return
    allowed = scored_patterns(extractor, enabled) if run == "configured" else PATTERNS
    pick = [i for i, d in enumerate(f.detections[extractor]) if d.pattern in allowed]
    dets = [f.detections[extractor][i] for i in pick]
    doors = f.labels.doors
    result = match_frame(dets, doors, params)
    states = (
        f.states
        if extractor == PAPER_DETECTOR and f.states
        else ("",) * len(f.detections[extractor])
    )
    base = {"extractor": extractor, "run": run, "frame": f.index, "sequence": f.labels.sequence}

    def row(outcome: str, det: int | None, door: DoorLabel | None, error: float | None, cause: str):
        d = dets[det] if det is not None else None
        return {
            **base,
            "det": pick[det] if det is not None else -1,
            "door_id": door.id if door else "",
            "outcome": outcome,
            "error_deg": None if error is None else bearing_error_deg(error, 0.0),
            "det_pattern": d.pattern if d else "",
            "label_pattern": door.pattern if door else "",
            "distance_m": door.distance if door else None,
            "cause": cause,
            "label_state": (door.state or "unknown") if door else "",
            "det_state": states[pick[det]] if det is not None else "",
        }

    for p in result.true_positives:
        yield row("tp", p.det, doors[p.door], p.error, "")
    for p in result.ignored:
        yield row("ignored", p.det, doors[p.door], p.error, "")
    for i in result.false_positives:
        yield row("fp", i, None, None, fp_cause(dets[i], f.labels.distractors, doors, params))
    for j in result.false_negatives:
        yield row("fn", None, doors[j], None, fn_cause(doors[j], allowed, params))
    for j in result.unseen:
        yield row("unseen", None, doors[j], None, "beyond range")


def matches_table(frames: Sequence[FrameResult], enabled: str, params: MatchParams) -> pd.DataFrame:
    """Rows by extractor, then run, then frame; the frames are read once for all of them."""
    keys = [(e, run) for e in detector_names() for run in ("configured", "all")]
    tables: dict[tuple[str, str], list[pd.DataFrame]] = {k: [] for k in keys}
    for part in parts(frames):
        for e, run in keys:
            rows = [
                r
                for f in part
                if e in f.detections
                for r in frame_match_rows(f, e, run, enabled, params)
            ]
            tables[e, run].append(pd.DataFrame(rows, columns=MATCH_COLUMNS))
    return joined([t for k in keys for t in tables[k]], MATCH_COLUMNS)
