"""A single MCAP file, read by doorbench's damage-surviving scan (:mod:`..mcapscan`).

``open`` scans the file once (every chunk's CRC checked, damage recorded) and keeps only the
layout: metadata, channels and one small entry per chunk. ``read`` then decompresses chunks
one at a time in log-time order, so memory stays flat however long the recording, and
``runs`` picks only the chunks that hold wanted frames (plus neighbours within the pairing
window). ``verify=False`` takes the layout from the summary's chunk and message indexes
without decompressing anything, for a worker re-opening a file its parent verified.
"""

from __future__ import annotations

import heapq
from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from doorbench.data import messages as m
from doorbench.data.containers.base import Lost
from doorbench.data.damage import Damage, LostBlock
from doorbench.data.mcaprecords import CHUNK_ERRORS, Block, block_bytes, messages_of
from doorbench.data.mcapscan import Layout, scan


@dataclass
class McapContainer:
    """An opened MCAP file. Cheap to pickle: it holds the layout, not the data."""

    path: Path
    layout: Layout
    kind: str = field(init=False)
    _order: list[Block] = field(default_factory=list, repr=False)
    _types: dict[str, str] = field(default_factory=dict, repr=False)
    _older: dict[str, str] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._order = sorted(self.layout.blocks, key=lambda b: (b.start_ns, b.offset))
        chunks = sum(b.compression is not None for b in self.layout.blocks)
        self.kind = f"MCAP file ({chunks} chunks)"
        self._types = self.topic_types()
        # topics of doorbench's own types written by an older definition: decoded by it
        for c in self.layout.channels.values():
            schema = self.layout.schemas.get(c.schema_id)
            if schema is None or schema.encoding != "ros2msg":
                continue
            if schema.name.startswith(m.CUSTOM_PACKAGES) and schema.name in m.typestore().types:
                text = schema.data.decode(errors="replace")
                if text != m.schema_text(schema.name):
                    self._older[c.topic] = text

    @classmethod
    def open(cls, path: Path, verify: bool = True) -> McapContainer:
        return cls(path, scan(path, verify=verify))

    @property
    def damage(self) -> Damage:
        return self.layout.damage

    @property
    def metadata(self) -> dict[str, dict[str, str]]:
        return self.layout.metadata

    def channel_ids(self, topic: str) -> set[int]:
        return {c.id for c in self.layout.channels.values() if c.topic == topic}

    def topic_types(self) -> dict[str, str]:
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

    def image_count(self, topic: str) -> int:
        """Images in every block: those in chunks lost to damage keep their indices when the
        chunk's message index survived."""
        images = self.channel_ids(topic)
        return sum(b.counts.get(c, 0) for b in self.layout.blocks for c in images)

    def decode(self, topic: str, payload: Any) -> Any:
        typename = self._types[topic]
        if topic in self._older:
            return m.recorded_typestore(self._older[topic], typename).deserialize_cdr(
                payload, typename
            )
        return m.deserialize(payload, typename)

    def read(
        self, topics: Collection[str], window: Any = None, on_lost: Lost | None = None
    ) -> Iterator[tuple[str, int, Any]]:
        """One chunk in memory at a time (more only where chunks overlap in time). A chunk
        that turns out corrupt when read (possible only for layouts taken on trust) is added
        to the damage report, and ``on_lost`` is called where its messages would have come."""
        topic_of = {c.id: c.topic for c in self.layout.channels.values() if c.topic in topics}
        channels = set(topic_of)
        order: Sequence[Block] = self._order if window is None else window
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
                    yield topic_of[channel], log_time, payload
                elif on_lost is not None:
                    on_lost(self._topic_counts([lost_at.pop(at)]))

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

    def runs(self, image_topic: str, wanted: set[int], margin_ns: int) -> list[tuple[Any, int]]:
        """Consecutive chunks to read for ``wanted`` images, each with its first image index.

        Needs the image chunks not to overlap in time (true of recordings written in time
        order); otherwise everything is read and filtered.
        """
        images = self.channel_ids(image_topic)
        counts = [sum(b.counts.get(c, 0) for c in images) for b in self._order]
        spans = [[b.spans[c] for c in images if c in b.spans] for b in self._order]
        bounds = [(min(s[0] for s in sp), max(s[1] for s in sp)) for sp in spans if sp]
        if any(a[1] > b[0] for a, b in zip(bounds, bounds[1:], strict=False)):
            return [(self._order, 0)]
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
                b.end_ns >= self._order[i].start_ns - margin_ns
                and b.start_ns <= self._order[i].end_ns + margin_ns
                for i in hit
            )
        )
        runs: list[tuple[list[Block], int]] = []
        for k, j in enumerate(take):
            if k and take[k - 1] == j - 1:
                runs[-1][0].append(self._order[j])
            else:
                runs.append(([self._order[j]], int(first[j])))
        return list(runs)
