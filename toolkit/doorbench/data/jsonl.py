"""External labels as JSON Lines: one record per image stamp, the fields of ``DoorLabels``.

A real recording is labelled by hand or by another tool; its labels live beside it (under
``labels/``) instead of inside it, and override the in-file ``/doors/labels``; each record is
matched to the image nearest its stamp (:func:`doorbench.data.pairing.match_labels`). Every
record is checked field by field, types here and meaning in :mod:`doorbench.label_rules`, so a
mistake is reported with file, line and field rather than surfacing later as a wrong metric.
A record may give as little as the image end points of the parts a person sees: the rest is
derived by the simulator's own rules (:func:`doorbench.label_rules.complete_door`) or left
unknown (JSON ``null`` or ``"unknown"``). Format: ``labels/README.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from doorbench.camera import Camera
from doorbench.errors import DoorbenchError
from doorbench.label_rules import check_distractor, check_door, check_frame, complete_door
from doorbench.records import DistractorLabel, DoorLabel, FrameLabels, Pose2D, Segment

UNKNOWN = "unknown"  # besides JSON null: a value a person could not tell

# ---- export ---------------------------------------------------------------------------------


def _segment(s: Segment) -> list[float]:
    return [s.u0, s.v0, s.u1, s.v1]


def door_to_json(d: DoorLabel) -> dict[str, Any]:
    return {
        "id": d.id,
        "post_bearing": list(d.post_bearing),
        "post_segment": [_segment(s) for s in d.post_segment],
        "post_visible": list(d.post_visible),
        "post_double": list(d.post_double),
        "lintel_bearing": d.lintel_bearing,
        "lintel_segment": _segment(d.lintel_segment),
        "lintel_visible": d.lintel_visible,
        "lintel_double": d.lintel_double,
        "double_door": d.double_door,
        "pattern": d.pattern,
        "state": d.state,
        "open_angle": d.open_angle,
        "distance": d.distance,
        "width": d.width,
        "contrast": d.contrast,
        "occlusion": d.occlusion,
        "occluded_by": d.occluded_by,
        "robot_in_door": [d.robot_in_door.x, d.robot_in_door.y, d.robot_in_door.theta],
        "robot_inside": d.robot_inside,
    }


def labels_to_json(stamp_ns: int, labels: FrameLabels) -> dict[str, Any]:
    return {
        "stamp_ns": int(stamp_ns),
        "sequence": labels.sequence,
        "pass_index": labels.pass_index,
        "doors": [door_to_json(d) for d in labels.doors],
        "distractors": [
            {"id": x.id, "cls": x.cls, "bearing": list(x.bearing), "distance": x.distance}
            for x in labels.distractors
        ],
    }


def write_labels(path: str | Path, records: Iterable[tuple[int, FrameLabels]]) -> int:
    """Write one JSON line per (stamp, labels); returns the number of lines."""
    n = 0
    with open(path, "w", encoding="utf-8") as f:
        for stamp_ns, labels in records:
            f.write(json.dumps(labels_to_json(stamp_ns, labels), sort_keys=False) + "\n")
            n += 1
    return n


# ---- import ---------------------------------------------------------------------------------


class _Fields:
    """Typed access to one JSON object; errors name the field path."""

    def __init__(self, data: Any, where: str) -> None:
        if not isinstance(data, Mapping):
            raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
        self.data, self.where = data, where

    def check_keys(self, known: Iterable[str], required: Iterable[str]) -> None:
        unknown = sorted(set(self.data) - set(known))
        if unknown:
            raise ValueError(f"{self.where}.{unknown[0]}: unknown field")
        for key in required:
            if key not in self.data:
                raise ValueError(f"{self.where}.{key}: missing (required)")

    def has(self, key: str) -> bool:
        return key in self.data

    def unknown(self, key: str) -> bool:
        """The record says it does not know (null or "unknown"), or leaves the field out."""
        v = self.data.get(key)
        return v is None or v == UNKNOWN

    def number(self, key: str, default: float | None = None) -> float:
        v = self.data.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ValueError(f"{self.where}.{key}: expected a finite number, got {v!r}")
        return float(v)

    def maybe_number(self, key: str) -> float | None:
        return None if self.unknown(key) else self.number(key)

    def integer(self, key: str, default: int | None = None) -> int:
        v = self.data.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"{self.where}.{key}: expected an integer, got {v!r}")
        return v

    def string(self, key: str, default: str | None = None) -> str:
        v = self.data.get(key, default)
        if not isinstance(v, str):
            raise ValueError(f"{self.where}.{key}: expected a string, got {v!r}")
        return v

    def flag(self, key: str, default: bool | None = None) -> bool:
        v = self.data.get(key, default)
        if not isinstance(v, bool):
            raise ValueError(f"{self.where}.{key}: expected true or false, got {v!r}")
        return v

    def maybe_flag(self, key: str) -> bool | None:
        return None if self.unknown(key) else self.flag(key)

    def items(self, key: str, default: list[Any] | None = None) -> list[Any]:
        v = self.data.get(key, default)
        if not isinstance(v, list):
            raise ValueError(f"{self.where}.{key}: expected a list, got {v!r}")
        return v

    def vector(self, key: str, n: int, kind: str, default: list[Any] | None = None) -> list[Any]:
        """A list of ``n`` finite numbers (kind 'number'), booleans ('bool') or booleans and
        unknowns ('bool?': null or "unknown" become None)."""
        v = self.items(key, default)

        def ok(x: Any) -> bool:
            if kind == "bool?" and (x is None or x == UNKNOWN):
                return True
            if kind != "number":
                return isinstance(x, bool)
            return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)

        if len(v) != n or not all(ok(x) for x in v):
            what = {"number": "numbers (finite)", "bool": "bools", "bool?": "bools (or null)"}
            raise ValueError(f"{self.where}.{key}: expected {n} {what[kind]}, got {v!r}")
        if kind == "bool?":
            return [None if x is None or x == UNKNOWN else x for x in v]
        return [x if kind == "bool" else float(x) for x in v]

    def segment(self, value: Any, key: str) -> Segment:
        """An ``[u0, v0, u1, v1]`` segment; ``null`` is a part not marked (``Segment()``)."""
        if value is None:
            return Segment()
        holder = _Fields({key: value}, self.where)
        return Segment(*holder.vector(key, 4, "number"))


_DOOR_KEYS = [f.name for f in fields(DoorLabel)]


def door_from_json(data: Any, where: str, camera: Camera | None = None) -> DoorLabel:
    """One door of a record: types checked, left-out fields derived or unknown, values checked
    against what they can mean (:func:`doorbench.label_rules.check_door`)."""
    f = _Fields(data, where)
    f.check_keys(_DOOR_KEYS, ("id",))
    if not f.has("post_bearing") and not f.has("post_segment"):
        raise ValueError(f"{where}.post_bearing: missing (give post_bearing or post_segment)")
    segs = f.items("post_segment", [None, None])
    if len(segs) != 2:
        raise ValueError(f"{where}.post_segment: expected 2 segments, got {len(segs)}")
    given = {k for k in _DOOR_KEYS if f.has(k)}
    door = DoorLabel(
        id=f.string("id"),
        post_bearing=tuple(f.vector("post_bearing", 2, "number", [0.0, 0.0])),  # type: ignore[arg-type]
        post_segment=(f.segment(segs[0], "post_segment[0]"), f.segment(segs[1], "post_segment[1]")),
        post_visible=tuple(f.vector("post_visible", 2, "bool", [True, True])),  # type: ignore[arg-type]
        post_double=tuple(f.vector("post_double", 2, "bool?", [None, None])),  # type: ignore[arg-type]
        lintel_bearing=f.number("lintel_bearing", 0.0),
        lintel_segment=f.segment(f.data.get("lintel_segment"), "lintel_segment"),
        lintel_visible=f.flag("lintel_visible", True),
        lintel_double=f.maybe_flag("lintel_double"),
        double_door=f.maybe_flag("double_door"),
        pattern=f.string("pattern", ""),
        state=None if f.unknown("state") else f.string("state"),
        open_angle=f.maybe_number("open_angle"),
        distance=f.maybe_number("distance"),
        width=f.number("width", 0.0),
        contrast=f.maybe_number("contrast"),
        occlusion=f.number("occlusion", 0.0),
        occluded_by=f.string("occluded_by", ""),
        robot_in_door=Pose2D(*f.vector("robot_in_door", 3, "number", [0.0, 0.0, 0.0])),
        robot_inside=f.maybe_flag("robot_inside"),
    )
    check_door(door, where)  # as written: errors name the fields as the record has them
    return complete_door(door, given, camera, where)  # derived values are valid by the rules


def distractor_from_json(data: Any, where: str) -> DistractorLabel:
    f = _Fields(data, where)
    f.check_keys(("id", "cls", "bearing", "distance"), ("id", "cls", "bearing"))
    b0, b1 = f.vector("bearing", 2, "number")
    d = DistractorLabel(f.string("id"), f.string("cls"), (b0, b1), f.number("distance", 0.0))
    check_distractor(d, where)
    return d


def labels_from_json(data: Any, camera: Camera | None = None) -> tuple[int, FrameLabels]:
    f = _Fields(data, "record")
    f.check_keys(("stamp_ns", "sequence", "pass_index", "doors", "distractors"), ("stamp_ns",))
    doors = tuple(
        door_from_json(d, f"doors[{i}]", camera) for i, d in enumerate(f.items("doors", []))
    )
    distractors = tuple(
        distractor_from_json(d, f"distractors[{i}]")
        for i, d in enumerate(f.items("distractors", []))
    )
    labels = FrameLabels(doors, distractors, f.string("sequence", ""), f.integer("pass_index", 0))
    stamp = f.integer("stamp_ns")
    check_frame(labels, stamp, "record")
    return stamp, labels


@dataclass(frozen=True)
class LabelFile:
    """The records of one labels file by stamp, with the line each came from."""

    path: Path
    labels: dict[int, FrameLabels]
    lines: dict[int, int]

    def where(self, stamp_ns: int) -> str:
        return f"{self.path}:{self.lines[stamp_ns]}"


def json_records(path: Path) -> Iterator[tuple[int, Any]]:
    """(line number, parsed JSON) of every non-blank line of a JSON Lines labels file; an
    unreadable file or a line that is not JSON is one error naming the file and line."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DoorbenchError(f"{path}: cannot read labels ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise DoorbenchError(f"{path}: labels are not UTF-8 text ({exc})") from exc
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            yield number, json.loads(line)
        except json.JSONDecodeError as exc:
            raise DoorbenchError(f"{path}:{number}: not valid JSON ({exc.msg})") from exc


def read_label_file(path: str | Path, camera: Camera | None = None) -> LabelFile:
    """Every record of a JSON Lines file; DoorbenchError names file, line and field.
    ``camera`` turns image points into bearings and distances where a record leaves them out;
    a file with no record at all is an error."""
    path = Path(path)
    out: dict[int, FrameLabels] = {}
    lines: dict[int, int] = {}
    for number, record in json_records(path):
        try:
            stamp, labels = labels_from_json(record, camera)
        except ValueError as exc:
            raise DoorbenchError(f"{path}:{number}: {exc}") from exc
        if stamp in out:
            raise DoorbenchError(
                f"{path}:{number}: stamp_ns {stamp} appears twice (first on line {lines[stamp]})"
            )
        out[stamp], lines[stamp] = labels, number
    if not out:
        raise DoorbenchError(f"LABELS: {path} holds no label record (it is empty)")
    return LabelFile(path, out, lines)


def read_labels(path: str | Path, camera: Camera | None = None) -> dict[int, FrameLabels]:
    """Stamp (ns) -> labels of a JSON Lines file (see :func:`read_label_file`)."""
    return read_label_file(path, camera).labels
