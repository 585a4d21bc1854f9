"""Foxglove ``ImageAnnotations`` overlays: labelled doors and detections drawn on the omni frame.

They exist only for viewing results in Foxglove / Lichtblick; nothing reads them back.
Labels are drawn in green, detections in orange, each with its pattern letter.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from doorbench.data.messages import _cls, time_msg
from doorbench.records import Detection, FrameLabels, Segment

LABEL_RGBA = (0.1, 0.9, 0.2, 1.0)
DETECTION_RGBA = (1.0, 0.55, 0.0, 1.0)
LINE_LIST = 4  # foxglove_msgs/PointsAnnotation.LINE_LIST


def _color(rgba: tuple[float, float, float, float]) -> Any:
    r, g, b, a = rgba
    return _cls("foxglove_msgs/msg/Color")(r=r, g=g, b=b, a=a)


def _lines(
    stamp_ns: int, segments: Sequence[Segment], rgba: tuple[float, float, float, float]
) -> Any:
    point = _cls("foxglove_msgs/msg/Point2")
    points = [point(x=x, y=y) for s in segments for x, y in ((s.u0, s.v0), (s.u1, s.v1))]
    return _cls("foxglove_msgs/msg/PointsAnnotation")(
        timestamp=time_msg(stamp_ns),
        type=LINE_LIST,
        points=points,
        outline_color=_color(rgba),
        outline_colors=[],
        fill_color=_color((0.0, 0.0, 0.0, 0.0)),
        thickness=2.0,
    )


def _text(stamp_ns: int, at: Segment, text: str, rgba: tuple[float, float, float, float]) -> Any:
    return _cls("foxglove_msgs/msg/TextAnnotation")(
        timestamp=time_msg(stamp_ns),
        position=_cls("foxglove_msgs/msg/Point2")(x=at.u0, y=at.v0),
        text=text,
        font_size=12.0,
        text_color=_color(rgba),
        background_color=_color((0.0, 0.0, 0.0, 0.5)),
    )


def image_annotations_msg(
    stamp_ns: int, detections: Sequence[Detection], labels: FrameLabels | None = None
) -> Any:
    """One ``ImageAnnotations`` with the posts and lintels of labels and detections."""
    points, texts = [], []
    for door in labels.doors if labels else ():
        parts = [s for s, seen in zip(door.post_segment, door.post_visible, strict=True) if seen]
        parts += [door.lintel_segment] if door.lintel_visible else []
        if parts:
            points.append(_lines(stamp_ns, parts, LABEL_RGBA))
            texts.append(_text(stamp_ns, parts[0], f"{door.id} {door.pattern or '-'}", LABEL_RGBA))
    for det in detections:
        parts = [s for s, seen in zip(det.post_segment, det.post_present, strict=True) if seen]
        parts += [det.lintel_segment] if det.has_lintel else []
        if parts:
            points.append(_lines(stamp_ns, parts, DETECTION_RGBA))
            texts.append(_text(stamp_ns, parts[0], det.pattern, DETECTION_RGBA))
    return _cls("foxglove_msgs/msg/ImageAnnotations")(circles=[], points=points, texts=texts)
