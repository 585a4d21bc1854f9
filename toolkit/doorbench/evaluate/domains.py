"""A dataset's figures per domain (the kind of building each recording shows, from the
dataset file, :mod:`doorbench.data.dataset_file`): how a detector tuned on one building
transfers to others (issue #15).

Each domain's figures are counted from the pooled matches of its recordings, so the
domains' counts sum to the pooled counts. Per domain and detector (the configured run):
hits, false doors and misses; precision, recall and F1 with intervals; Posada §4's
image-level rates (images with a false door among the labelled images, images with a missed
door among those with a counted door); and the false doors by cause
(:func:`doorbench.evaluate.metrics.fp_cause`), which names the confuser each one fell on.

F1's interval: F1 = 2 J / (1 + J) with J = TP / (TP + FP + FN) (the Jaccard index, a share
of the TP + FP + FN outcomes); J's Wilson interval is carried through that increasing map,
so the interval keeps J's coverage.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from doorbench.detect.registry import detector_names
from doorbench.evaluate.metrics import causes, paper_rates
from doorbench.evaluate.summary import Evaluation
from doorbench.rates import Rate


def counts_json(outcome: pd.Series, confidence: float) -> dict[str, Any]:
    """tp, fp, fn and precision and recall with intervals, from the matches' outcomes."""
    tp, fp, fn = (int((outcome == o).sum()) for o in ("tp", "fp", "fn"))
    return {
        "tp": tp,
        "fp": fp,
        "fn": fn,
        "precision": Rate(tp, tp + fp, confidence).to_json(),
        "recall": Rate(tp, tp + fn, confidence).to_json(),
    }


def f1_json(tp: int, fp: int, fn: int, confidence: float) -> dict[str, Any]:
    """F1 = 2 TP / (2 TP + FP + FN) with the interval of the module docstring; value and
    interval are None when there is no outcome at all."""
    j = Rate(tp, tp + fp + fn, confidence)
    if j.value is None or j.interval is None:
        return {"value": None, "tp": tp, "fp": fp, "fn": fn, "ci": None}

    def f(x: float) -> float:
        return round(2 * x / (1 + x), 6)

    return {"value": f(j.value), "tp": tp, "fp": fp, "fn": fn, "ci": [f(v) for v in j.interval]}


def domain_rows(ev: Evaluation, domains: Mapping[str, str]) -> list[dict[str, Any]]:
    """One row per domain (in first-seen order of ``domains``, recording -> domain) of a
    pooled evaluation whose tables carry the ``recording`` column."""
    c = ev.dataset.params.match.confidence
    conf = ev.matches[ev.matches.run == "configured"]
    labelled = ev.labelled_frames
    rows = []
    for domain in dict.fromkeys(domains.values()):
        recs = [r for r, d in domains.items() if d == domain]
        m = conf[conf.recording.isin(recs)]
        frames = labelled[labelled.recording.isin(recs)]
        row: dict[str, Any] = {
            "domain": domain,
            "recordings": recs,
            "frames": int(ev.frames.recording.isin(recs).sum()),
            "labelled_frames": len(frames),
        }
        for e in detector_names():
            me = m[m.extractor == e]
            counts = counts_json(me.outcome, c)
            rates = paper_rates(me, frames, c)
            row[e] = {
                **counts,
                "f1": f1_json(counts["tp"], counts["fp"], counts["fn"], c),
                "images_with_false_door": rates["images_with_false_door"].to_json(),
                "images_with_missed_door": rates["images_with_missed_door"].to_json(),
                "fp_causes": {str(k): int(v) for k, v in causes(me, "fp").items()},
            }
        rows.append(row)
    return rows


def domains_table(rows: list[dict[str, Any]]) -> pd.DataFrame:
    """The per-domain rows flat, for CSV: nested keys joined with ``.``."""
    return pd.json_normalize(rows, sep=".")
