"""Labels a person gives: image points of the posts' and lintel's ends, ``null`` for unknown.

A labeller clicks the two ends of each post and of the lintel and says what they can tell
(state, double lines, double door); everything else is unknown, written ``null``. The
record is the JSON Lines format of ``labels/README.md`` with those nulls, and it carries
what follows from the clicks through the camera (pixel -> bearing), so a reader needs no
camera to use it: each post's bearing, the lintel's bearing, which parts are visible, the
posts ordered so that post 0 -> post 1 runs counter-clockwise (``records.DoorLabel``) and
each post's top end (the higher ray) first. ``pattern`` is left ``null``: it follows from
the parts and their double lines by the simulator's rule (``sim.labels.expected_pattern``),
which the data layer cannot call.

This module is the one place that builds and parses these records (the labelling app, the
CVAT and Label Studio conversions and ``doorbench labels check`` all go through it). It
also reads the full records the simulator's labels export (``doorbench inspect
--export-labels``), keeping the fields a person gives.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from doorbench.camera import Camera
from doorbench.data.jsonl import json_records
from doorbench.errors import DoorbenchError
from doorbench.records import DOOR_STATES, DoorLabel

Points = tuple[float, float, float, float]  # u0, v0, u1, v1 (px)
POINT_DECIMALS = 3  # image points are kept to 1/1000 px (a click is not finer)
Flag = bool | None  # None: the labeller cannot tell


@dataclass(frozen=True)
class HandDoor:
    """One door as a person labels it; ``None`` wherever they cannot tell (or did not draw)."""

    id: str
    posts: tuple[Points | None, Points | None] = (None, None)
    lintel: Points | None = None
    post_double: tuple[Flag, Flag] = (False, False)
    lintel_double: Flag = False
    double_door: Flag = False
    state: str | None = "closed"
    open_angle: float | None = None
    distance: float | None = None
    contrast: float | None = None


@dataclass(frozen=True)
class HandFrame:
    """One labelled image: its stamp and every door in it (none: labelled as showing none)."""

    stamp_ns: int
    doors: tuple[HandDoor, ...] = ()
    sequence: str = ""
    pass_index: int = 0


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _mean_bearing(camera: Camera, pts: Points) -> float:
    b = camera.bearing(np.array([[pts[0], pts[1]], [pts[2], pts[3]]], float))
    return float(math.atan2(np.sin(b).sum(), np.cos(b).sum()))


def _top_first(camera: Camera, pts: Points) -> Points:
    e = camera.elevation(np.array([[pts[0], pts[1]], [pts[2], pts[3]]], float))
    return pts if e[0] >= e[1] else (pts[2], pts[3], pts[0], pts[1])


def _rounded(pts: Points) -> Points:
    u0, v0, u1, v1 = (round(float(x), POINT_DECIMALS) for x in pts)
    return (u0, v0, u1, v1)


def normalised(door: HandDoor, camera: Camera) -> HandDoor:
    """The same door with its posts in counter-clockwise order and each post top end first,
    its lintel from post 0's side to post 1's (the order of ``records.DoorLabel``); image
    points rounded to :data:`POINT_DECIMALS`."""
    posts = [None if p is None else _top_first(camera, _rounded(p)) for p in door.posts]
    doubles = list(door.post_double)
    drawn = [k for k in (0, 1) if posts[k] is not None]
    if len(drawn) == 2:
        if _wrap(_mean_bearing(camera, posts[1]) - _mean_bearing(camera, posts[0])) < 0:  # type: ignore[arg-type]
            posts, doubles = posts[::-1], doubles[::-1]
    elif len(drawn) == 1 and door.lintel is not None:
        # one post: post 0 if it stands at the lintel's clockwise end, else post 1
        b = camera.bearing(np.array([door.lintel[:2], door.lintel[2:]], float))
        cw, ccw = (0, 1) if _wrap(float(b[1] - b[0])) >= 0 else (1, 0)
        post_b = _mean_bearing(camera, posts[drawn[0]])  # type: ignore[arg-type]
        slot = 0 if abs(_wrap(post_b - float(b[cw]))) <= abs(_wrap(post_b - float(b[ccw]))) else 1
        if slot != drawn[0]:
            posts, doubles = posts[::-1], doubles[::-1]
    lintel = None if door.lintel is None else _rounded(door.lintel)
    if lintel is not None:
        b = camera.bearing(np.array([lintel[:2], lintel[2:]], float))
        if _wrap(float(b[1] - b[0])) < 0:
            lintel = (lintel[2], lintel[3], lintel[0], lintel[1])
    return HandDoor(
        door.id,
        (posts[0], posts[1]),
        lintel,
        (doubles[0], doubles[1]),
        door.lintel_double,
        door.double_door,
        door.state,
        door.open_angle,
        door.distance,
        door.contrast,
    )


# ---- records --------------------------------------------------------------------------------


def door_record(door: HandDoor, camera: Camera) -> dict[str, Any]:
    """The JSON object of one door: the clicks, what follows from them, null where unknown
    (the expected pattern is left to the reader, which derives it by the simulator's rules,
    :mod:`doorbench.label_rules`)."""
    d = normalised(door, camera)
    open_angle = 0.0 if d.open_angle is None and d.state == "closed" else d.open_angle
    return {
        "id": d.id,
        "post_bearing": [None if p is None else _mean_bearing(camera, p) for p in d.posts],
        "post_segment": [None if p is None else list(p) for p in d.posts],
        "post_visible": [p is not None for p in d.posts],
        "post_double": list(d.post_double),
        "lintel_bearing": None if d.lintel is None else _mean_bearing(camera, d.lintel),
        "lintel_segment": None if d.lintel is None else list(d.lintel),
        "lintel_visible": d.lintel is not None,
        "lintel_double": d.lintel_double,
        "double_door": d.double_door,
        "state": d.state,
        "open_angle": open_angle,
        "distance": d.distance,
        "contrast": d.contrast,
    }


def frame_record(frame: HandFrame, camera: Camera) -> dict[str, Any]:
    """The JSON Lines record of one labelled image."""
    return {
        "stamp_ns": int(frame.stamp_ns),
        "sequence": frame.sequence,
        "pass_index": frame.pass_index,
        "doors": [door_record(d, camera) for d in frame.doors],
    }


# ---- parsing --------------------------------------------------------------------------------

# the full format's fields (records.DoorLabel); those a person does not give are dropped
_DOOR_KEYS = {f.name for f in fields(DoorLabel)} | {"post_segment", "lintel_segment"}


def _number(v: Any, where: str) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{where}: expected a finite number or null, got {v!r}")
    return float(v)


def _flag(v: Any, where: str) -> Flag:
    if v is not None and not isinstance(v, bool):
        raise ValueError(f"{where}: expected true, false or null, got {v!r}")
    return v


def _points(v: Any, where: str) -> Points | None:
    if v is None:
        return None
    if not isinstance(v, list) or len(v) != 4:
        raise ValueError(f"{where}: expected [u0, v0, u1, v1] or null, got {v!r}")
    u0, v0, u1, v1 = (_number(x, where) for x in v)
    if None in (u0, v0, u1, v1):
        raise ValueError(f"{where}: expected [u0, v0, u1, v1] or null, got {v!r}")
    return (u0, v0, u1, v1)  # type: ignore[return-value]


def _pair(v: Any, where: str) -> list[Any]:
    if not isinstance(v, list) or len(v) != 2:
        raise ValueError(f"{where}: expected a list of 2, got {v!r}")
    return v


def door_from_record(data: Any, where: str) -> HandDoor:
    """A door from its JSON object (this module's records or the full format)."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
    unknown = sorted(set(data) - _DOOR_KEYS)
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: unknown field")
    door_id = data.get("id")
    if not isinstance(door_id, str) or not door_id:
        raise ValueError(f"{where}.id: expected a non-empty string, got {door_id!r}")
    visible = _pair(data.get("post_visible", [True, True]), f"{where}.post_visible")
    segments = _pair(data.get("post_segment", [None, None]), f"{where}.post_segment")
    posts = tuple(
        None if visible[k] is False else _points(segments[k], f"{where}.post_segment[{k}]")
        for k in range(2)
    )
    doubles = _pair(data.get("post_double", [False, False]), f"{where}.post_double")
    lintel = (
        None
        if data.get("lintel_visible", True) is False
        else _points(data.get("lintel_segment"), f"{where}.lintel_segment")
    )
    state = data.get("state", "closed")
    if state is not None and state not in DOOR_STATES:
        raise ValueError(f"{where}.state: {state!r} is not one of {', '.join(DOOR_STATES)} or null")
    return HandDoor(
        id=door_id,
        posts=(posts[0], posts[1]),
        lintel=lintel,
        post_double=(
            _flag(doubles[0], f"{where}.post_double[0]"),
            _flag(doubles[1], f"{where}.post_double[1]"),
        ),
        lintel_double=_flag(data.get("lintel_double", False), f"{where}.lintel_double"),
        double_door=_flag(data.get("double_door", False), f"{where}.double_door"),
        state=state,
        open_angle=_number(data.get("open_angle"), f"{where}.open_angle"),
        distance=_number(data.get("distance"), f"{where}.distance"),
        contrast=_number(data.get("contrast"), f"{where}.contrast"),
    )


def frame_from_record(data: Any) -> HandFrame:
    """A labelled image from its JSON Lines record; ValueError names the field."""
    if not isinstance(data, Mapping):
        raise ValueError(f"record: expected an object, got {type(data).__name__}")
    unknown = sorted(set(data) - {"stamp_ns", "sequence", "pass_index", "doors", "distractors"})
    if unknown:
        raise ValueError(f"record.{unknown[0]}: unknown field")
    stamp = data.get("stamp_ns")
    if isinstance(stamp, bool) or not isinstance(stamp, int):
        raise ValueError(f"record.stamp_ns: expected an integer, got {stamp!r}")
    doors = data.get("doors", [])
    if not isinstance(doors, list):
        raise ValueError(f"record.doors: expected a list, got {doors!r}")
    sequence, pass_index = data.get("sequence", ""), data.get("pass_index", 0)
    if not isinstance(sequence, str):
        raise ValueError(f"record.sequence: expected a string, got {sequence!r}")
    if isinstance(pass_index, bool) or not isinstance(pass_index, int):
        raise ValueError(f"record.pass_index: expected an integer, got {pass_index!r}")
    return HandFrame(
        stamp,
        tuple(door_from_record(d, f"doors[{i}]") for i, d in enumerate(doors)),
        sequence,
        pass_index,
    )


def iter_hand_labels(path: str | Path) -> Iterator[tuple[int, HandFrame]]:
    """(line number, frame) of every record of a JSON Lines file, duplicates included (for
    ``labels check``); DoorbenchError names the file, the line and the field."""
    path = Path(path)
    for number, record in json_records(path):
        try:
            yield number, frame_from_record(record)
        except ValueError as exc:
            raise DoorbenchError(f"{path}:{number}: {exc}") from exc


def read_hand_labels(path: str | Path) -> dict[int, HandFrame]:
    """Stamp -> labelled frame of a JSON Lines file; a stamp given twice is an error."""
    out: dict[int, HandFrame] = {}
    for number, frame in iter_hand_labels(path):
        if frame.stamp_ns in out:
            raise DoorbenchError(f"{path}:{number}: stamp_ns {frame.stamp_ns} appears twice")
        out[frame.stamp_ns] = frame
    return out


def records_text(frames: list[HandFrame], camera: Camera) -> str:
    """The JSON Lines text of labelled frames, in stamp order."""
    return "".join(
        json.dumps(frame_record(f, camera)) + "\n" for f in sorted(frames, key=lambda f: f.stamp_ns)
    )
