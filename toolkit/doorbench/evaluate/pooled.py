"""A dataset of many recordings pooled into one evaluation.

Each recording is run and tracked on its own (tracks never cross from one recording into
the next); pooling then puts their frames one after the other, numbered on (each
recording's frames after the previous one's last), and summarises once
(:func:`~doorbench.evaluate.summary.summarise`). So the pooled counts are the sums of the
recordings' counts, and precision, recall, the paper's rates and average precision are
recomputed from the pooled matches (detections ranked by score across every recording), not
averaged over recordings. The pooled tables number frames on (``frame``) and carry the
``recording`` and its own frame number (``recording_frame``).
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from doorbench.detect.registry import detector_names
from doorbench.evaluate.dataset import DatasetResult
from doorbench.evaluate.domains import counts_json, domain_rows
from doorbench.evaluate.multiframe import MultiframeResult, RunTracks
from doorbench.evaluate.summary import Evaluation, summarise
from doorbench.rates import Rate

COMBINED = "COMBINED"  # the pooled row of the per-recording table (TrackEval's name)
FRAME_TABLES = ("frames", "labels", "detections", "matches")


def pool(
    name: str,
    evaluations: Sequence[tuple[str, Evaluation]],
    domains: Mapping[str, str] | None = None,
) -> Evaluation:
    """One evaluation of the recordings ``(name, evaluation)`` in the order given (the
    order decides nothing but the tables' row order and score ties); ``name`` names the
    dataset. ``metrics["dataset"]`` holds the per-recording table and its pooled row, and
    the per-domain table (:mod:`doorbench.evaluate.domains`) when ``domains`` (recording ->
    domain) names any."""
    offsets, frames, start = {}, [], 0
    for rec, ev in evaluations:
        offsets[rec] = start
        frames += [dataclasses.replace(f, index=f.index + start) for f in ev.dataset.frames]
        start += max((f.index for f in ev.dataset.frames), default=-1) + 1
    first = evaluations[0][1].dataset
    topics: Counter[str] = Counter()
    for _rec, ev in evaluations:
        topics.update(ev.dataset.topics)
    result = DatasetResult(
        recording=name,
        camera=first.camera,
        description={},
        params=first.params,
        frames=frames,
        topics=dict(sorted(topics.items())),
        damage=_prefixed(evaluations, lambda r: r.damage),
        label_notes=_prefixed(evaluations, lambda r: r.label_notes),
    )
    tracked = [(rec, ev.multiframe) for rec, ev in evaluations if ev.multiframe is not None]
    pooled = summarise(result, _pooled_tracks(tracked) if tracked else None)
    spans = sorted((start, rec) for rec, start in offsets.items())
    for table in FRAME_TABLES:
        setattr(pooled, table, _local(getattr(pooled, table), spans))
    rows = [recording_row(rec, ev) for rec, ev in evaluations]
    pooled.metrics["dataset"] = {
        "name": name,
        "recordings": rows,
        "pooled": recording_row(COMBINED, pooled),
    }
    if domains and any(domains.values()) and "frame-by-frame" not in pooled.skipped:
        named = {rec: domains.get(rec) or "(none)" for rec, _ in evaluations}
        pooled.metrics["dataset"]["domains"] = domain_rows(pooled, named)
    return pooled


def _prefixed(evaluations: Sequence[tuple[str, Evaluation]], lines: Any) -> tuple[str, ...]:
    return tuple(f"{rec}: {line}" for rec, ev in evaluations for line in lines(ev.dataset))


def _local(table: pd.DataFrame, spans: list[tuple[int, str]]) -> pd.DataFrame:
    """The table with a ``recording`` column first and, after ``frame`` (the pooled
    number), ``recording_frame``: the frame's number in its recording."""
    starts = pd.Series([s for s, _ in spans], dtype=int)
    frame = table.frame.astype(int).to_numpy()
    at = starts.searchsorted(frame, side="right") - 1
    out = table.copy()
    out.insert(0, "recording", [spans[i][1] for i in at])
    local = frame - starts.iloc[at].to_numpy()
    out.insert(int(out.columns.get_loc("frame")) + 1, "recording_frame", local)
    return out


def _pooled_tracks(tracked: Sequence[tuple[str, MultiframeResult]]) -> MultiframeResult:
    """The recordings' tracks side by side: runs numbered on, each run's sequence named
    ``recording/sequence`` (so TrackEval's per-sequence table keeps them apart), identity
    switches summed."""
    runs: list[RunTracks] = []
    tables: dict[str, list[pd.DataFrame]] = {"tracks": [], "doors": [], "estimates": []}
    offset = 0
    for rec, mf in tracked:
        runs += [dataclasses.replace(r, sequence=f"{rec}/{r.sequence}") for r in mf.runs]
        for key, parts in tables.items():
            t = getattr(mf, key).copy()
            t.insert(0, "recording", rec)
            t["run"] = t["run"] + offset
            parts.append(t)
        offset += len(mf.runs)
    return MultiframeResult(
        runs=tuple(runs),
        **{k: pd.concat(v, ignore_index=True) for k, v in tables.items()},
        switches=sum(mf.switches for _, mf in tracked),
        has_odometry=any(mf.has_odometry for _, mf in tracked),
    )


def recording_row(name: str, ev: Evaluation) -> dict[str, Any]:
    """One row of the per-recording table: frames, doors, and per detector the configured
    run's hits, false doors and misses with precision, recall and AP; tracks when tracked."""
    c = ev.dataset.params.match.confidence
    row: dict[str, Any] = {
        "recording": name,
        "frames": len(ev.frames),
        "labelled_frames": int(ev.frames.labelled.sum()) if len(ev.frames) else 0,
        "detectable_doors": int(ev.labels.detectable.sum()) if len(ev.labels) else 0,
    }
    conf = ev.matches[ev.matches.run == "configured"]
    for e in detector_names():
        outcome = conf.outcome[conf.extractor == e]
        curve = ev.curves.get(e, {}).get("all")
        row[e] = {
            **counts_json(outcome, c),
            "average_precision": curve.to_json()["ap"] if curve is not None else None,
        }
    mf = ev.multiframe
    if mf is not None:
        confirmed = mf.tracks[mf.tracks.status == "confirmed"]
        row["tracks"] = {
            "confirmed": len(confirmed),
            "precision": Rate(int((confirmed.door_id != "").sum()), len(confirmed), c).to_json(),
            "recall": Rate(int(mf.doors.found.sum()), len(mf.doors), c).to_json(),
            "identity_switches": mf.switches,
        }
    return row


def recordings_table(metrics: dict[str, Any]) -> pd.DataFrame:
    """The per-recording table of ``metrics["dataset"]`` flat, for CSV: one row per
    recording and the pooled row last, nested keys joined with ``.``."""
    block = metrics["dataset"]
    rows = [*block["recordings"], block["pooled"]]
    return pd.json_normalize(rows, sep=".")
