"""CVAT for images 1.1 XML: posts and lintels as two-point polylines with attributes.

One ``<image>`` per labelled frame, named ``{stamp_ns}.png`` (``doorbench labels export
--images DIR`` writes the frames under those names for a CVAT task). In it a ``frame`` tag
(attributes ``sequence``, ``pass_index``) marks it labelled, a ``door`` tag per door carries
what is said of the whole door (``door_id``, ``state``, ``double_door``, ``open_angle``,
``distance``, ``contrast``; a door with no part drawn is still there), and each post
(attributes ``door_id``, ``post`` 0 or 1, ``double``) and lintel (``door_id``, ``double``)
is a polyline from one end to the other. ``unknown`` is the labeller's "cannot tell". A
polyline of more points keeps its first and last.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from doorbench.data.exchange.values import (
    flag_text,
    flag_value,
    number_text,
    number_value,
    state_text,
    state_value,
)
from doorbench.data.hand_labels import HandDoor, HandFrame, Points
from doorbench.errors import DoorbenchError
from doorbench.records import DOOR_STATES

_TAG_ATTRIBUTES = {
    "frame": [("sequence", "text", ""), ("pass_index", "number", "0")],
    "door": [
        ("door_id", "text", ""),
        ("state", "select", ",".join([*DOOR_STATES, "unknown"])),
        ("double_door", "select", "false,true,unknown"),
        ("open_angle", "text", "unknown"),
        ("distance", "text", "unknown"),
        ("contrast", "text", "unknown"),
    ],
}
_SHAPE_ATTRIBUTES = {
    "post": [
        ("door_id", "text", ""),
        ("post", "select", "0,1"),
        ("double", "select", "false,true,unknown"),
    ],
    "lintel": [("door_id", "text", ""), ("double", "select", "false,true,unknown")],
}


def _attrs(parent: ET.Element, values: dict[str, str]) -> None:
    for name, value in values.items():
        ET.SubElement(parent, "attribute", name=name).text = value


def _meta(root: ET.Element, size: int) -> None:
    task = ET.SubElement(ET.SubElement(root, "meta"), "task")
    ET.SubElement(task, "name").text = "doorbench doors"
    ET.SubElement(task, "size").text = str(size)
    labels = ET.SubElement(task, "labels")
    for name, kind, attributes in [
        *(
            ("post" if n == "post" else "lintel", "polyline", a)
            for n, a in _SHAPE_ATTRIBUTES.items()
        ),
        *((n, "tag", a) for n, a in _TAG_ATTRIBUTES.items()),
    ]:
        label = ET.SubElement(labels, "label")
        ET.SubElement(label, "name").text = name
        ET.SubElement(label, "type").text = kind
        attrs = ET.SubElement(label, "attributes")
        for attr, input_type, values in attributes:
            a = ET.SubElement(attrs, "attribute")
            ET.SubElement(a, "name").text = attr
            ET.SubElement(a, "mutable").text = "False"
            ET.SubElement(a, "input_type").text = input_type
            ET.SubElement(a, "default_value").text = values.split(",")[0]
            ET.SubElement(a, "values").text = values.replace(",", "\n")


def _polyline(image: ET.Element, label: str, pts: Points, attrs: dict[str, str]) -> None:
    points = f"{pts[0]!r},{pts[1]!r};{pts[2]!r},{pts[3]!r}"
    shape = ET.SubElement(
        image, "polyline", label=label, source="manual", occluded="0", points=points, z_order="0"
    )
    _attrs(shape, attrs)


def to_cvat(frames: Iterable[HandFrame], width: int, height: int) -> str:
    """CVAT for images 1.1 XML of labelled frames (images ``{stamp_ns}.png``)."""
    frames = sorted(frames, key=lambda f: f.stamp_ns)
    root = ET.Element("annotations")
    ET.SubElement(root, "version").text = "1.1"
    _meta(root, len(frames))
    for k, f in enumerate(frames):
        image = ET.SubElement(
            root, "image", id=str(k), name=f"{f.stamp_ns}.png", width=str(width), height=str(height)
        )
        tag = ET.SubElement(image, "tag", label="frame", source="manual")
        _attrs(tag, {"sequence": f.sequence, "pass_index": str(f.pass_index)})
        for d in f.doors:
            tag = ET.SubElement(image, "tag", label="door", source="manual")
            _attrs(
                tag,
                {
                    "door_id": d.id,
                    "state": state_text(d.state),
                    "double_door": flag_text(d.double_door),
                    "open_angle": number_text(d.open_angle),
                    "distance": number_text(d.distance),
                    "contrast": number_text(d.contrast),
                },
            )
            for p, pts in enumerate(d.posts):
                if pts is not None:
                    _polyline(
                        image,
                        "post",
                        pts,
                        {"door_id": d.id, "post": str(p), "double": flag_text(d.post_double[p])},
                    )
            if d.lintel is not None:
                _polyline(
                    image,
                    "lintel",
                    d.lintel,
                    {"door_id": d.id, "double": flag_text(d.lintel_double)},
                )
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _values(element: ET.Element, where: str, needed: Iterable[str]) -> dict[str, str]:
    values = {a.get("name", ""): (a.text or "") for a in element.findall("attribute")}
    for name in needed:
        if name not in values:
            raise ValueError(f"{where}: attribute {name!r} missing")
    return values


def _points(text: str, where: str) -> Points:
    try:
        pts = [tuple(float(x) for x in p.split(",")) for p in text.strip().split(";")]
    except ValueError as exc:
        raise ValueError(f"{where}: points {text!r} do not parse") from exc
    if len(pts) < 2 or any(len(p) != 2 for p in pts):
        raise ValueError(f"{where}: expected at least two points u,v;u,v, got {text!r}")
    return (pts[0][0], pts[0][1], pts[-1][0], pts[-1][1])


@dataclass
class _Door:
    """A door being gathered from its tag and polylines."""

    id: str
    state: str | None = "closed"
    double_door: bool | None = False
    open_angle: float | None = None
    distance: float | None = None
    contrast: float | None = None
    posts: list[Points | None] = field(default_factory=lambda: [None, None])
    post_double: list[bool | None] = field(default_factory=lambda: [False, False])
    lintel: Points | None = None
    lintel_double: bool | None = False

    def door(self) -> HandDoor:
        return HandDoor(
            self.id,
            (self.posts[0], self.posts[1]),
            self.lintel,
            (self.post_double[0], self.post_double[1]),
            self.lintel_double,
            self.double_door,
            self.state,
            self.open_angle,
            self.distance,
            self.contrast,
        )


def _door_tag(tag: ET.Element, where: str) -> _Door:
    v = _values(tag, f"{where}: door tag", ("door_id",))
    state = state_value(v.get("state", "closed"))
    if state is not None and state not in DOOR_STATES:
        raise ValueError(
            f"{where}: door {v['door_id']!r}: state {state!r} is not one of "
            f"{', '.join(DOOR_STATES)} or unknown"
        )
    return _Door(
        v["door_id"],
        state,
        flag_value(v.get("double_door", "false"), f"{where}: double_door"),
        number_value(v.get("open_angle", "unknown"), f"{where}: open_angle"),
        number_value(v.get("distance", "unknown"), f"{where}: distance"),
        number_value(v.get("contrast", "unknown"), f"{where}: contrast"),
    )


def _image(image: ET.Element) -> HandFrame | None:
    name = image.get("name", "")
    where = f"image {name!r}"
    try:
        stamp = int(Path(name).stem)
    except ValueError as exc:
        raise ValueError(
            f"{where}: the image name must be the frame's stamp_ns (e.g. 1700000000.png)"
        ) from exc
    frame_tags = [t for t in image.findall("tag") if t.get("label") == "frame"]
    doors: dict[str, _Door] = {}
    for t in image.findall("tag"):
        if t.get("label") == "door":
            door = _door_tag(t, where)
            if door.id in doors:
                raise ValueError(f"{where}: door {door.id!r} has two door tags")
            doors[door.id] = door
    for shape in image.findall("polyline"):
        label = shape.get("label", "")
        if label not in _SHAPE_ATTRIBUTES:
            continue
        v = _values(shape, f"{where}: {label} polyline", ("door_id",))
        door = doors.setdefault(v["door_id"], _Door(v["door_id"]))
        pts = _points(shape.get("points", ""), f"{where}: {label} of {door.id!r}")
        double = flag_value(v.get("double", "false"), f"{where}: {label} double")
        if label == "lintel":
            door.lintel, door.lintel_double = pts, double
            continue
        k = v.get("post") or ("0" if door.posts[0] is None else "1")
        if k not in ("0", "1") or door.posts[int(k)] is not None:
            raise ValueError(f"{where}: door {door.id!r}: post {k!r} twice, or not 0 or 1")
        door.posts[int(k)], door.post_double[int(k)] = pts, double
    if not frame_tags and not doors:
        return None  # an image nobody labelled
    seq = _values(frame_tags[0], f"{where}: frame tag", ()) if frame_tags else {}
    try:
        pass_index = int(seq.get("pass_index", "0") or 0)
    except ValueError as exc:
        raise ValueError(
            f"{where}: pass_index {seq.get('pass_index')!r} is not an integer"
        ) from exc
    return HandFrame(
        stamp, tuple(d.door() for d in doors.values()), seq.get("sequence", ""), pass_index
    )


def from_cvat(text: str, where: str = "CVAT XML") -> list[HandFrame]:
    """Labelled frames of a CVAT for images 1.1 XML export; DoorbenchError names the image."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise DoorbenchError(f"{where}: not XML ({exc})") from exc
    if root.tag != "annotations":
        raise DoorbenchError(
            f"{where}: expected <annotations> (CVAT for images 1.1), got <{root.tag}>"
        )
    out = []
    for image in root.iter("image"):
        try:
            frame = _image(image)
        except ValueError as exc:
            raise DoorbenchError(f"{where}: {exc}") from exc
        if frame is not None:
            out.append(frame)
    return out
