"""Detections of any detector, read from a file so that ``doorbench eval --detections`` scores
them with the same matching, tables and report as its own detectors.

Two formats, stamped like the recording's images:

- an MCAP result file with ``doorbench_msgs/msg/DoorDetections`` on ``/doors/detections``
  (what ``doorbench detect --out`` writes; images are not needed);
- JSON Lines, one record per image: ``{"stamp_ns": 1700000000000000000, "detector": "mine",
  "doors": [{"post_bearing_deg": [12.5, 31.0], "score": 0.9, "pattern": "d"}]}``. A missing
  post is ``null``; ``score`` (default 1) ranks detections for precision-recall curves;
  ``pattern`` (a–j, optional) is Posada's, and a detection without one is never filtered by
  ``detector.patterns.patterns_enabled``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from doorbench.data.containers import open_container
from doorbench.data.reader import Recording
from doorbench.data.topics import DEFAULT_TOPICS, Topics
from doorbench.errors import DoorbenchError
from doorbench.records import PATTERNS, Detection

Detections = dict[int, tuple[Detection, ...]]


def read_detections(path: Path, topics: Topics = DEFAULT_TOPICS) -> tuple[str, Detections]:
    """(detector name, detections by image stamp) of an MCAP result file or JSON Lines."""
    if not path.is_file():
        raise DoorbenchError(f"{path}: no such detections file")
    if path.suffix in (".jsonl", ".json"):
        return _read_jsonl(path)
    recording = Recording(path=path, container=open_container(path), topics=topics)
    if not recording.has_topic(topics.detections):
        raise DoorbenchError(
            f"{path}: no {topics.detections} topic of doorbench_msgs/msg/DoorDetections "
            "(write one with `doorbench detect REC --out RESULTS.mcap`)"
        )
    names: set[str] = set()
    out: Detections = {}
    for stamp, name, dets in recording.detections():
        names.add(name)
        out[stamp] = tuple(dets)
    return _one_name(path, names), out


def _one_name(path: Path, names: set[str]) -> str:
    if len(names) > 1:
        several = ", ".join(sorted(names))
        raise DoorbenchError(f"{path}: detections of several detectors ({several})")
    return next(iter(names), path.stem)


def _read_jsonl(path: Path) -> tuple[str, Detections]:
    names: set[str] = set()
    out: Detections = {}
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        where = f"{path}:{number}"
        try:
            record = json.loads(line)
            stamp = record["stamp_ns"]
            if not isinstance(stamp, int) or isinstance(stamp, bool):
                raise DoorbenchError(f"{where}: stamp_ns: expected an integer, got {stamp!r}")
            names.add(str(record.get("detector", path.stem)))
            doors = tuple(_detection(d, f"{where}: doors[{i}]") for i, d in
                          enumerate(record.get("doors", [])))  # fmt: skip
        except (ValueError, KeyError, TypeError, AttributeError) as exc:
            raise DoorbenchError(f"{where}: not a detections record ({exc})") from exc
        if stamp in out:
            raise DoorbenchError(f"{where}: stamp {stamp} has detections already")
        out[stamp] = doors
    if not out:
        raise DoorbenchError(f"{path}: no detection records")
    return _one_name(path, names), out


def _detection(d: dict[str, Any], where: str) -> Detection:
    posts = d["post_bearing_deg"]
    if not isinstance(posts, list) or len(posts) != 2:
        raise DoorbenchError(f"{where}: post_bearing_deg: expected [b0, b1] (null if missing)")
    present = tuple(p is not None for p in posts)
    if not any(present):
        raise DoorbenchError(f"{where}: post_bearing_deg: at least one post is needed")
    bearings = []
    for p in posts:
        if p is not None and not (isinstance(p, int | float) and math.isfinite(p)):
            raise DoorbenchError(f"{where}: post_bearing_deg: {p!r} is not a finite number")
        bearings.append(math.radians(p) if p is not None else math.nan)
    if not present[0]:
        bearings[0] = bearings[1]
    if not present[1]:
        bearings[1] = bearings[0]
    score = d.get("score", 1.0)
    if not isinstance(score, int | float) or not math.isfinite(score):
        raise DoorbenchError(f"{where}: score: {score!r} is not a finite number")
    pattern = d.get("pattern", "")
    if pattern and (len(pattern) != 1 or pattern not in PATTERNS):
        raise DoorbenchError(f"{where}: pattern: {pattern!r} is not one of {PATTERNS}")
    return Detection(
        pattern=pattern,
        post_present=(present[0], present[1]),
        post_bearing=(bearings[0], bearings[1]),
        score=float(score),
    )
