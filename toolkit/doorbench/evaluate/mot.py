"""Multi-object tracking metrics with TrackEval's definitions (Luiten et al., ``trackeval``):
CLEAR MOT (MOTA, MOTP, ID switches; Bernardin & Stiefelhagen 2008), IDF1 (Ristani et al.
2016) and HOTA (Luiten et al. 2021), per tracked run (sequence and pass) and combined.

The tracker's output in a frame is each detection it assigned to a track, from the frame
that track was confirmed on (Posada §4: a door hypothesis is reported once confirmed). The
truth is the frame's counted doors. Similarity of a track's detection and a door is
``max(0, 1 - e / (2 t))`` with ``e`` the matching cost (largest post-bearing error, design
notes, Metrics) and ``t`` the bearing tolerance, so that TrackEval's CLEAR and IDF1
threshold of 0.5 is exactly the frame-by-frame match rule ``e <= t``; HOTA averages over
its own thresholds 0.05..0.95 of the same similarity.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from doorbench.evaluate.matching import FrameDoors, MatchParams
from doorbench.evaluate.multiframe import RunTracks

METRICS = ("HOTA", "DetA", "AssA", "LocA", "MOTA", "MOTP", "IDF1", "IDP", "IDR", "IDSW",
           "MT", "ML", "Frag", "CLR_TP", "CLR_FN", "CLR_FP", "IDTP", "IDFN", "IDFP")  # fmt: skip


def sequence_data(run: RunTracks, params: MatchParams) -> dict[str, Any]:
    """One run in TrackEval's per-sequence form (ids numbered from 0 within the run)."""
    confirmed = {
        t.id: t.confirmed_frame for t in run.result.tracks if t.confirmed_frame is not None
    }
    gt_index: dict[str, int] = {}
    tr_index: dict[int, int] = {}
    gt_ids, tr_ids, sims = [], [], []
    for frame, dets, tracks in zip(run.frames, run.detections, run.result.frames, strict=True):
        labels = frame.labels.doors if frame.labels else ()
        prepared = FrameDoors.of(labels, params)
        doors = [labels[j] for j in prepared.real]
        shown: dict[int, int] = {}  # track id -> its first detection in this frame
        for i, track in enumerate(tracks.track_of_detection):
            since = confirmed.get(track)
            if since is not None and tracks.index >= since and track not in shown:
                shown[track] = i
        g = np.array([gt_index.setdefault(d.id, len(gt_index)) for d in doors], dtype=int)
        t = np.array([tr_index.setdefault(k, len(tr_index)) for k in shown], dtype=int)
        cost = FrameDoors.of(doors, params).costs([dets[i] for i in shown.values()]).T
        tol = math.radians(params.bearing_tolerance_deg)
        sims.append(np.clip(1.0 - cost / (2 * tol), 0.0, 1.0).reshape(len(g), len(t)))
        gt_ids.append(g)
        tr_ids.append(t)
    return {
        "num_timesteps": len(run.frames),
        "num_gt_ids": len(gt_index),
        "num_tracker_ids": len(tr_index),
        "num_gt_dets": int(sum(len(g) for g in gt_ids)),
        "num_tracker_dets": int(sum(len(t) for t in tr_ids)),
        "gt_ids": gt_ids,
        "tracker_ids": tr_ids,
        "similarity_scores": sims,
    }


def _metrics() -> list[Any]:
    from trackeval.metrics import CLEAR, HOTA, Identity

    quiet = {"PRINT_CONFIG": False}
    return [HOTA(quiet), CLEAR({**quiet, "THRESHOLD": 0.5}), Identity({**quiet, "THRESHOLD": 0.5})]


def _flat(res: dict[str, dict[str, Any]]) -> dict[str, float]:
    out: dict[str, float] = {}
    for part in res.values():
        for key, value in part.items():
            if key in METRICS:
                out[key] = float(np.mean(value))  # HOTA's are arrays over its thresholds
    return out


def mot_table(runs: Sequence[RunTracks], params: MatchParams) -> pd.DataFrame:
    """One row per run and a ``COMBINED`` row (TrackEval's combination over sequences)."""
    metrics = _metrics()
    per_run: dict[str, dict[str, dict[str, Any]]] = {}
    for run in runs:
        data = sequence_data(run, params)
        name = f"{run.sequence}/{run.pass_index}"
        per_run[name] = {type(m).__name__: m.eval_sequence(data) for m in metrics}
    rows = [{"sequence": name, **_flat(res)} for name, res in per_run.items()]
    if per_run:
        combined = {
            type(m).__name__: m.combine_sequences({k: v[type(m).__name__] for k, v in
                                                    per_run.items()})
            for m in metrics
        }  # fmt: skip
        rows.append({"sequence": "COMBINED", **_flat(combined)})
    return pd.DataFrame(rows, columns=["sequence", *METRICS])
