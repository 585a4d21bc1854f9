"""Two or more evaluations side by side, and whether their differences are more than noise:
paired bootstrap intervals over the frames the runs share (Efron & Tibshirani 1993, ch. 16;
the frames are resampled together, so a frame hard for both runs counts once for both).

Runs share frames when they evaluated the same recording (same SHA-256) and labelled the
same frame indices; a difference is called significant when its interval excludes 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

FIGURES = ("precision", "recall", "f1")
BOOTSTRAP = 2000  # resamples; seeded, so a comparison is the same every time
SEED = 20261217


@dataclass(frozen=True)
class Difference:
    figure: str
    a: float
    b: float
    low: float  # interval of b - a
    high: float
    frames: int

    @property
    def significant(self) -> bool:
        return not (self.low <= 0.0 <= self.high)


def frame_counts(matches: pd.DataFrame, detector: str) -> pd.DataFrame:
    """True positives, false positives and misses per frame of a detector's configured run
    (a ``matches.csv`` of ``doorbench eval``)."""
    m = matches[(matches.extractor == detector) & (matches.run == "configured")]
    counts = pd.crosstab(m.frame, m.outcome)
    for col in ("tp", "fp", "fn"):
        if col not in counts:
            counts[col] = 0
    return counts[["tp", "fp", "fn"]]


def _figures(tp: np.ndarray, fp: np.ndarray, fn: np.ndarray) -> dict[str, np.ndarray]:
    with np.errstate(invalid="ignore", divide="ignore"):
        return {
            "precision": tp / (tp + fp),
            "recall": tp / (tp + fn),
            "f1": 2 * tp / (2 * tp + fp + fn),
        }


def paired_differences(
    a: pd.DataFrame, b: pd.DataFrame, confidence: float = 0.95
) -> list[Difference]:
    """Percentile bootstrap of ``b - a`` for precision, recall and F1 over shared frames
    (rows of :func:`frame_counts`; frames without any outcome in one run count as zero)."""
    frames = a.index.union(b.index)
    a, b = a.reindex(frames, fill_value=0), b.reindex(frames, fill_value=0)
    rng = np.random.default_rng(SEED)
    picks = rng.integers(0, len(frames), size=(BOOTSTRAP, len(frames)))
    ca, cb = a.to_numpy(float), b.to_numpy(float)
    sums_a = np.stack([ca[p].sum(axis=0) for p in picks])  # (B, 3): tp, fp, fn
    sums_b = np.stack([cb[p].sum(axis=0) for p in picks])
    fa, fb = _figures(*sums_a.T), _figures(*sums_b.T)
    whole_a, whole_b = _figures(*ca.sum(axis=0)), _figures(*cb.sum(axis=0))
    tail = (1 - confidence) / 2 * 100
    out = []
    for name in FIGURES:
        d = fb[name] - fa[name]
        d = d[np.isfinite(d)]
        lo, hi = (np.percentile(d, [tail, 100 - tail]) if len(d) else (np.nan, np.nan))
        out.append(Difference(name, float(whole_a[name]), float(whole_b[name]), float(lo),
                              float(hi), len(frames)))  # fmt: skip
    return out


def side_by_side(metrics: Sequence[dict], names: Sequence[str]) -> pd.DataFrame:
    """The main figures of each run's metrics.json, one column per run."""
    rows: dict[str, list[object]] = {}

    def put(label: str, values: list[object]) -> None:
        if any(v is not None for v in values):
            rows[label] = values

    def get(m: dict, *path: str) -> object:
        for key in path:
            if not isinstance(m, dict) or key not in m:
                return None
            m = m[key]
        return m

    detectors = sorted({d for m in metrics for d in (m.get("frame_by_frame") or {})})
    for d in detectors:
        for fig in ("precision", "recall"):
            put(f"{d} {fig}", [get(m, "frame_by_frame", d, fig, "value") for m in metrics])
        put(f"{d} AP", [get(m, "frame_by_frame", d, "average_precision", "all", "ap")
                        for m in metrics])  # fmt: skip
    put("tracks precision", [get(m, "multiframe", "precision", "value") for m in metrics])
    put("tracks recall", [get(m, "multiframe", "recall", "value") for m in metrics])
    for key in ("MOTA", "IDF1", "HOTA"):
        put(key, [next((r[key] for r in get(m, "multiframe", "mot") or []  # type: ignore[attr-defined]
                        if r["sequence"] == "COMBINED"), None) for m in metrics])  # fmt: skip
    put("EKF position RMSE (m)", [get(m, "multiframe", "ekf", "position_error_m_stats", "rmse")
                                  for m in metrics])  # fmt: skip
    put("Lee accuracy", [get(m, "bayes", "accuracy", "value") for m in metrics])
    return pd.DataFrame(rows, index=list(names)).T


def _same_frames(a: dict[str, Any], b: dict[str, Any]) -> bool:
    def key(m: dict[str, Any]) -> tuple[object, object]:
        inputs = m.get("inputs", {})
        return tuple((inputs.get(k) or {}).get("sha256") for k in ("recording", "labels"))  # type: ignore[return-value]

    return key(a) == key(b) and key(a)[0] is not None


def differences(
    runs: list[tuple[str, dict[str, Any], pd.DataFrame | None]], confidence: float
) -> pd.DataFrame:
    """Each run against the first, per detector both have, where they share frames."""
    (name0, m0, t0), rows = runs[0], []
    for name, m, t in runs[1:]:
        if t0 is None or t is None or not _same_frames(m0, m):
            continue
        for det in sorted(set(t0.extractor) & set(t.extractor)):
            d: Difference
            for d in paired_differences(frame_counts(t0, det), frame_counts(t, det), confidence):
                rows.append({
                    "detector": det, "figure": d.figure, name0: round(d.a, 4),
                    "run": name, "value": round(d.b, 4), "difference": round(d.b - d.a, 4),
                    "low": round(d.low, 4), "high": round(d.high, 4), "frames": d.frames,
                    "significant": d.significant,
                })  # fmt: skip
    return pd.DataFrame(rows)
