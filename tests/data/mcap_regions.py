"""Where each record of a small MCAP file lies: the regions the fuzz tests flip bytes in."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mcap.opcode import Opcode
from mcap.records import Chunk, DataEnd, Footer, Header, McapRecord
from mcap.stream_reader import StreamReader


@dataclass(frozen=True)
class Region:
    kind: str  # chunk-header | chunk-data | metadata | message-index | summary | header | ...
    start: int
    end: int


def records(path: Path) -> list[tuple[int, int, McapRecord]]:
    """(offset, length, record) of every top-level record, as the mcap library reads it; the
    offsets come from the framing (opcode, uint64 length), checked against the library's
    record for each."""
    data = path.read_bytes()
    with open(path, "rb") as f:
        parsed = list(StreamReader(f, emit_chunks=True).records)
    out, pos = [], 8
    for record in parsed:
        length = 9 + int.from_bytes(data[pos + 1 : pos + 9], "little")
        assert Opcode(data[pos]).name.replace("_", "").lower() == type(record).__name__.lower()
        out.append((pos, length, record))
        pos += length
    assert pos + 8 == len(data)  # the closing magic
    return out


def regions(path: Path) -> list[Region]:
    """Every byte range worth damaging, by kind; a chunk is split into its header (the fixed
    fields and compression name, no CRC) and its compressed records (under the CRC)."""
    out: list[Region] = []
    summary = False
    for pos, length, record in records(path):
        if isinstance(record, DataEnd):
            summary = True
        if isinstance(record, Chunk):
            head = 9 + 8 * 3 + 4 + 4 + len(record.compression) + 8
            out.append(Region("chunk-header", pos, pos + head))
            out.append(Region("chunk-data", pos + head, pos + length))
        elif isinstance(record, Footer | Header):
            out.append(Region(type(record).__name__.lower(), pos, pos + length))
        else:
            kind = "summary" if summary and not isinstance(record, DataEnd) else (
                Opcode(path.read_bytes()[pos]).name.lower().replace("_", "-"))  # fmt: skip
            out.append(Region(kind, pos, pos + length))
    return out
