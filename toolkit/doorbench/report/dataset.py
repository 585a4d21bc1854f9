"""The report's section of a dataset of many recordings: one row per recording and the
pooled row (:mod:`doorbench.evaluate.pooled`), so a reader sees which recording the pooled
figures owe most to. A report of one recording has no such section."""

from __future__ import annotations

from typing import Any

import pandas as pd

from doorbench.detect.registry import PAPER_DETECTOR, detector_names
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
    out = [Section("dataset", TITLE, paras, (Table(table, caption),))]
    if block.get("domains"):
        out.append(_domains(block["domains"]))
    return out


DOMAINS_TITLE = "Per domain: the figures of each kind of building"


def _domains(rows: list[dict[str, Any]]) -> Section:
    """Each domain's figures for every detector, and its false doors by cause."""
    detectors = detector_names()
    figures = pd.DataFrame(
        [
            {
                "domain": r["domain"],
                "detector": e,
                "labelled frames": r["labelled_frames"],
                "precision": _with_ci(r[e]["precision"]),
                "recall": _with_ci(r[e]["recall"]),
                "F1": _f1(r[e]["f1"]),
                "images with a false door": _rate(r[e]["images_with_false_door"]),
                "images with a missed door": _rate(r[e]["images_with_missed_door"]),
            }
            for r in rows
            for e in detectors
        ]
    )
    causes = pd.DataFrame(
        [
            {"domain": r["domain"], "cause": cause}
            | {e: r[e]["fp_causes"].get(cause, 0) for e in detectors}
            for r in rows
            for cause in dict.fromkeys(k for e in detectors for k in r[e]["fp_causes"])
        ],
        columns=["domain", "cause", *detectors],
    )
    paras = (
        "The recordings grouped by their domain (the dataset file's 'domain' of each "
        "recording): each domain's counts are those of its recordings' pooled matches "
        "(configured patterns), so the domains' counts sum to the pooled ones. Intervals are "
        "Wilson's; F1 = 2TP / (2TP + FP + FN), its interval J's Wilson interval (J = TP / "
        "(TP + FP + FN)) carried through F1 = 2J / (1 + J). Images with a false door are "
        "counted among the labelled images, images with a missed door among those with a "
        "counted door.",
        "False doors by cause: the class of the labelled object or line whose bearing span "
        "the false door falls on (the confusers of the simulator's domains: furniture, rugs, "
        "signs, handrails, equipment, room corners, glass mullions; a wall-ceiling edge in "
        "the lintel band, floorboard seams or a rug only when nothing narrower and no door "
        "explains it), 'door-offset' on a door's span beyond the tolerance, 'other' when "
        "nothing labelled is there.",
    )
    return Section(
        "domains",
        DOMAINS_TITLE,
        paras,
        (
            Table(figures, "Per domain and detector (configured patterns)"),
            Table(causes, "False doors by cause, per domain (counts per detector)"),
        ),
    )


def _with_ci(j: dict[str, Any]) -> str:
    if j["value"] is None:
        return _rate(j)
    return f"{_rate(j)} [{j['ci'][0]:.2f}, {j['ci'][1]:.2f}]"


def _f1(j: dict[str, Any]) -> str:
    if j["value"] is None:
        return "–"
    return f"{j['value']:.2f} [{j['ci'][0]:.2f}, {j['ci'][1]:.2f}]"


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
