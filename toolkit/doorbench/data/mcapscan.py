"""Record-by-record MCAP scan that survives damage.

The mcap library trusts chunk contents unless asked and its time-ordered reader gives up
on a damaged file. Here the file is walked record by record (opcode, uint64 length), every
chunk is decompressed and its CRC (``uncompressed_crc``) checked, and what cannot be read
is recorded as lost — with per-topic counts from the message indexes that follow each
chunk, or from the summary's statistics, when they survived. The summary is used when its
own CRC holds; otherwise the scan alone decides.

Messages always come from the chunk's own records (under its CRC), never through a message
index: an index (no CRC) is only checked against them and its disagreement reported. Record
lengths have no CRC either, so a length that would jump over a chunk the summary lists is
taken as damaged and the scan resumes at that chunk.
"""

from __future__ import annotations

import io
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, ChunkIndex, Metadata, MetadataIndex, Schema, Statistics
from mcap.stream_reader import StreamReader

from doorbench.data.damage import Damage, LostBlock
from doorbench.data.mcaprecords import (
    CHUNK_ERRORS,
    CHUNK_HEAD,
    FOOTER_LEN,
    KNOWN_OPCODES,
    MAGIC,
    MESSAGE_HEAD,
    RECORD_HEAD,
    UNREADABLE,
    Block,
    chunk_header,
    chunk_records,
    inner_records,
    parse_channel,
    parse_schema,
)
from doorbench.errors import DoorbenchError

PLAIN_BLOCK_BYTES = 1 << 20  # un-chunked files are read in blocks of about this size
PEEK_LIMIT = 64 << 20  # at most this much of a cut chunk is decompressed to count its messages


@dataclass
class Layout:
    """What the scan found: metadata, schemas, channels, intact blocks, and the damage."""

    path: Path
    profile: str = ""
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    blocks: list[Block] = field(default_factory=list)
    statistics: Statistics | None = None
    damage: Damage = field(default_factory=lambda: Damage(path=""))


