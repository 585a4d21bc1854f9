"""Write a recording: MCAP, ``ros2`` profile, CDR messages, ``ros2msg`` schemas.

Chunks are zstd-compressed and about 1 MiB, so a damaged chunk loses about a second of
data; CRCs are on so the reader can tell. The camera model and the dataset description go
in metadata records ``camera`` and ``dataset`` written before any message, so even a file
cut short keeps them. No wall-clock time goes into the file: identical input gives an
identical file.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any, BinaryIO

import cv2
import numpy as np
from mcap.writer import CompressionType, Writer

from doorbench import __version__
from doorbench.camera import Camera
from doorbench.data import messages as m
from doorbench.data.annotations import image_annotations_msg
from doorbench.data.streams import STREAMS, frame_streams, frame_value
from doorbench.data.topics import DEFAULT_TOPICS, Topics
from doorbench.errors import DoorbenchError
from doorbench.records import Detection, Frame, FrameLabels, WallAreas

CHUNK_SIZE = 1 << 20
IMAGE_FORMATS = ("jpeg", "png")


class RecordingWriter:
    """Context manager writing one recording: ``with RecordingWriter(path, cam, {}) as w:``."""

    def __init__(
        self,
        path: str | Path,
        camera: Camera,
        description: Mapping[str, str],
        topics: Topics = DEFAULT_TOPICS,
        image_format: str = "jpeg",
        jpeg_quality: int = 90,
        chunk_size: int = CHUNK_SIZE,
    ) -> None:
        if image_format not in IMAGE_FORMATS:
            raise DoorbenchError(f"image format {image_format!r}: expected one of {IMAGE_FORMATS}")
        self.path = Path(path)
        self.topics = topics
        self.image_format = image_format
        self.jpeg_quality = int(jpeg_quality)
        self._camera = camera
        self._description = {str(k): str(v) for k, v in sorted(description.items())}
        self._chunk_size = chunk_size
        self._file: BinaryIO | None = None
        self._writer: Writer | None = None
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[str, int] = {}
        self.counts: dict[str, int] = {}

    # ---- lifecycle ------------------------------------------------------------------------
    def __enter__(self) -> RecordingWriter:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer = Writer(
            self._file,
            chunk_size=self._chunk_size,
            compression=CompressionType.ZSTD,
            enable_data_crcs=True,  # covers the metadata, which has no CRC of its own
        )
        self._writer.start(profile="ros2", library=f"doorbench {__version__}")
        self._writer.add_metadata("camera", self._camera.to_metadata())
        self._writer.add_metadata("dataset", self._description)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Write the summary (indexes, statistics) and close; a file never closed has none."""
        if self._writer is not None and self._file is not None:
            self._writer.finish()
            self._file.close()
        self._writer = None
        self._file = None

    # ---- low level ------------------------------------------------------------------------
    def _channel(self, topic: str, typename: str) -> int:
        if topic not in self._channels:
            assert self._writer is not None, "use RecordingWriter as a context manager"
            if typename not in self._schemas:
                self._schemas[typename] = self._writer.register_schema(
                    name=typename, encoding="ros2msg", data=m.schema_text(typename).encode()
                )
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=self._schemas[typename]
            )
        return self._channels[topic]

    def write_message(self, topic: str, typename: str, stamp_ns: int, message: Any) -> None:
        """Serialise ``message`` to CDR and log it at ``stamp_ns`` (log = publish = stamp)."""
        if self._writer is None:
            raise DoorbenchError(f"{self.path}: writer is not open (use it in a with block)")
        channel = self._channel(topic, typename)
        seq = self._sequence.get(topic, 0)
        self._writer.add_message(
            channel_id=channel,
            log_time=int(stamp_ns),
            publish_time=int(stamp_ns),
            data=m.serialize(message, typename),
            sequence=seq,
        )
        self._sequence[topic] = seq + 1
        self.counts[topic] = self.counts.get(topic, 0) + 1

    # ---- streams --------------------------------------------------------------------------
    def encode_image(self, image: np.ndarray) -> bytes:
        """PNG or JPEG bytes of a grey or BGR uint8 image."""
        if image.dtype != np.uint8 or image.ndim not in (2, 3):
            raise DoorbenchError(f"{self.path}: image must be a uint8 grey or BGR array")
        ext, params = (
            (".jpg", [cv2.IMWRITE_JPEG_QUALITY, self.jpeg_quality])
            if self.image_format == "jpeg"
            else (".png", [cv2.IMWRITE_PNG_COMPRESSION, 3])
        )
        ok, buf = cv2.imencode(ext, image, params)
        if not ok:
            raise DoorbenchError(
                f"{self.path}: OpenCV could not encode a {self.image_format} image"
            )
        return buf.tobytes()

    def write_image(self, stamp_ns: int, image: np.ndarray) -> None:
        msg = m.compressed_image_msg(stamp_ns, self.encode_image(image), self.image_format)
        self.write_message(self.topics.image, STREAMS["image"].type, stamp_ns, msg)

    def write(self, stream: str, frame_stamp_ns: int, value: Any) -> None:
        """Write one value of a frame stream (labels, odometry, scan, ground truth, or a
        registered one) by the stream table's encoder."""
        s = STREAMS[stream]
        if s.encode is None:
            raise DoorbenchError(f"stream {stream!r} has no encoder: it cannot be written")
        stamp, msg = s.encode(frame_stamp_ns, value)
        self.write_message(self.topics.of(stream), s.type, stamp, msg)

    def write_areas(self, areas: WallAreas) -> None:
        msg = m.areas_msg(areas)
        self.write_message(self.topics.areas, STREAMS["areas"].type, areas.stamp_ns, msg)

    def write_detections(
        self, stamp_ns: int, detections: Sequence[Detection], detector: str
    ) -> None:
        msg = m.detections_msg(stamp_ns, list(detections), detector)
        self.write_message(self.topics.detections, STREAMS["detections"].type, stamp_ns, msg)

    def write_annotations(
        self, stamp_ns: int, detections: Sequence[Detection], labels: FrameLabels | None = None
    ) -> None:
        msg = image_annotations_msg(stamp_ns, detections, labels)
        self.write_message(self.topics.annotations, STREAMS["annotations"].type, stamp_ns, msg)

    def write_frame(self, frame: Frame) -> None:
        """Image, then whatever the frame carries, in the stream table's order: labels,
        odometry, scan, ground truth, registered streams."""
        self.write_image(frame.stamp_ns, frame.image)
        for s in frame_streams():
            value = frame_value(frame, s.name) if s.role != "image" else None
            if value is not None:
                self.write(s.name, frame.stamp_ns, value)
