"""Label Studio JSON: one task per labelled frame, each end of a post or lintel a keypoint.

Label Studio draws no polylines, so each end is a ``keypointlabels`` region (``post 0 end
0`` ... ``lintel end 1``; x, y in percent of the image, from its top-left corner) whose
region meta text is the door id. What is said of the door (``state``, ``double_door``,
``post0_double``, ``post1_double``, ``lintel_double`` as choices; ``open_angle``,
``distance``, ``contrast`` as text) are per-region results on the door's first keypoint;
``unknown`` is the labeller's "cannot tell". The task's data holds the image
(``{stamp_ns}.png``), ``stamp_ns``, ``sequence`` and ``pass_index``. :data:`LABEL_CONFIG`
is the matching labelling interface. Points are kept to 1/1000 px, as doorbench records
them, so a round trip gives the same records.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any

from doorbench.data.exchange.values import (
    flag_text,
    flag_value,
    number_text,
    number_value,
    state_text,
    state_value,
)
from doorbench.data.hand_labels import POINT_DECIMALS, HandDoor, HandFrame, Points
from doorbench.errors import DoorbenchError
from doorbench.records import DOOR_STATES

ENDS = [f"post {p} end {e}" for p in (0, 1) for e in (0, 1)] + ["lintel end 0", "lintel end 1"]
_FLAGS = ("double_door", "post0_double", "post1_double", "lintel_double")
_NUMBERS = ("open_angle", "distance", "contrast")
_CHOICES = '<Choice value="false"/><Choice value="true"/><Choice value="unknown"/>'
LABEL_CONFIG = (
    "<View>\n"
    '  <Image name="image" value="$image"/>\n'
    '  <KeyPointLabels name="end" toName="image">'
    + "".join(f'<Label value="{e}"/>' for e in ENDS)
    + "</KeyPointLabels>\n"
    '  <Choices name="state" toName="image" perRegion="true">'
    + "".join(f'<Choice value="{s}"/>' for s in (*DOOR_STATES, "unknown"))
    + "</Choices>\n"
    + "".join(
        f'  <Choices name="{f}" toName="image" perRegion="true">{_CHOICES}</Choices>\n'
        for f in _FLAGS
    )
    + "".join(f'  <TextArea name="{f}" toName="image" perRegion="true"/>\n' for f in _NUMBERS)
    + "</View>\n"
)


def _ends(door: HandDoor) -> list[tuple[str, float, float]]:
    out = []
    for name, pts in (
        ("post 0", door.posts[0]),
        ("post 1", door.posts[1]),
        ("lintel", door.lintel),
    ):
        if pts is not None:
            out += [(f"{name} end 0", pts[0], pts[1]), (f"{name} end 1", pts[2], pts[3])]
    return out


def to_labelstudio(
    frames: Iterable[HandFrame], width: int, height: int
) -> tuple[list[dict[str, Any]], int]:
    """Label Studio tasks of labelled frames, and how many doors had no part drawn (a
    keypoint format cannot carry those; they are left out)."""
    tasks, dropped = [], 0
    for k, f in enumerate(sorted(frames, key=lambda f: f.stamp_ns)):
        result: list[dict[str, Any]] = []
        for n, d in enumerate(f.doors):
            ends = _ends(d)
            if not ends:
                dropped += 1
                continue
            for e, (label, u, v) in enumerate(ends):
                result.append(
                    {
                        "id": f"d{n}e{e}",
                        "type": "keypointlabels",
                        "from_name": "end",
                        "to_name": "image",
                        "original_width": width,
                        "original_height": height,
                        "image_rotation": 0,
                        "meta": {"text": [d.id]},
                        "value": {
                            "x": (u + 0.5) * 100.0 / width,
                            "y": (v + 0.5) * 100.0 / height,
                            "width": 0.5,
                            "keypointlabels": [label],
                        },
                    }
                )
            said = {
                "state": state_text(d.state),
                "double_door": flag_text(d.double_door),
                "post0_double": flag_text(d.post_double[0]),
                "post1_double": flag_text(d.post_double[1]),
                "lintel_double": flag_text(d.lintel_double),
            }
            for name, value in said.items():
                result.append(
                    {
                        "id": f"d{n}e0",
                        "type": "choices",
                        "from_name": name,
                        "to_name": "image",
                        "value": {"choices": [value]},
                    }
                )
            for name, number in zip(_NUMBERS, (d.open_angle, d.distance, d.contrast), strict=True):
                result.append(
                    {
                        "id": f"d{n}e0",
                        "type": "textarea",
                        "from_name": name,
                        "to_name": "image",
                        "value": {"text": [number_text(number)]},
                    }
                )
        tasks.append(
            {
                "id": k + 1,
                "data": {
                    "image": f"{f.stamp_ns}.png",
                    "stamp_ns": f.stamp_ns,
                    "sequence": f.sequence,
                    "pass_index": f.pass_index,
                },
                "annotations": [{"id": k + 1, "result": result}],
            }
        )
    return tasks, dropped


def _task(task: Any, where: str) -> HandFrame:
    if not isinstance(task, dict) or not isinstance(task.get("data"), dict):
        raise ValueError(f"{where}: expected a task object with data")
    data = task["data"]
    stamp = data.get("stamp_ns")
    if isinstance(stamp, bool) or not isinstance(stamp, int):
        raise ValueError(
            f"{where}: data.stamp_ns: expected the frame's integer stamp, got {stamp!r}"
        )
    annotations = task.get("annotations") or []
    result = annotations[-1].get("result", []) if annotations else []  # the latest annotation
    region_door: dict[str, str] = {}
    points: dict[str, dict[str, tuple[float, float]]] = {}
    width = height = 0
    for r in result:
        if r.get("type") != "keypointlabels":
            continue
        meta = (r.get("meta") or {}).get("text") or []
        value = r.get("value") or {}
        labels = value.get("keypointlabels") or []
        if not meta or not labels or labels[0] not in ENDS:
            raise ValueError(
                f"{where}: keypoint {r.get('id')!r} needs an end label and a door id (meta text)"
            )
        width, height = int(r["original_width"]), int(r["original_height"])
        u = round(float(value["x"]) * width / 100.0 - 0.5, POINT_DECIMALS)
        v = round(float(value["y"]) * height / 100.0 - 0.5, POINT_DECIMALS)
        door_id = str(meta[0])
        region_door[str(r.get("id"))] = door_id
        if labels[0] in points.setdefault(door_id, {}):
            raise ValueError(f"{where}: door {door_id!r} has {labels[0]!r} twice")
        points[door_id][labels[0]] = (u, v)
    said: dict[str, dict[str, str]] = {d: {} for d in points}
    for r in result:
        if r.get("type") not in ("choices", "textarea"):
            continue
        owner = region_door.get(str(r.get("id")))
        if owner is None:
            continue
        values = (r.get("value") or {}).get("choices" if r["type"] == "choices" else "text") or []
        if values:
            said[owner][r.get("from_name", "")] = str(values[0])
    doors = []
    for door_id, ends in points.items():

        def part(name: str, door_id: str = door_id, ends: dict = ends) -> Points | None:
            a, b = ends.get(f"{name} end 0"), ends.get(f"{name} end 1")
            if (a is None) != (b is None):
                raise ValueError(f"{where}: door {door_id!r}: {name} has one end only")
            return None if a is None or b is None else (a[0], a[1], b[0], b[1])

        s = said[door_id]
        state = state_value(s.get("state", "closed"))
        if state is not None and state not in DOOR_STATES:
            raise ValueError(f"{where}: door {door_id!r}: state {state!r} is not known")
        doors.append(
            HandDoor(
                id=door_id,
                posts=(part("post 0"), part("post 1")),
                lintel=part("lintel"),
                post_double=(
                    flag_value(s.get("post0_double", "false"), f"{where}: post0_double"),
                    flag_value(s.get("post1_double", "false"), f"{where}: post1_double"),
                ),
                lintel_double=flag_value(
                    s.get("lintel_double", "false"), f"{where}: lintel_double"
                ),
                double_door=flag_value(s.get("double_door", "false"), f"{where}: double_door"),
                state=state,
                open_angle=number_value(s.get("open_angle", "unknown"), f"{where}: open_angle"),
                distance=number_value(s.get("distance", "unknown"), f"{where}: distance"),
                contrast=number_value(s.get("contrast", "unknown"), f"{where}: contrast"),
            )
        )
    return HandFrame(
        stamp, tuple(doors), str(data.get("sequence", "")), int(data.get("pass_index", 0))
    )


def from_labelstudio(text: str, where: str = "Label Studio JSON") -> list[HandFrame]:
    """Labelled frames of a Label Studio JSON export (a list of tasks)."""
    try:
        tasks = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DoorbenchError(f"{where}: not JSON ({exc.msg})") from exc
    if not isinstance(tasks, list):
        raise DoorbenchError(f"{where}: expected a list of tasks (Label Studio's JSON export)")
    try:
        return [_task(t, f"{where}: task {k}") for k, t in enumerate(tasks)]
    except (ValueError, KeyError, TypeError) as exc:
        raise DoorbenchError(f"{where}: {exc}") from exc
