"""The report's section of a dataset of many recordings: one row per recording and the
pooled row (:mod:`doorbench.evaluate.pooled`), so a reader sees which recording the pooled
figures owe most to. A report of one recording has no such section."""

from __future__ import annotations

from typing import Any

import pandas as pd

from doorbench.detect.registry import PAPER_DETECTOR
from doorbench.evaluate.summary import Evaluation
from doorbench.report.section import Section, Table

TITLE = "Dataset: the recordings and the pooled figures"


def sections(ev: Evaluation) -> list[Section]:
    block = ev.metrics.get("dataset")
    if not block:
        return []
    rows = [*block["recordings"], block["pooled"]]
    table = pd.DataFrame([_cells(r) for r in rows])
    paras = (
        f"{len(block['recordings'])} recordings, each detected and tracked on its own (a track "
        "never runs from one recording into the next), then pooled: the pooled counts are the "
        "sums of the recordings' counts, and precision, recall, the paper's rates and average "
        "precision are recomputed from the pooled matches (detections ranked by score across "
        "every recording), not averaged. The last row, COMBINED, is the pooled one; every "
        "other section of this report shows the pooled figures.",
        "Frames are numbered on across the recordings in the tables (frame), each with its "
        "recording and its number there (recording, recording_frame); recordings.csv has "
        "this table for every detector.",
        "The papers' threshold study and Lee's classifier are run per recording: evaluate a "
        "recording on its own for them.",
    )
    caption = f"Per recording, {PAPER_DETECTOR} detector (configured patterns) and tracks"
    return [Section("dataset", TITLE, paras, (Table(table, caption),))]


def _rate(j: dict[str, Any]) -> str:
    return "–" if j["value"] is None else f"{j['value']:.2f} ({j['k']}/{j['n']})"


def _cells(row: dict[str, Any]) -> dict[str, Any]:
    d = row[PAPER_DETECTOR]
    ap = d["average_precision"]
    tracks = row.get("tracks")
    return {
        "recording": row["recording"],
        "frames": row["frames"],
        "labelled": row["labelled_frames"],
        "doors": row["detectable_doors"],
        "hits": d["tp"],
        "false": d["fp"],
        "missed": d["fn"],
        "precision": _rate(d["precision"]),
        "recall": _rate(d["recall"]),
        "AP": "–" if ap is None else f"{ap:.3f}",
        "track precision": _rate(tracks["precision"]) if tracks else "–",
        "track recall": _rate(tracks["recall"]) if tracks else "–",
    }
