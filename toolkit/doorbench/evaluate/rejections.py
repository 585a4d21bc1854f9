"""What a detector's check of its candidates rejected, by reason (issue #13: "every rejection
is counted by reason in the report"), and what each reason cost.

A candidate rejected for a reason either stood where no counted door was (a false door
avoided, or a second view of a door found anyway) or at a counted door the detector then
missed: such a rejection cost a true positive. The second kind is found by matching, per
frame, the rejected candidates with the counted doors the kept detections missed
(:func:`~doorbench.evaluate.matching.match_frame`, the rules of every other figure). Only
candidates of the patterns the detector is scored on count, as in the configured run.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from doorbench.detect.registry import DETECTORS, load_plugins, scored_patterns
from doorbench.evaluate.matching import MatchParams, match_frame
from doorbench.evaluate.tables import FrameResult


def rejection_counts(
    frames: Sequence[FrameResult], enabled: str, params: MatchParams
) -> dict[str, dict[str, Any]]:
    """Per detector that declares ``reasons``: its candidates (kept + rejected), the rejected
    ones and, over labelled frames, those at a door it missed (``at_missed_door``), in all
    and by reason (every declared reason, zeros included)."""
    load_plugins()
    out: dict[str, dict[str, Any]] = {}
    labelled = any(f.labels is not None for f in frames)
    for name, detector in DETECTORS.items():
        if not detector.reasons:
            continue
        zero = {"rejected": 0, "at_missed_door": 0} if labelled else {"rejected": 0}
        scored = scored_patterns(name, enabled)
        by = {r: dict(zero) for r in detector.reasons}
        kept = 0
        for f in frames:
            dets = [d for d in f.detections.get(name, ()) if d.pattern in scored]
            rej = [r for r in f.rejected.get(name, ()) if r.detection.pattern in scored]
            kept += len(dets)
            for r in rej:
                by.setdefault(r.reason, dict(zero))["rejected"] += 1
            if f.labels is None or not rej:
                continue
            doors = f.labels.doors
            missed = [doors[j] for j in match_frame(dets, doors, params).false_negatives]
            for p in match_frame([r.detection for r in rej], missed, params).true_positives:
                by[rej[p.det].reason]["at_missed_door"] += 1
        total = {k: sum(v[k] for v in by.values()) for k in zero}
        out[name] = {"candidates": kept + total["rejected"], **total, "by_reason": by}
    return out