class _Scanner:
    """One pass over the file; fills a :class:`Layout`."""

    def __init__(self, path: Path, f: BinaryIO, size: int) -> None:
        self.path, self.f, self.size = path, f, size
        self.layout = Layout(path=path, damage=Damage(path=str(path)))
        self.chunk_index: list[ChunkIndex] = []
        self.metadata_index: list[MetadataIndex] = []
        self.index_counts: dict[int, dict[int, int]] = {}  # chunk offset -> channel -> count
        self.seen_counts: dict[int, dict[int, int]] = {}  # cut chunk -> messages seen in it
        self.data_end = size
        self.resume = 0  # where the scan goes on after a damaged record length
        self.last_chunk: int | None = None
        # the last chunk read: its offset -> channel -> (log time, offset) of each message
        self.entries: dict[int, dict[int, list[tuple[int, int]]]] = {}
        self.plain: Block | None = None
        self.data_crc: tuple[int, int] | None = None  # DataEnd offset and its data-section CRC

    # ---- summary ------------------------------------------------------------------------
    def read_summary(self) -> None:
        damage = self.layout.damage
        if self.size < 8 + FOOTER_LEN + 8:
            damage.summary = "missing"
            return
        self.f.seek(self.size - 8 - FOOTER_LEN)
        tail = self.f.read(FOOTER_LEN + 8)
        opcode, length = RECORD_HEAD.unpack_from(tail)
        if tail[-8:] != MAGIC or opcode != Opcode.FOOTER or length != 20:
            damage.summary = "missing"
            return
        summary_start, _offsets, crc = struct.unpack_from("<QQI", tail, 9)
        self.data_end = summary_start or self.size - 8 - FOOTER_LEN
        if summary_start == 0:
            damage.summary = "none"
            return
        self.f.seek(summary_start)
        raw = self.f.read(self.size - summary_start)
        if crc and zlib.crc32(raw[: len(raw) - 8 - 4]) != crc:
            damage.summary = "corrupt"
            self.data_end = self.size
            return
        try:
            records = list(StreamReader(io.BytesIO(raw), skip_magic=True).records)
        except UNREADABLE:
            damage.summary = "corrupt"
            self.data_end = self.size
            return
        for record in records:
            if isinstance(record, Schema):
                self.layout.schemas[record.id] = record
            elif isinstance(record, Channel):
                self.layout.channels[record.id] = record
            elif isinstance(record, ChunkIndex):
                self.chunk_index.append(record)
            elif isinstance(record, Statistics):
                self.layout.statistics = record
            elif isinstance(record, MetadataIndex):
                self.metadata_index.append(record)

    def from_summary(self) -> bool:
        """Take the layout from a sound summary without decompressing any chunk: chunk
        indexes give offsets and times, the message indexes after each chunk give counts.
        False (and nothing changed) when the summary lacks what this needs, or a message
        index (no CRC) disagrees with it: malformed, a time outside its chunk's, or counts
        that do not add up to the statistics; the full scan then reports why."""
        if self.layout.damage.summary != "present" or not self.chunk_index:
            return False
        if any(not c.message_index_offsets for c in self.chunk_index):
            return False
        blocks = []
        try:
            for c in sorted(self.chunk_index, key=lambda c: c.chunk_start_offset):
                block = Block(
                    c.chunk_start_offset,
                    c.chunk_length,
                    c.compression,
                    0,
                    c.message_start_time,
                    c.message_end_time,
                )
                self.f.seek(min(c.message_index_offsets.values()))
                for opcode, content in inner_records(self.f.read(c.message_index_length)):
                    if opcode == Opcode.MESSAGE_INDEX:
                        channel, n = struct.unpack_from("<HI", content)
                        if len(content) != 6 + n or n % 16 or channel in block.counts:
                            return False
                        times = struct.unpack_from(f"<{n // 8}Q", content, 6)[::2]
                        span = (min(times), max(times)) if times else None
                        if span is None:
                            continue
                        if span[0] < block.start_ns or span[1] > block.end_ns:
                            return False
                        block.counts[channel] = len(times)
                        block.spans[channel] = span
                blocks.append(block)
            stats = self.layout.statistics
            if stats is not None:
                totals: dict[int, int] = {}
                for b in blocks:
                    for ch, n in b.counts.items():
                        totals[ch] = totals.get(ch, 0) + n
                if totals != {ch: n for ch, n in stats.channel_message_counts.items() if n}:
                    return False
            for m in self.metadata_index:
                self.f.seek(m.offset + 9)
                record = Metadata.read(ReadDataStream(io.BytesIO(self.f.read(m.length - 9))))
                self.layout.metadata[record.name] = dict(record.metadata)
            self.f.seek(8)
            opcode, length = RECORD_HEAD.unpack(self.f.read(9))
            if opcode == Opcode.HEADER:
                self.record(opcode, 8, length)
        except UNREADABLE:
            self.layout.metadata.clear()
            return False
        self.layout.blocks = blocks
        return True

    # ---- data section -------------------------------------------------------------------
    def scan(self) -> None:
        pos = 8
        self.f.seek(pos)
        while pos < self.data_end:
            head = self.f.read(9)
            if len(head) < 9:
                self.lose_tail(pos, "file ends inside a record header")
                break
            opcode, length = RECORD_HEAD.unpack(head)
            if opcode not in KNOWN_OPCODES or pos + 9 + length > self.size:
                reason = (
                    "file ends inside a record (truncated)"
                    if opcode in KNOWN_OPCODES
                    else f"unreadable record (opcode 0x{opcode:02x})"
                )
                resume = self.resync(pos)
                self.lose_tail(pos, reason, head if opcode == Opcode.CHUNK else None, resume)
                if resume is None:
                    break
                pos = resume
                self.f.seek(pos)
                continue
            length = self.checked_length(opcode, pos, length)
            if length is None:  # a damaged length: resume where the summary says
                pos = self.resume
                self.f.seek(pos)
                continue
            if opcode == Opcode.DATA_END:
                content = self.f.read(length)
                if len(content) >= 4:
                    self.data_crc = (pos, struct.unpack_from("<I", content)[0])
                break
            if opcode == Opcode.FOOTER:
                break
            try:
                self.record(opcode, pos, length)
            except UNREADABLE as exc:
                name = Opcode(opcode).name.lower().replace("_", " ")
                self.layout.damage.notes.append(f"unreadable {name} record at byte {pos} ({exc})")
            pos += 9 + length
            self.f.seek(pos)
        self.close_plain()

    def checked_length(self, opcode: int, pos: int, length: int) -> int | None:
        """``length`` if the record at ``pos`` ends before the next chunk the summary lists
        (top-level records never overlap); a chunk's length is the summary's. None (and
        the damage noted, ``resume`` set) when the length field is damaged."""
        known = {c.chunk_start_offset: c.chunk_length for c in self.chunk_index}
        if opcode == Opcode.CHUNK and pos in known and known[pos] != 9 + length:
            self.layout.damage.notes.append(
                f"chunk at byte {pos}: its record length says {9 + length} bytes, the summary "
                f"{known[pos]} (damaged length; the summary's is used)"
            )
            return known[pos] - 9
        end = pos + 9 + length
        later = [o for o in known if pos < o < end]
        if self.layout.damage.summary == "present" and pos < self.data_end < end:
            later.append(self.data_end)
        if not later:
            return length
        self.resume = min(later)
        name = Opcode(opcode).name.lower().replace("_", " ")
        what = "the data section ends" if self.resume == self.data_end else "a chunk starts"
        self.layout.damage.notes.append(
            f"{name} record at byte {pos}: its length ({length} bytes) runs over byte "
            f"{self.resume}, where the summary says {what} (damaged length; bytes "
            f"{pos}-{self.resume} skipped)"
        )
        return None

    def resync(self, pos: int) -> int | None:
        """Next chunk the summary knows after ``pos`` (none without a summary)."""
        later = sorted(c.chunk_start_offset for c in self.chunk_index if c.chunk_start_offset > pos)
        return later[0] if later else None

    def lose_tail(
        self, pos: int, reason: str, head: bytes | None = None, resume: int | None = None
    ) -> None:
        start = end = None
        if head is not None:
            self.f.seek(pos + 9)
            fixed = self.f.read(CHUNK_HEAD.size)
            if len(fixed) == CHUNK_HEAD.size:
                start, end = CHUNK_HEAD.unpack(fixed)[:2]
                self.seen_counts[pos] = self.peek(pos, resume)
        where = f"bytes {pos}-{resume if resume is not None else self.size}"
        self.layout.damage.lost.append(LostBlock(pos, f"{reason}, {where}", start, end))

    def peek(self, pos: int, resume: int | None) -> dict[int, int]:
        """Messages visible in what is left of a cut chunk: its CRC cannot be checked, so
        nothing is recovered from it, but the count tells the user at least what was lost."""
        self.f.seek(pos + 9)
        content = self.f.read(min((resume or self.size) - pos - 9, PEEK_LIMIT))
        counts: dict[int, int] = {}
        try:
            head = chunk_header(content)
            data, compression = content[head.data_at :], head.compression
            if compression == "zstd":
                data = zstandard.ZstdDecompressor().decompressobj().decompress(data)
            elif compression == "lz4":
                data = lz4.frame.LZ4FrameDecompressor().decompress(data)
            view, at = memoryview(data), 0
            while at + 9 <= len(view):
                opcode, length = RECORD_HEAD.unpack_from(view, at)
                if at + 9 + length > len(view):
                    break
                if opcode == Opcode.MESSAGE:
                    channel = struct.unpack_from("<H", view, at + 9)[0]
                    counts[channel] = counts.get(channel, 0) + 1
                elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):  # names for the report
                    self.note(opcode, view[at + 9 : at + 9 + length], Block(pos, 0, None))
                at += 9 + length
        except (*CHUNK_ERRORS, *UNREADABLE):
            pass
        return counts

    def record(self, opcode: int, pos: int, length: int) -> None:
        if opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            self.plain_record(opcode, pos, length)
            return
        self.close_plain()
        if opcode == Opcode.HEADER:
            content = self.f.read(length)
            self.layout.profile = content[4 : 4 + struct.unpack_from("<I", content)[0]].decode(
                errors="replace"
            )
        elif opcode == Opcode.CHUNK:
            self.chunk(pos, length)
        elif opcode == Opcode.MESSAGE_INDEX and self.last_chunk is not None:
            self.message_index(self.last_chunk, self.f.read(length))
        elif opcode == Opcode.METADATA:
            record = Metadata.read(ReadDataStream(io.BytesIO(self.f.read(length))))
            self.layout.metadata[record.name] = dict(record.metadata)

    def message_index(self, chunk: int, content: bytes) -> None:
        """Count a chunk's messages per channel from its index (what a lost chunk held), and
        check the index against the chunk's own records when the chunk was read: each
        (log time, offset) must be a message of that channel at that log time."""
        channel, records_len = struct.unpack_from("<HI", content)
        whole = min(records_len, len(content) - 6) // 16 * 16
        pairs = sorted(struct.iter_unpack("<QQ", content[6 : 6 + whole]))
        self.index_counts.setdefault(chunk, {})[channel] = len(pairs)
        wrong = ""
        if len(content) != 6 + records_len or records_len % 16:
            wrong = f"says {records_len} bytes of entries in a record of {len(content)} bytes"
        elif chunk in self.entries:
            actual = sorted(self.entries[chunk].get(channel, []))
            bad = [p for p in pairs if p not in set(actual)]
            if bad and len(pairs) == len(actual):  # other counts: check_unprotected says
                wrong = (
                    f"lists a message at log time {bad[0][0]} ns, offset {bad[0][1]}, that "
                    "is not among the chunk's records"
                )
        if wrong:
            self.layout.damage.notes.append(
                f"chunk at byte {chunk}: its message index for channel {channel} {wrong} "
                "(damaged index; the chunk's own records are used)"
            )

    def plain_record(self, opcode: int, pos: int, length: int) -> None:
        content = memoryview(self.f.read(length))
        if self.plain is None:
            self.plain = Block(pos, 0, None)
        self.plain.length = pos + 9 + length - self.plain.offset
        self.note(opcode, content, self.plain)
        if self.plain.length >= PLAIN_BLOCK_BYTES:
            self.close_plain()

    def close_plain(self) -> None:
        if self.plain is not None and self.plain.counts:
            self.plain.start_ns = min(lo for lo, _ in self.plain.spans.values())
            self.plain.end_ns = max(hi for _, hi in self.plain.spans.values())
            self.layout.blocks.append(self.plain)
        self.plain = None

    def note(self, opcode: int, content: memoryview, block: Block) -> None:
        """Learn schemas, channels and message counts/spans from one record."""
        if opcode == Opcode.SCHEMA:
            schema = parse_schema(content)
            self.layout.schemas.setdefault(schema.id, schema)
        elif opcode == Opcode.CHANNEL:
            channel = parse_channel(content)
            self.layout.channels.setdefault(channel.id, channel)
        elif opcode == Opcode.MESSAGE:
            channel_id, _seq, log_time, _pub = MESSAGE_HEAD.unpack_from(content)
            block.counts[channel_id] = block.counts.get(channel_id, 0) + 1
            lo, hi = block.spans.get(channel_id, (log_time, log_time))
            block.spans[channel_id] = (min(lo, log_time), max(hi, log_time))

    def chunk(self, pos: int, length: int) -> None:
        self.last_chunk = pos
        self.entries = {}
        content = self.f.read(length)
        start, end = CHUNK_HEAD.unpack_from(content)[:2]
        try:
            head, data = chunk_records(content)
            block = Block(pos, 9 + length, head.compression, head.crc, start, end)
            entries: dict[int, list[tuple[int, int]]] = {}
            at = 0
            for opcode, inner in inner_records(data):
                self.note(opcode, inner, block)
                if opcode == Opcode.MESSAGE:
                    channel_id, _seq, log_time, _pub = MESSAGE_HEAD.unpack_from(inner)
                    entries.setdefault(channel_id, []).append((log_time, at))
                at += 9 + len(inner)
        except CHUNK_ERRORS as exc:
            self.layout.damage.lost.append(LostBlock(pos, f"corrupt chunk ({exc})", start, end))
            return
        if block.spans:  # the header has no CRC: the messages' own times (under it) win
            lo = min(a for a, _ in block.spans.values())
            hi = max(b for _, b in block.spans.values())
            if (lo, hi) != (start, end):
                self.layout.damage.notes.append(
                    f"chunk at byte {pos}: its header says log time {start}..{end} ns but its "
                    f"messages span {lo}..{hi} ns (damaged header; the messages' times are used)"
                )
            block.start_ns, block.end_ns = lo, hi
        self.layout.blocks.append(block)
        self.entries = {pos: entries}

    # ---- records no CRC of their own covers ---------------------------------------------
    def check_unprotected(self) -> None:
        """Metadata, chunk headers and message indexes carry no CRC. Chunk headers are
        checked against their messages (:meth:`chunk`), message indexes against the chunks
        here; the data-section CRC (when the writer computed one) then tells whether any
        other byte changed, and if nothing else explains it the metadata is in doubt."""
        damage = self.layout.damage
        for block in self.layout.blocks:
            index = self.index_counts.get(block.offset)
            if block.compression is not None and index is not None and index != block.counts:
                damage.notes.append(
                    f"chunk at byte {block.offset}: its message index lists {index} messages "
                    f"per channel, the chunk holds {block.counts} (the chunk's are used)"
                )
        if self.data_crc is None or not self.data_crc[1]:
            return
        end, expected = self.data_crc
        self.f.seek(0)
        crc = 0
        while self.f.tell() < end:
            crc = zlib.crc32(self.f.read(min(1 << 20, end - self.f.tell())), crc)
        if crc == expected or damage.lost or damage.notes:
            return
        damage.metadata_doubt = (
            "the data section fails its CRC (data end record at byte "
            f"{end}) though every chunk, chunk header and message index checks out, so a "
            "record no other check covers (metadata, header) is damaged"
        )
        damage.notes.append(f"{self.path}: {damage.metadata_doubt}")

    # ---- loss accounting ----------------------------------------------------------------
    def account(self) -> None:
        """Per-topic losses: summary statistics minus what was recovered when the summary is
        sound, else the message indexes that followed each lost chunk."""
        damage, layout = self.layout.damage, self.layout
        found = {b.offset for b in layout.blocks}
        by_offset = {c.chunk_start_offset: c for c in self.chunk_index}
        lost_offsets = {b.offset for b in damage.lost}
        for offset, index in sorted(by_offset.items()):
            if offset not in found and offset not in lost_offsets:
                damage.lost.append(
                    LostBlock(
                        offset,
                        "chunk listed in the summary not found",
                        index.message_start_time,
                        index.message_end_time,
                    )
                )
        damage.lost.sort(key=lambda b: b.offset)
        damage.lost = [
            LostBlock(
                b.offset,
                b.reason,
                b.start_ns if b.start_ns is not None else _index_time(by_offset, b.offset, 0),
                b.end_ns if b.end_ns is not None else _index_time(by_offset, b.offset, 1),
                self.topic_counts(self.index_counts.get(b.offset, self.seen_counts.get(b.offset))),
                complete=b.offset in self.index_counts,
            )
            for b in damage.lost
        ]
        if not damage.lost:
            return
        self.hold_places()
        recovered: dict[int, int] = {}
        for block in layout.blocks:
            for ch, n in block.counts.items() if not block.lost else ():
                recovered[ch] = recovered.get(ch, 0) + n
        stats = layout.statistics
        if stats is not None and damage.summary == "present":
            per_channel = {
                int(ch): n - recovered.get(int(ch), 0)
                for ch, n in stats.channel_message_counts.items()
            }
            damage.lost_messages = self.topic_counts(per_channel) or {}
            damage.counts_exact = True
        else:
            total: dict[str, int] = {}
            for lost in damage.lost:
                for topic, n in (lost.counts or {}).items():
                    total[topic] = total.get(topic, 0) + n
            damage.lost_messages = total
            damage.counts_exact = all(b.counts is not None and b.complete for b in damage.lost)

    def hold_places(self) -> None:
        """Keep a lost chunk's place in the layout when its message counts are known, so
        frame indices after it are the same as in a reading that trusts the summary."""
        for lost in self.layout.damage.lost:
            counts = self.index_counts.get(lost.offset)
            if counts and lost.start_ns is not None and lost.end_ns is not None:
                span = (lost.start_ns, lost.end_ns)
                self.layout.blocks.append(
                    Block(
                        lost.offset,
                        0,
                        "",
                        0,
                        *span,
                        dict(counts),
                        dict.fromkeys(counts, span),
                        lost=True,
                    )
                )

    def topic_counts(self, counts: dict[int, int] | None) -> dict[str, int] | None:
        if counts is None:
            return None
        out: dict[str, int] = {}
        for ch, n in counts.items():
            if n <= 0:
                continue
            channel = self.layout.channels.get(ch)
            topic = channel.topic if channel else f"<channel {ch}, definition lost>"
            out[topic] = out.get(topic, 0) + n
        return out


