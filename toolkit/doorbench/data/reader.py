"""Streaming reader of recordings: frames with their labels and nearest side messages.

``open_recording`` scans the file once (every chunk's CRC checked, damage recorded; see
:mod:`doorbench.data.mcapscan`) and keeps only the layout: metadata, channels and one small
entry per chunk. ``Recording.frames`` then decompresses chunks one at a time in log-time
order, so memory stays flat however long the recording; ``frames(indices)`` reads only the
chunks that hold those frames (plus neighbours within the pairing window). A worker
re-opening a file its parent verified can pass ``verify=False``: the layout then comes from
the summary's chunk and message indexes without decompressing anything, or the worker is
handed the pickled :class:`Recording`.
"""

from __future__ import annotations

import heapq
import struct
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.assembly import SIDE_STREAMS, FrameAssembler, PendingImage
from doorbench.data.damage import Damage, LostBlock, SkippedFrame
from doorbench.data.jsonl import LabelFile, read_label_file
from doorbench.data.mcaprecords import CHUNK_ERRORS, Block, block_bytes, messages_of
from doorbench.data.mcapscan import Layout, scan
from doorbench.data.pairing import LabelMatch, default_label_tolerance_ns, match_labels
from doorbench.data.topics import DEFAULT_TOPICS, IMAGE_TYPE, Topics
from doorbench.errors import DoorbenchError
from doorbench.records import Detection, Frame, FrameLabels, Odometry, Pose2D, Scan, WallAreas


