"""Streaming reader of recordings: frames with their labels and nearest side messages.

``open_recording`` opens the container the path holds (:mod:`doorbench.data.containers`: an
MCAP file, a rosbag2 directory, a ROS 1 bag, a folder of images or a video) and checks the
image topic. ``Recording.frames`` then assembles frames from the container's messages in
log-time order with one code path for every container (:mod:`doorbench.data.assembly`),
decoding each stream by the table of :mod:`doorbench.data.streams`; ``frames(indices)``
reads only the pieces that hold those frames (plus neighbours within the pairing window).
A :class:`Recording` is cheap to pickle: a worker can be handed it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import logging
import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from doorbench.camera import Camera, Rig
from doorbench.data import messages as m
from doorbench.data.assembly import FrameAssembler, PendingImage, StampConflict
from doorbench.data.containers import Container, open_container
from doorbench.data.damage import Damage, SkippedFrame
from doorbench.data.jsonl import LabelFile, read_label_file
from doorbench.data.pairing import LabelMatch, default_label_tolerance_ns, match_labels
from doorbench.data.streams import Stream, frame_streams, side_streams, stamp_of
from doorbench.data.topics import DEFAULT_TOPICS, IMAGE_TYPES, Topics
from doorbench.errors import DoorbenchError
from doorbench.records import Detection, Frame, FrameLabels, WallAreas

log = logging.getLogger("doorbench")
_noted: set[tuple[str, str]] = set()  # (path, topic) of image topics already picked once


@dataclass
class Recording:
    """An opened recording: a container, the topics to read, the pairing settings."""

    path: Path
    container: Container
    topics: Topics = DEFAULT_TOPICS
    tolerance_s: float = 0.05
    max_delay_s: float = 1.0
    external_labels: dict[int, FrameLabels] | None = None
    camera_override: Camera | None = None
    rig_override: Rig | None = None
    label_match: LabelMatch | None = None  # how the external labels met the images
    label_notes: tuple[str, ...] = ()  # one line each: what the external labels did
    on_stamp_conflict: str = "skip"  # see doorbench.data.assembly.STAMP_POLICIES

    # ---- what the recording holds ---------------------------------------------------------
    @property
    def kind(self) -> str:
        """What container the recording is (e.g. ``rosbag2 directory (mcap storage)``)."""
        return self.container.kind

    @property
    def camera(self) -> Camera:
        """The given camera, else the recording's; with the given rig's values over it."""
        camera = self.camera_override
        if camera is None:
            meta = self.container.metadata.get("camera")
            if meta is None:
                raise DoorbenchError(
                    f"{self.path}: no 'camera' metadata record; give the camera with --camera "
                    "FILE (doorbench camera YAML, Kalibr camchain, OCamCalib calib_results.txt "
                    "or OpenCV omnidir YAML; open_recording(..., camera=...) in Python)"
                )
            suspect = self.damage.metadata_doubt
            if suspect:
                raise DoorbenchError(
                    f"{self.path}: the 'camera' metadata record cannot be trusted: {suspect}; "
                    "give the camera with --camera FILE"
                )
            camera = Camera.from_metadata(meta, f"{self.path}: camera metadata")
        return camera if self.rig_override is None else camera.with_rig(self.rig_override)

    @property
    def description(self) -> dict[str, str]:
        return dict(self.container.metadata.get("dataset", {}))

    @property
    def damage(self) -> Damage:
        return self.container.damage

    @property
    def skipped(self) -> list[SkippedFrame]:
        return [self.damage.skipped[i] for i in sorted(self.damage.skipped)]

    def topic_types(self) -> dict[str, str]:
        """Topic -> type name of every topic the recording defines."""
        return self.container.topic_types()

    def topic_counts(self) -> dict[str, int]:
        """Readable messages per topic."""
        return self.container.topic_counts()

    def has_topic(self, topic: str) -> bool:
        return self.topic_counts().get(topic, 0) > 0

    def __len__(self) -> int:
        """Image messages the recording holds: the range of frame indices. Images lost to
        damage keep their indices where their place is known (an MCAP chunk whose message
        index survived) but are not yielded, so ``frames(range(len(rec)))`` reads
        everything that can be read."""
        return self.container.image_count(self.topics.image)

    # ---- messages -------------------------------------------------------------------------
    def messages(self, topic: str) -> Iterator[tuple[int, Any]]:
        """(log time, deserialised message) of one topic; a record that does not parse is
        noted in the damage report and skipped."""
        for index, (_t, log_time, payload) in enumerate(self.container.read({topic})):
            try:
                yield log_time, self.container.decode(topic, payload)
            except Exception as exc:  # untrusted bytes: any decoder failure is a bad record
                self._note(
                    f"{self.path}: {topic} record {index} (log time {log_time} ns) "
                    f"does not parse: {exc}"
                )

    def image_stamps(self) -> list[int]:
        """Header stamps of every readable image (log time where a container has no header
        or it is zero), read from the first bytes of each CDR record: nothing is decoded."""
        out = []
        for _topic, log_time, payload in self.container.read({self.topics.image}):
            stamp = 0
            if isinstance(payload, bytes | bytearray | memoryview) and len(payload) >= 12:
                # CDR: encapsulation (4 bytes, the second says the byte order), header.stamp
                sec, nsec = struct.unpack_from("<iI" if payload[1] else ">iI", payload, 4)
                stamp = sec * 1_000_000_000 + nsec
            out.append(stamp or log_time)
        return out

    def match_external(self, file: LabelFile, tolerance_s: float | None = None) -> None:
        """Take ``file``'s records as this recording's labels, each on the image nearest its
        stamp within ``tolerance_s`` (default half a frame period); notes what happened."""
        stamps = self.image_stamps()
        tol = default_label_tolerance_ns(stamps) if tolerance_s is None else int(tolerance_s * 1e9)
        match = match_labels(list(file.labels), stamps, tol, file.where)
        self.external_labels = {img: file.labels[lab] for img, lab in match.by_image.items()}
        self.label_match = match
        notes = []
        infile = self.topic_counts().get(self.topics.labels, 0)
        if infile:
            notes.append(
                f"LABELS: {file.path} overrides the recording's {infile} in-file label "
                f"records ({self.topics.labels})"
            )
        seconds = f"{tol / 1e9:.6g} s"
        if match.unmatched:
            first = match.unmatched[0]
            notes.append(
                f"LABELS: {len(match.unmatched)} of {match.records} records are within "
                f"{seconds} of no image stamp and are not used (first: {file.where(first)}, "
                f"stamp_ns {first})"
            )
        if match.nearer_of_two:
            first = match.nearer_of_two[0]
            notes.append(
                f"LABELS: {len(match.nearer_of_two)} records are within {seconds} of two "
                f"images and label the nearer (first: {file.where(first)})"
            )
        self.label_notes = tuple(notes)

    def areas(self) -> list[WallAreas]:
        """The wall areas of each pass (Lee §2), in log-time order."""
        return [m.wall_areas(msg) for _t, msg in self.messages(self.topics.areas)]

    def detections(self) -> Iterator[tuple[int, str, list[Detection]]]:
        """(image stamp, detector name, detections) of a result file's detection records."""
        for _t, msg in self.messages(self.topics.detections):
            yield m.detections(msg)

    def labels(self) -> Iterator[tuple[int, FrameLabels]]:
        """(stamp, labels) of every in-file label record that parses (external ones win)."""
        if self.external_labels is not None:
            yield from sorted(self.external_labels.items())
            return
        for log_time, msg in self.messages(self.topics.labels):
            try:
                yield m.frame_labels(msg)
            except ValueError as exc:
                self._note(
                    f"{self.path}: {self.topics.labels} record at log time {log_time} ns "
                    f"does not parse ({exc})"
                )

    # ---- frames ---------------------------------------------------------------------------
    def frames(self, indices: Sequence[int] | None = None) -> Iterator[Frame]:
        """Frames in log-time order (``indices``: only those image ordinals). A frame whose
        image does not decode or whose label does not parse is skipped and recorded in
        :attr:`skipped`; indices of the other frames do not move.

        ``Frame.labels`` is ``None`` when there is no label for the frame's stamp (flagged
        ``no-labels-for-stamp`` if the recording has labels at all): unknown, which is not
        the same as ``FrameLabels()``, a frame labelled as showing no door."""
        if indices is None:
            yield from self._frames(None, 0, None)
            return
        wanted = {int(i) for i in indices}
        if wanted and (min(wanted) < 0 or max(wanted) >= len(self)):
            raise DoorbenchError(
                f"{self.path}: frame index out of range: {min(wanted)}..{max(wanted)} "
                f"requested, the recording has frames 0..{len(self) - 1}"
            )
        margin = int((self.tolerance_s + self.max_delay_s) * 1e9)
        for window, first in self.container.runs(self.topics.image, wanted, margin):
            yield from self._frames(window, first, wanted)

    def _frames(
        self, window: Any, first: int, wanted: set[int] | None, sized: bool = True
    ) -> Iterator[Frame]:
        t = self.topics
        streams = {t.of(s.name): s for s in frame_streams()}

        def skip(p: PendingImage, stream: str, reason: str) -> None:
            topic = t.of(stream)
            where = f"{self.path}: {topic} record at log time {p.log_time} ns"
            text = reason if reason.startswith(str(self.path)) else f"{where}: {reason}"
            self.damage.skipped[p.index] = SkippedFrame(p.index, p.stamp_ns, topic, text)

        assembler = FrameAssembler(
            tolerance_ns=int(self.tolerance_s * 1e9),
            max_delay_ns=int(self.max_delay_s * 1e9),
            sides={s.name for s in side_streams() if self.has_topic(t.of(s.name))},
            has_labels=self.external_labels is not None or self.has_topic(t.labels),
            external=self.external_labels,
            wanted=wanted,
            skip=skip,
            on_stamp_conflict=self.on_stamp_conflict,
            size=self._camera_size() if sized else None,
        )
        index = first - 1

        def lost(counts: dict[str, int]) -> None:  # keep the indices of later frames
            nonlocal index
            index += counts.get(t.image, 0)

        for topic, log_time, payload in self.container.read(set(streams), window, lost):
            stream = streams[topic]
            decoded = self._decode(stream, topic, log_time, payload)
            if stream.role == "image":
                index += 1
                if isinstance(decoded, str):
                    skip(PendingImage(index, log_time, log_time, None), "image", decoded)
                    continue
                image = PendingImage(index, decoded[0], log_time, decoded[1], _digest(payload))
                try:  # neighbours read only for their side messages are checked, not decoded
                    assembler.add_image(image)
                except StampConflict as exc:
                    raise DoorbenchError(
                        f"{self.path}: {topic} record at log time {log_time} ns: {exc} "
                        "(--on-stamp-conflict error)"
                    ) from None
            elif stream.role == "labels":
                stamp, value = (log_time, decoded) if isinstance(decoded, str) else decoded
                assembler.add_labels(stamp, value)
            elif isinstance(decoded, str):
                self._note(decoded)
            else:
                assembler.add_side(stream.name, *decoded)
            yield from assembler.ready(log_time)
        yield from assembler.finish()

    def _camera_size(self) -> tuple[int, int] | None:
        """(height, width) of the camera, when there is one to check the images against."""
        try:
            camera = self.camera
        except DoorbenchError:  # no camera: nothing to check; a stage that needs one says so
            return None
        return camera.height, camera.width

    def check_camera(self, sample: int = 3) -> None:
        """Refuse a camera that does not fit the images: a size none of the first ``sample``
        readable frames has, or a usable ring that reaches no pixel of them. (One frame of
        another size is only skipped, when it is read.)"""
        try:
            camera = self.camera
        except DoorbenchError:
            return
        skipped = dict(self.damage.skipped)  # a look at the first frames: nothing recorded
        frames = list(itertools.islice(self._frames(None, 0, None, sized=False), sample))
        self.damage.skipped.clear()
        self.damage.skipped.update(skipped)
        if not frames:
            return
        source = "--camera" if self.camera_override is not None else "the 'camera' metadata"
        sizes = {f.image.shape[1::-1] for f in frames}
        if (camera.width, camera.height) not in sizes:
            seen = ", ".join(f"{w}x{h}" for w, h in sorted(sizes))
            raise DoorbenchError(
                f"{self.path}: camera ({source}) is {camera.width}x{camera.height} but the "
                f"images are {seen} (frames {', '.join(str(f.index) for f in frames)})"
            )
        cx, cy = camera.centre
        corners = [(0, 0), (camera.width, 0), (0, camera.height), (camera.width, camera.height)]
        reach = max(float(np.hypot(u - cx, v - cy)) for u, v in corners)
        inside = 0 <= cx <= camera.width and 0 <= cy <= camera.height
        if not inside or camera.radius > reach:
            raise DoorbenchError(
                f"{self.path}: camera ({source}): the usable radius {camera.radius:g} px about "
                f"the centre ({cx:g}, {cy:g}) does not fit the {camera.width}x{camera.height} "
                f"images (it may reach {reach:.0f} px from the centre at most)"
            )

    def _note(self, text: str) -> None:
        if text not in self.damage.notes:
            self.damage.notes.append(text)

    def _decode(self, stream: Stream, topic: str, log_time: int, payload: Any) -> Any:
        """(stamp, value) of one record, or a sentence saying why it is unusable."""
        assert stream.decode is not None, f"stream {stream.name} has no decoder"
        try:
            msg = self.container.decode(topic, payload)
            stamp = stamp_of(msg, log_time)
            return stamp, stream.decode(msg, stamp)
        except Exception as exc:  # untrusted bytes: any decoder failure is a bad record
            return f"{self.path}: {topic} record at log time {log_time} ns does not parse ({exc})"


