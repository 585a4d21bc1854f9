"""Topic names of a recording and the ROS 2 type each one carries.

Real recordings name their topics as they like, so every stream's topic is a field; the
defaults and types come from the stream table (:mod:`doorbench.data.streams`). Streams
registered beyond the core ones keep their default topic unless ``extra`` names another.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from doorbench.data.streams import STREAMS

IMAGE_TYPE = STREAMS["image"].type
IMAGE_TYPES = STREAMS["image"].types
SCAN_TYPE = STREAMS["scan"].type
ODOM_TYPE = STREAMS["odom"].type
POSE_TYPE = STREAMS["ground_truth"].type
LABELS_TYPE = STREAMS["labels"].type
AREAS_TYPE = STREAMS["areas"].type
DETECTIONS_TYPE = STREAMS["detections"].type
ANNOTATIONS_TYPE = STREAMS["annotations"].type


@dataclass(frozen=True)
class Topics:
    """Where each stream lives in a recording."""

    image: str = STREAMS["image"].topic
    scan: str = STREAMS["scan"].topic
    odom: str = STREAMS["odom"].topic
    ground_truth: str = STREAMS["ground_truth"].topic
    labels: str = STREAMS["labels"].topic
    areas: str = STREAMS["areas"].topic
    detections: str = STREAMS["detections"].topic
    annotations: str = STREAMS["annotations"].topic
    extra: tuple[tuple[str, str], ...] = ()  # (stream name, topic) of registered streams

    def of(self, name: str) -> str:
        """Topic of stream ``name``."""
        if name in CORE_NAMES:
            return str(getattr(self, name))
        return dict(self.extra).get(name, STREAMS[name].topic)

    def types(self) -> dict[str, str]:
        """Topic name -> ROS 2 type name, for every stream."""
        return {self.of(name): s.type for name, s in STREAMS.items()}


CORE_NAMES = tuple(f.name for f in fields(Topics) if f.name != "extra")
DEFAULT_TOPICS = Topics()