@dataclass
class Recording:
    """An opened recording. Cheap to pickle: it holds the layout, not the data."""

    path: Path
    layout: Layout
    topics: Topics = DEFAULT_TOPICS
    tolerance_s: float = 0.05
    max_delay_s: float = 1.0
    external_labels: dict[int, FrameLabels] | None = None  # by the stamp of their image
    camera_override: OmniCamera | None = None
    label_match: LabelMatch | None = None  # how the external labels met the images
    label_notes: tuple[str, ...] = ()  # one line each: what the external labels did
    _order: list[Block] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        self._order = sorted(self.layout.blocks, key=lambda b: (b.start_ns, b.offset))

    # ---- what the file holds --------------------------------------------------------------
    @property
    def camera(self) -> OmniCamera:
        if self.camera_override is not None:
            return self.camera_override
        meta = self.layout.metadata.get("camera")
        if meta is None:
            raise DoorbenchError(
                f"{self.path}: no 'camera' metadata record; pass the camera model explicitly "
                "(open_recording(..., camera=OmniCamera(...)))"
            )
        return OmniCamera.from_metadata(meta, f"{self.path}: camera metadata")

    @property
    def description(self) -> dict[str, str]:
        return dict(self.layout.metadata.get("dataset", {}))

    @property
    def damage(self) -> Damage:
        return self.layout.damage

    @property
    def skipped(self) -> list[SkippedFrame]:
        return [self.damage.skipped[i] for i in sorted(self.damage.skipped)]

    def channel_ids(self, topic: str) -> set[int]:
        return {c.id for c in self.layout.channels.values() if c.topic == topic}

    def topic_types(self) -> dict[str, str]:
        """Topic -> schema (type) name of every channel the file defines."""
        out = {}
        for c in self.layout.channels.values():
            schema = self.layout.schemas.get(c.schema_id)
            out[c.topic] = schema.name if schema else "(no schema)"
        return out

    def topic_counts(self) -> dict[str, int]:
        """Messages per topic in the intact chunks."""
        counts = dict.fromkeys(self.topic_types(), 0)
        counts.update(self._topic_counts([b for b in self.layout.blocks if not b.lost]))
        return counts

    def _topic_counts(self, blocks: Sequence[Block]) -> dict[str, int]:
        counts: dict[str, int] = {}
        for block in blocks:
            for ch, n in block.counts.items():
                channel = self.layout.channels.get(ch)
                if channel is not None:
                    counts[channel.topic] = counts.get(channel.topic, 0) + n
        return counts

    def has_topic(self, topic: str) -> bool:
        return self.topic_counts().get(topic, 0) > 0

    def __len__(self) -> int:
        """Image messages the file holds: the range of frame indices. Images in chunks lost
        to damage keep their indices (when the chunk's message index survived) but are not
        yielded, so ``frames(range(len(rec)))`` reads everything that can be read."""
        images = self.channel_ids(self.topics.image)
        return sum(b.counts.get(c, 0) for b in self.layout.blocks for c in images)

    # ---- messages -------------------------------------------------------------------------
    def raw_messages(
        self,
        channels: set[int],
        blocks: Sequence[Block] | None = None,
        on_lost: Callable[[Block], None] | None = None,
    ) -> Iterator[tuple[int, int, memoryview]]:
        """(channel id, log time, CDR bytes) in log-time order, one chunk in memory at a time
        (more only where chunks overlap in time). A chunk that turns out corrupt when read
        (possible only for layouts taken on trust) is added to the damage report, and
        ``on_lost`` is called at the place in time its messages would have come."""
        order = self._order if blocks is None else blocks
        heap: list[tuple[int, int, int, memoryview]] = []
        lost_at: dict[int, Block] = {}
        serial, nxt = 0, 0
        with open(self.path, "rb") as f:
            while True:
                while nxt < len(order) and (not heap or order[nxt].start_ns <= heap[0][0]):
                    block = order[nxt]
                    nxt += 1
                    if not channels & block.counts.keys():
                        continue
                    data = None if block.lost else self._read_block(f, block)
                    if data is None:
                        lost_at[serial] = block
                        heapq.heappush(heap, (block.start_ns, serial, -1, memoryview(b"")))
                        serial += 1
                        continue
                    for msg in messages_of(data):
                        if msg.channel_id in channels:
                            heapq.heappush(heap, (msg.log_time, serial, msg.channel_id, msg.data))
                            serial += 1
                if not heap:
                    return
                log_time, at, channel, payload = heapq.heappop(heap)
                if channel >= 0:
                    yield channel, log_time, payload
                elif on_lost is not None:
                    on_lost(lost_at.pop(at))

    def _read_block(self, f: BinaryIO, block: Block) -> bytes | None:
        """The block's records, or None (and the block reported lost) if it is corrupt."""
        try:
            return block_bytes(f, block)
        except CHUNK_ERRORS as exc:
            block.lost = True
            self.damage.lost.append(
                LostBlock(
                    block.offset,
                    f"corrupt chunk found while reading ({exc})",
                    block.start_ns,
                    block.end_ns,
                    self._topic_counts([block]),
                )
            )
            return None

    def messages(self, topic: str) -> Iterator[tuple[int, Any]]:
        """(log time, deserialised message) of one topic; a record that does not parse is
        noted in the damage report and skipped."""
        ids = self.channel_ids(topic)
        types = {c.id: self._typename(c.id) for c in self.layout.channels.values() if c.id in ids}
        for index, (channel, log_time, payload) in enumerate(self.raw_messages(ids)):
            try:
                yield log_time, m.deserialize(payload, types[channel])
            except Exception as exc:  # untrusted bytes: any decoder failure is a bad record
                self._note(
                    f"{self.path}: {topic} record {index} (log time {log_time} ns) "
                    f"does not parse: {exc}"
                )

    def image_stamps(self) -> list[int]:
        """Header stamps of every image in the intact chunks (log time where a header is
        zero), read from the first bytes of each record: nothing is decoded."""
        out = []
        for _channel, log_time, payload in self.raw_messages(self.channel_ids(self.topics.image)):
            stamp = 0
            if len(payload) >= 12:  # CDR: encapsulation (4 bytes), then header.stamp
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

    def _typename(self, channel_id: int) -> str:
        schema = self.layout.schemas.get(self.layout.channels[channel_id].schema_id)
        return schema.name if schema else ""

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
        """Frames in log-time order (``indices``: only those image ordinals, counted over the
        intact chunks). A frame whose image does not decode or whose label does not parse is
        skipped and recorded in :attr:`skipped`; indices of the other frames do not move.

        ``Frame.labels`` is ``None`` when there is no label for the frame's stamp (flagged
        ``no-labels-for-stamp`` if the recording has labels at all): unknown, which is not
        the same as ``FrameLabels()``, a frame labelled as showing no door."""
        if indices is None:
            yield from self._frames(self._order, 0, None)
            return
        wanted = {int(i) for i in indices}
        if wanted and (min(wanted) < 0 or max(wanted) >= len(self)):
            raise DoorbenchError(
                f"{self.path}: frame index out of range: {min(wanted)}..{max(wanted)} "
                f"requested, the recording has frames 0..{len(self) - 1}"
            )
        for blocks, first in self._runs(wanted):
            yield from self._frames(blocks, first, wanted)

    def _runs(self, wanted: set[int]) -> list[tuple[list[Block], int]]:
        """Consecutive chunks to read for ``wanted`` images, each with its first image index.

        Needs the image chunks not to overlap in time (true of recordings written in time
        order); otherwise everything is read and filtered.
        """
        images = self.channel_ids(self.topics.image)
        counts = [sum(b.counts.get(c, 0) for c in images) for b in self._order]
        spans = [[b.spans[c] for c in images if c in b.spans] for b in self._order]
        bounds = [(min(s[0] for s in sp), max(s[1] for s in sp)) for sp in spans if sp]
        if any(a[1] > b[0] for a, b in zip(bounds, bounds[1:], strict=False)):
            return [(self._order, 0)]
        margin = int((self.tolerance_s + self.max_delay_s) * 1e9)
        first = np.concatenate([[0], np.cumsum(counts)]).astype(int)
        hit = {
            i
            for i, n in enumerate(counts)
            if n and any(first[i] <= w < first[i] + n for w in wanted)
        }
        take = sorted(
            j
            for j, b in enumerate(self._order)
            if any(
                b.end_ns >= self._order[i].start_ns - margin
                and b.start_ns <= self._order[i].end_ns + margin
                for i in hit
            )
        )
        runs: list[tuple[list[Block], int]] = []
        for k, j in enumerate(take):
            if k and take[k - 1] == j - 1:
                runs[-1][0].append(self._order[j])
            else:
                runs.append(([self._order[j]], int(first[j])))
        return runs

    def _frames(
        self, blocks: Sequence[Block], first: int, wanted: set[int] | None
    ) -> Iterator[Frame]:
        t = self.topics
        kinds: dict[int, str] = {}
        for name in ("image", "labels", *SIDE_STREAMS):
            for ch in self.channel_ids(getattr(t, name)):
                kinds[ch] = name

        def skip(p: PendingImage, stream: str, reason: str) -> None:
            topic = getattr(t, stream)
            where = f"{self.path}: {topic} record at log time {p.log_time} ns"
            text = reason if reason.startswith(str(self.path)) else f"{where}: {reason}"
            self.damage.skipped[p.index] = SkippedFrame(p.index, p.stamp_ns, topic, text)

        assembler = FrameAssembler(
            tolerance_ns=int(self.tolerance_s * 1e9),
            max_delay_ns=int(self.max_delay_s * 1e9),
            sides={k for k in SIDE_STREAMS if self.has_topic(getattr(t, k))},
            has_labels=self.external_labels is not None or self.has_topic(t.labels),
            external=self.external_labels,
            wanted=wanted,
            skip=skip,
        )
        index = first - 1
        images = self.channel_ids(t.image)

        def lost(block: Block) -> None:  # keep the indices of later frames where they were
            nonlocal index
            index += sum(block.counts.get(c, 0) for c in images)

        for channel, log_time, payload in self.raw_messages(set(kinds), blocks, lost):
            kind = kinds[channel]
            if kind == "image" and wanted is not None and index + 1 not in wanted:
                index += 1  # a neighbour read only for its side messages: not decoded
                yield from assembler.ready(log_time)
                continue
            decoded = self._decode(kind, channel, log_time, payload)
            if kind == "image":
                index += 1
                if isinstance(decoded, str):
                    skip(PendingImage(index, log_time, log_time, "", np.empty(0)), kind, decoded)
                else:
                    assembler.add_image(PendingImage(index, decoded[0], log_time, *decoded[1:]))
            elif kind == "labels":
                stamp, value = (log_time, decoded) if isinstance(decoded, str) else decoded
                assembler.add_labels(stamp, value)
            elif isinstance(decoded, str):
                self._note(decoded)
            else:
                assembler.add_side(kind, *decoded)
            yield from assembler.ready(log_time)
        yield from assembler.finish()

    def _note(self, text: str) -> None:
        if text not in self.damage.notes:
            self.damage.notes.append(text)

    def _decode(self, kind: str, channel: int, log_time: int, payload: memoryview) -> Any:
        """Typed content of one record, or a sentence saying why it is unusable."""
        typename = self._typename(channel)
        topic = self.layout.channels[channel].topic
        try:
            msg = m.deserialize(payload, typename)
            stamp = m.time_ns(msg.header.stamp) or log_time
            if kind == "image":
                return stamp, msg.format, np.asarray(msg.data, dtype=np.uint8)
            if kind == "labels":
                _, value = m.frame_labels(msg)
                return stamp, value
            if kind == "odom":
                return stamp, Odometry(stamp, m.pose2d(msg.pose.pose))
            if kind == "scan":
                s: Scan = m.scan(msg)
                return stamp, Scan(
                    stamp, s.angle_min, s.angle_increment, s.ranges, s.range_min, s.range_max
                )
            pose: Pose2D = m.pose2d(msg.pose)
            return stamp, pose
        except Exception as exc:  # untrusted bytes: any decoder failure is a bad record
            return f"{self.path}: {topic} record at log time {log_time} ns does not parse ({exc})"


