"""Topic names of a recording and the ROS 2 type each one carries.

Real recordings name their topics as they like, so every name is a field; the defaults are
the ones the simulator writes (design notes, "Recordings").
"""

from __future__ import annotations

from dataclasses import dataclass, fields

IMAGE_TYPE = "sensor_msgs/msg/CompressedImage"
SCAN_TYPE = "sensor_msgs/msg/LaserScan"
ODOM_TYPE = "nav_msgs/msg/Odometry"
POSE_TYPE = "geometry_msgs/msg/PoseStamped"
LABELS_TYPE = "doorbench_msgs/msg/DoorLabels"
AREAS_TYPE = "doorbench_msgs/msg/WallAreas"
DETECTIONS_TYPE = "doorbench_msgs/msg/DoorDetections"
ANNOTATIONS_TYPE = "foxglove_msgs/msg/ImageAnnotations"


@dataclass(frozen=True)
class Topics:
    """Where each stream lives in a recording."""

    image: str = "/omni/image/compressed"
    scan: str = "/scan"
    odom: str = "/odom"
    ground_truth: str = "/ground_truth/pose"
    labels: str = "/doors/labels"
    areas: str = "/doors/areas"
    detections: str = "/doors/detections"
    annotations: str = "/doors/annotations"

    def types(self) -> dict[str, str]:
        """Topic name -> ROS 2 type name, for every stream."""
        return {getattr(self, f.name): TOPIC_TYPES[f.name] for f in fields(self)}


TOPIC_TYPES = {
    "image": IMAGE_TYPE,
    "scan": SCAN_TYPE,
    "odom": ODOM_TYPE,
    "ground_truth": POSE_TYPE,
    "labels": LABELS_TYPE,
    "areas": AREAS_TYPE,
    "detections": DETECTIONS_TYPE,
    "annotations": ANNOTATIONS_TYPE,
}

DEFAULT_TOPICS = Topics()