def _digest(payload: Any) -> bytes:
    """A short digest of a raw record (empty for containers whose records are not bytes)."""
    if isinstance(payload, bytes | bytearray | memoryview):
        return hashlib.blake2b(payload, digest_size=16).digest()
    return b""


def _image_topic(container: Container, topics: Topics) -> Topics:
    """``topics`` with the image topic checked: the default topic, when missing, is replaced
    by the one image topic the recording has (with a one-line note); several, or none, is an
    error listing what there is."""
    types = container.topic_types()
    path = container.path
    images = sorted(k for k, v in types.items() if v in IMAGE_TYPES)
    if topics.image in types:
        if types[topics.image] not in IMAGE_TYPES:
            raise DoorbenchError(
                f"{path}: topic {topics.image} is {types[topics.image]}, expected "
                f"{' or '.join(IMAGE_TYPES)}"
                + (f" (image topics: {', '.join(images)})" if images else "")
            )
        return topics
    if topics.image == DEFAULT_TOPICS.image and len(images) == 1:
        if len(types) > 1 and (str(path), images[0]) not in _noted:
            _noted.add((str(path), images[0]))
            log.warning("note: %s: reading images from %s (the only image topic)", path, images[0])
        return dataclasses.replace(topics, image=images[0])
    have = ", ".join(f"{k} ({v})" for k, v in sorted(types.items())) or "none"
    if len(images) > 1:
        raise DoorbenchError(
            f"{path}: no image topic {topics.image!r}, and several image topics: "
            f"{', '.join(images)}. Choose one with --image-topic."
        )
    raise DoorbenchError(
        f"{path}: no image topic {topics.image!r}; the recording has: {have}. "
        "Name the image topic of this recording (e.g. --image-topic)."
    )