def open_recording(
    path: str | Path,
    labels: str | Path | None = None,
    topics: Topics = DEFAULT_TOPICS,
    tolerance_s: float = 0.05,
    camera: OmniCamera | None = None,
    max_delay_s: float = 1.0,
    verify: bool = True,
    label_tolerance_s: float | None = None,
) -> Recording:
    """Scan ``path`` and return a :class:`Recording`.

    ``labels``: a JSON Lines file whose records override the in-file labels, each on the
    image nearest its stamp within ``label_tolerance_s`` (default half a frame period).
    ``tolerance_s``: how far in time a side message may be from its image.
    ``max_delay_s``: how late a message may be logged after its header stamp.
    ``verify``: check every chunk's CRC now (the damage report is then complete at once);
    ``False`` trusts a sound summary, for workers re-opening a file the parent verified.
    """
    path = Path(path)
    layout = scan(path, verify=verify)
    recording = Recording(
        path=path,
        layout=layout,
        topics=topics,
        tolerance_s=tolerance_s,
        max_delay_s=max_delay_s,
        camera_override=camera,
    )
    types = recording.topic_types()
    if topics.image not in types:
        have = ", ".join(f"{k} ({v})" for k, v in sorted(types.items())) or "none"
        raise DoorbenchError(
            f"{path}: no image topic {topics.image!r}; the recording has: {have}. "
            "Name the image topic of this recording (e.g. --image-topic)."
        )
    if types[topics.image] != IMAGE_TYPE:
        raise DoorbenchError(
            f"{path}: topic {topics.image} is {types[topics.image]}, expected {IMAGE_TYPE}"
        )
    if labels is not None:
        known = camera
        if known is None and "camera" in layout.metadata:
            try:
                known = recording.camera
            except DoorbenchError:  # a record that needs the camera says so itself
                known = None
        recording.match_external(read_label_file(labels, known), label_tolerance_s)
    return recording
