"""A video file (anything OpenCV's ``cv2.VideoCapture`` opens: AVI, MKV, MP4, ...), one
frame per video frame, as one ``sensor_msgs/msg/Image`` (``bgr8``) topic.

Stamps are the container's presentation times (``CAP_PROP_POS_MSEC``, from 0), or
``i / HZ`` with ``--rate HZ``. Opening grabs every frame once (no pixel conversion) to count
them and take their times; a video that ends before the frame count its header announces is
reported as damage, with the frames that could not be read counted.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from doorbench.data import messages as m
from doorbench.data.containers.base import Lost, OneImageTopic, time_runs
from doorbench.data.damage import Damage, LostBlock
from doorbench.errors import DoorbenchError

VIDEO_SUFFIXES = (".avi", ".mkv", ".mp4", ".mov", ".m4v", ".webm", ".mpg", ".mpeg", ".ogv")
TOPIC = "/video"
TYPE = "sensor_msgs/msg/Image"


def _capture(path: Path) -> cv2.VideoCapture:
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise DoorbenchError(f"{path}: OpenCV cannot open this video (codec or file damaged?)")
    return cap


@dataclass
class VideoContainer(OneImageTopic):
    TOPIC = TOPIC
    TYPE = TYPE

    path: Path
    stamps: list[int]
    announced: int = 0  # frames the header announces
    kind: str = field(init=False)
    damage: Damage = field(init=False)

    def __post_init__(self) -> None:
        self.damage = Damage(path=str(self.path))
        self.kind = f"video file ({len(self.stamps)} frames)"
        if self.announced > len(self.stamps):
            lost = {TOPIC: self.announced - len(self.stamps)}
            last = self.stamps[-1] if self.stamps else None
            self.damage.lost.append(
                LostBlock(
                    0,
                    "the video ends before the frame count its header announces",
                    last,
                    None,
                    lost,
                    place=f"after frame {len(self.stamps)}",
                )
            )
            self.damage.lost_messages.update(lost)

    @classmethod
    def open(cls, path: Path, rate_hz: float | None = None) -> VideoContainer:
        if rate_hz is not None and not rate_hz > 0:
            raise DoorbenchError(f"--rate: expected a positive frame rate, got {rate_hz}")
        cap = _capture(path)
        try:
            announced = max(int(cap.get(cv2.CAP_PROP_FRAME_COUNT)), 0)
            fps = float(cap.get(cv2.CAP_PROP_FPS))
            times = []
            while cap.grab():
                times.append(round(cap.get(cv2.CAP_PROP_POS_MSEC) * 1e6))
        finally:
            cap.release()
        if not times:
            raise DoorbenchError(f"{path}: the video has no readable frame")
        if rate_hz is None and any(b <= a for a, b in zip(times, times[1:], strict=False)):
            if not fps > 0:
                raise DoorbenchError(f"{path}: the video has no usable frame times; pass --rate HZ")
            rate_hz = fps
        if rate_hz is not None:
            times = [round(i * 1e9 / rate_hz) for i in range(len(times))]
        return cls(path, times, announced=announced)

    def images(self) -> int:
        return len(self.stamps)

    def read(
        self, topics: Collection[str], window: Any = None, on_lost: Lost | None = None
    ) -> Iterator[tuple[str, int, Any]]:
        if TOPIC not in topics:
            return
        start, stop = window if window is not None else (None, None)
        cap = _capture(self.path)
        try:
            for stamp in self.stamps:
                if not cap.grab() or (stop is not None and stamp >= stop):
                    return
                if start is None or stamp >= start:
                    ok, image = cap.retrieve()
                    yield TOPIC, stamp, (stamp, image if ok else None)
        finally:
            cap.release()

    def decode(self, topic: str, payload: Any) -> Any:
        stamp, image = payload
        pixels = np.zeros((0, 0, 3), np.uint8) if image is None else np.ascontiguousarray(image)
        height, width = pixels.shape[:2]
        return m.image_msg(stamp, pixels.reshape(-1), "bgr8", width, height, width * 3)

    def runs(self, image_topic: str, wanted: set[int], margin_ns: int) -> list[tuple[Any, int]]:
        return time_runs(self.stamps, wanted, margin_ns)