def open_recording(
    path: str | Path,
    labels: str | Path | None = None,
    topics: Topics = DEFAULT_TOPICS,
    tolerance_s: float = 0.05,
    camera: Camera | None = None,
    max_delay_s: float = 1.0,
    verify: bool = True,
    rig: Rig | None = None,
    rate_hz: float | None = None,
    label_tolerance_s: float | None = None,
    on_stamp_conflict: str = "skip",
) -> Recording:
    """Open ``path`` (any container :func:`~doorbench.data.containers.open_container` reads)
    and return a :class:`Recording`.

    ``labels``: a JSON Lines file whose records override the in-file labels, each on the
    image nearest its stamp within ``label_tolerance_s`` (default half a frame period).
    ``tolerance_s``: how far in time a side message may be from its image.
    ``max_delay_s``: how late a message may be logged after its header stamp.
    ``camera``: the camera model to use instead of the recording's; ``rig``: rig values
    (mount height, centre up/down, yaw, radii) over the camera's.
    ``verify``: check every MCAP chunk's CRC now (the damage report is then complete at
    once); ``False`` trusts a sound summary, for workers re-opening a file the parent
    verified.
    ``rate_hz``: frame rate of a folder of images or a video, when stamps are to be
    ``index / rate`` rather than the file names' or the container's.
    ``on_stamp_conflict``: what to do with images whose stamps cannot all be right
    (:data:`~doorbench.data.assembly.STAMP_POLICIES`).
    """
    path = Path(path)
    container = open_container(path, verify=verify, rate_hz=rate_hz)
    recording = Recording(
        path=path,
        container=container,
        topics=_image_topic(container, topics),
        tolerance_s=tolerance_s,
        max_delay_s=max_delay_s,
        camera_override=camera,
        rig_override=rig,
        on_stamp_conflict=on_stamp_conflict,
    )
    if verify:
        recording.check_camera()
    if labels is not None:
        known = camera
        if known is None and "camera" in container.metadata:
            try:
                known = recording.camera
            except DoorbenchError:  # a record that needs the camera says so itself
                known = None
        recording.match_external(read_label_file(labels, known), label_tolerance_s)
    return recording
