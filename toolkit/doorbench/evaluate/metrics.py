"""Frame-by-frame metrics over the tidy match table (design notes, Metrics; Posada §4).

The match table has one row per outcome: ``tp`` (a detection paired with a detectable door),
``fp`` (a detection paired with nothing), ``fn`` (a detectable door paired with nothing) and
``ignored`` (a detection of a door that is not counted: not detectable, or beyond the
range; counts for nothing) and ``unseen`` (a detectable door beyond the range that nobody
found; no miss), see :mod:`doorbench.evaluate.matching`. Columns used here: ``frame``, ``outcome``,
``det_pattern``, ``label_pattern``, ``distance_m``, ``cause``.

Every rate is a :class:`Rate`: value with its counts and a Wilson interval (scipy), shown
as ``0.94 (188/200)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from doorbench.evaluate.matching import MatchParams, angle_error, detection_bearing, in_span
from doorbench.rates import Rate
from doorbench.records import BROAD_CLASSES, PATTERNS, Detection, DistractorLabel, DoorLabel

PAPER_FALSE_POSITIVES = 0.03  # Posada §4: "False positives in single images ... 3%"
PAPER_FALSE_NEGATIVES = 0.05  # Posada §4: "false negatives occur 5% of the time"


# ---- causes (evaluation rules, documented in the report) ------------------------------------
def fp_cause(
    det: Detection,
    distractors: Sequence[DistractorLabel],
    doors: Sequence[DoorLabel],
    params: MatchParams,
) -> str:
    """Why a false door: the class of the nearest distractor whose span it falls on (Posada
    §4 blames shelves, pillars, cabinets), ``door-offset`` if it lies on a door's span but
    beyond the tolerance, then a broad one's (:data:`~doorbench.records.BROAD_CLASSES`: a
    wall-ceiling edge, floorboards, a rug span much of the view), else ``other`` (noise,
    illumination: nothing labelled explains it)."""
    bearing = detection_bearing(det)
    margin = math.radians(params.distractor_margin_deg)
    on = [d for d in sorted(distractors, key=lambda d: d.distance)
          if in_span(bearing, d.bearing, margin)]  # fmt: skip
    narrow = [d for d in on if d.cls not in BROAD_CLASSES]
    if narrow:
        return narrow[0].cls
    for door in doors:
        if in_span(bearing, (door.post_bearing[0], door.post_bearing[1]), margin):
            return "door-offset"
    return on[0].cls if on else "other"


def fn_cause(door: DoorLabel, patterns_enabled: str, params: MatchParams) -> str:
    """Why a miss, first rule that applies: ``occlusion`` (occluded fraction at least
    ``occlusion_cause``), ``distance`` (beyond ``far_cause_m``), ``contrast`` (below
    ``contrast_cause``), ``pattern`` (its visible pattern is not enabled, Posada §2.3 leaves
    out i and j), else ``detector`` (a visible, near, contrasted door the detector missed).
    A rule whose field the label leaves unknown does not apply."""
    if door.occlusion >= params.occlusion_cause:
        return "occlusion"
    if door.distance is not None and door.distance > params.far_cause_m:
        return "distance"
    if door.contrast is not None and door.contrast < params.contrast_cause:
        return "contrast"
    if door.pattern not in patterns_enabled:
        return "pattern"
    return "detector"


def bearing_error_deg(a: float, b: float) -> float:
    return math.degrees(angle_error(a, b))


# ---- aggregate metrics ----------------------------------------------------------------------
def precision(m: pd.DataFrame, confidence: float = 0.95) -> Rate:
    tp = int((m.outcome == "tp").sum())
    return Rate(tp, tp + int((m.outcome == "fp").sum()), confidence)


def recall(m: pd.DataFrame, confidence: float = 0.95) -> Rate:
    tp = int((m.outcome == "tp").sum())
    return Rate(tp, tp + int((m.outcome == "fn").sum()), confidence)


def per_pattern(m: pd.DataFrame, patterns_enabled: str, confidence: float = 0.95) -> pd.DataFrame:
    """Rows a–j: precision of detections of pattern p, recall of doors whose label is p."""
    rows = []
    for p in PATTERNS:
        rows.append(
            {
                "pattern": p,
                "enabled": p in patterns_enabled,
                "precision": precision(m[m.det_pattern == p], confidence),
                "recall": recall(m[m.label_pattern == p], confidence),
            }
        )
    return pd.DataFrame(rows)


def confusion(m: pd.DataFrame) -> pd.DataFrame:
    """Labelled pattern (rows) against detected pattern (columns); ``none`` collects misses
    (column) and false doors (row)."""
    rows = m[m.outcome.isin(["tp", "fp", "fn"])]
    labelled = rows.label_pattern.where(rows.outcome != "fp", "none")
    detected = rows.det_pattern.where(rows.outcome != "fn", "none")
    keys = [*PATTERNS, "none"]
    table = pd.crosstab(labelled, detected).reindex(index=keys, columns=keys, fill_value=0)
    table.index.name, table.columns.name = "labelled", "detected"
    return table.astype(int)


def paper_rates(m: pd.DataFrame, frames: pd.DataFrame, confidence: float = 0.95) -> dict[str, Rate]:
    """Posada §4's rates in both readings: per detection and per image.

    ``frames`` lists the labelled frames (column ``frame``); images with a missed door are
    counted among the images that have a counted door (a hit or a miss)."""
    fp_frames = set(m.frame[m.outcome == "fp"])
    fn_frames = set(m.frame[m.outcome == "fn"])
    with_doors = set(m.frame[m.outcome.isin(["tp", "fn"])])
    return {
        "false_positive_detections": precision(m, confidence).complement(),
        "false_negative_doors": recall(m, confidence).complement(),
        "images_with_false_door": Rate(len(fp_frames), len(frames), confidence),
        "images_with_missed_door": Rate(len(fn_frames), len(with_doors), confidence),
    }


def causes(m: pd.DataFrame, outcome: str) -> pd.Series:
    """Counts of ``cause`` among rows of one outcome, largest first (ties by name)."""
    counts = m.cause[m.outcome == outcome].value_counts()
    return counts.sort_index().sort_values(ascending=False, kind="stable")


def distance_bins(distance: pd.Series, bins: Sequence[float]) -> pd.Series:
    """Distance bin of each value; the last bin is open-ended (``bins`` are its left edges).
    An unknown distance (None or NaN) falls in no bin."""
    return pd.cut(distance.astype(float), bins=[*bins, math.inf], right=False)


def bin_columns(interval: pd.Interval) -> dict[str, Any]:
    """Label and plotting position of a distance bin (an open last bin is drawn 2 m wide)."""
    lo, hi = float(interval.left), float(interval.right)
    if math.isfinite(hi):
        return {"distance_m": f"{lo:g}–{hi:g}", "lo": lo, "hi": hi}
    return {"distance_m": f"≥ {lo:g}", "lo": lo, "hi": lo + 2.0}


def by_distance(m: pd.DataFrame, bins: Sequence[float], confidence: float = 0.95) -> pd.DataFrame:
    """Share of detectable doors found, and mean bearing error of the hits, per distance bin.
    Doors beyond the counting range are included here, found (``ignored`` rows with a
    pattern) or not (``unseen``), so the curve goes on past it. A false door has no distance,
    nor has a door whose labelled distance is unknown (:func:`unknown_distance` counts them)."""
    pattern = (m.outcome == "ignored") & (m.label_pattern != "")
    doors = m[(m.outcome.isin(["tp", "fn", "unseen"]) | pattern) & m.distance_m.notna()]
    found = doors.outcome.isin(["tp", "ignored"])
    rows = []
    for interval, group in doors.groupby(distance_bins(doors.distance_m, bins), observed=False):
        hit = group[found[group.index]]
        rows.append(
            {
                **bin_columns(interval),
                "recall": Rate(len(hit), len(group), confidence),
                "error_deg": float(hit.error_deg.mean()) if len(hit) else None,
            }
        )
    return pd.DataFrame(rows)


def unknown_distance(m: pd.DataFrame) -> int:
    """Counted doors (hits and misses) whose labelled distance is unknown."""
    return int((m.outcome.isin(["tp", "fn"]) & m.distance_m.isna()).sum())


def frame_metrics(
    m: pd.DataFrame, frames: pd.DataFrame, patterns_enabled: str, params: MatchParams
) -> dict[str, Any]:
    """Every frame-by-frame figure, JSON-ready (rates as value, counts and interval).

    ``m`` is the match table of one extractor's run; rows of the configured run
    (``run == 'configured'``: enabled patterns only) give the headline figures, rows of the
    all-pattern run (``run == 'all'``) the per-pattern table and the confusion table."""
    c = params.confidence
    conf = m[m.run == "configured"]
    every = m[m.run == "all"]
    table = per_pattern(every, patterns_enabled, c)
    return {
        "patterns_enabled": patterns_enabled,
        "precision": precision(conf, c).to_json(),
        "recall": recall(conf, c).to_json(),
        "paper_rates": {k: v.to_json() for k, v in paper_rates(conf, frames, c).items()},
        "per_pattern": {
            r.pattern: {
                "enabled": bool(r.enabled),
                "precision": r.precision.to_json(),
                "recall": r.recall.to_json(),
            }
            for r in table.itertuples()
        },
        "confusion": {
            k: {kk: int(vv) for kk, vv in row.items()} for k, row in confusion(every).iterrows()
        },
        "fp_causes": {str(k): int(v) for k, v in causes(conf, "fp").items()},
        "fn_causes": {str(k): int(v) for k, v in causes(conf, "fn").items()},
        "by_distance": [
            {"distance_m": r.distance_m, "recall": r.recall.to_json(), "error_deg": r.error_deg}
            for r in by_distance(conf, params.distance_bins_m, c).itertuples()
        ],
        "by_distance_unknown": unknown_distance(conf),
        "ignored_detections": int((conf.outcome == "ignored").sum()),
    }