def _index_time(by_offset: dict[int, ChunkIndex], offset: int, which: int) -> int | None:
    index = by_offset.get(offset)
    if index is None:
        return None
    return index.message_end_time if which else index.message_start_time


def scan(path: str | Path, verify: bool = True) -> Layout:
    """Scan a recording; DoorbenchError for a missing, empty or non-MCAP file.

    ``verify=False`` trusts a sound summary (a worker re-opening a file already checked):
    no chunk is decompressed until it is read, and a chunk found corrupt then is lost then.
    """
    path = Path(path)
    try:
        f = open(path, "rb")  # noqa: SIM115 - closed below
    except OSError as exc:
        raise DoorbenchError(f"{path}: cannot open recording ({exc.strerror})") from exc
    with f:
        size = path.stat().st_size
        if size == 0:
            raise DoorbenchError(f"{path}: the file is empty (expected an MCAP recording)")
        if f.read(8) != MAGIC:
            raise DoorbenchError(
                f"{path}: not an MCAP file (the first bytes are not the MCAP magic '\\x89MCAP0')"
            )
        scanner = _Scanner(path, f, size)
        scanner.read_summary()
        if verify or not scanner.from_summary():
            scanner.scan()
            scanner.check_unprotected()
            scanner.account()
    return scanner.layout
