"""Precision-recall curves and average precision from detection scores, as the field reports
detectors (COCO's 101-point interpolated AP, Lin et al. 2014; ``pycocotools``' ``accumulate``),
overall and per pattern, with the detector's operating point (all its detections) marked.

A detection is a true positive when the frame's matching (design notes, Metrics) pairs it
with a counted door; detections of doors that are not counted (beyond range) are left out,
as COCO leaves out detections matched to ignored truth. Positives are the counted doors.
Per pattern: true positives and misses by the door's labelled pattern, false positives by
the detected pattern.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from doorbench.records import PATTERNS

RECALL_POINTS = np.linspace(0.0, 1.0, 101)  # COCO: recall thresholds 0:0.01:1


@dataclass(frozen=True)
class PrCurve:
    """Precision against recall as the score threshold falls, and its average precision."""

    recall: np.ndarray
    precision: np.ndarray
    scores: np.ndarray
    positives: int
    ap: float  # NaN when there is no positive
    operating: tuple[float, float]  # (recall, precision) with every detection kept

    def to_json(self) -> dict[str, object]:
        return {
            "ap": None if np.isnan(self.ap) else round(float(self.ap), 6),
            "positives": self.positives,
            "detections": int(len(self.scores)),
            "operating_recall": round(self.operating[0], 6),
            "operating_precision": round(self.operating[1], 6),
        }


def pr_curve(scores: np.ndarray, is_tp: np.ndarray, positives: int) -> PrCurve:
    """The curve of detections ranked by score (ties in the given order, as COCO's stable
    mergesort), and AP as the mean over the 101 recall points of the interpolated precision
    (the best precision at that recall or beyond; 0 where the recall is never reached)."""
    scores = np.asarray(scores, dtype=float)
    is_tp = np.asarray(is_tp, dtype=bool)
    order = np.argsort(-scores, kind="mergesort")
    tp = np.cumsum(is_tp[order])
    fp = np.cumsum(~is_tp[order])
    recall = tp / positives if positives else np.zeros(len(tp))
    precision = tp / np.maximum(tp + fp, np.finfo(float).eps)
    envelope = np.maximum.accumulate(precision[::-1])[::-1] if len(precision) else precision
    at = np.searchsorted(recall, RECALL_POINTS, side="left")
    interpolated = np.array([envelope[i] if i < len(envelope) else 0.0 for i in at])
    ap = float(interpolated.mean()) if positives else float("nan")
    operating = (float(recall[-1]), float(precision[-1])) if len(tp) else (0.0, 0.0)
    return PrCurve(recall, precision, scores[order], positives, ap, operating)


def scored_matches(matches: pd.DataFrame, detections: pd.DataFrame) -> pd.DataFrame:
    """The configured run's true positives, false positives and misses, each detection with
    its score (a miss has none)."""
    m = matches[(matches.run == "configured") & matches.outcome.isin(["tp", "fp", "fn"])]
    scores = detections.set_index(["extractor", "frame", "det"])["score"]
    keys = pd.MultiIndex.from_frame(m[["extractor", "frame", "det"]])
    found = m.det >= 0
    out = m.assign(score=np.nan)
    if found.any():
        out.loc[found, "score"] = scores.reindex(keys[found.to_numpy()]).to_numpy(float)
    return out


def curves(scored: pd.DataFrame, extractor: str) -> dict[str, PrCurve]:
    """``"all"`` and one curve per pattern a–j that has positives or detections."""
    m = scored[scored.extractor == extractor]
    out = {"all": _curve(m)}
    for p in PATTERNS:
        mine = m[((m.outcome != "fp") & (m.label_pattern == p)) | ((m.outcome == "fp") &
                 (m.det_pattern == p))]  # fmt: skip
        if len(mine):
            out[p] = _curve(mine)
    return out


def _curve(m: pd.DataFrame) -> PrCurve:
    dets = m[m.outcome != "fn"]
    positives = int((m.outcome != "fp").sum())
    return pr_curve(dets.score.to_numpy(float), (dets.outcome == "tp").to_numpy(), positives)
