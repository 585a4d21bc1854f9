"""MCAP records at the byte level: framing, chunk decompression and CRC, message headers.

Just enough of the MCAP format (https://mcap.dev/spec) to walk a possibly damaged file
without trusting it: the mcap library's own parsers are used for the record bodies.
"""

from __future__ import annotations

import io
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import BinaryIO

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Schema

MAGIC = b"\x89MCAP0\r\n"
RECORD_HEAD = struct.Struct("<BQ")  # opcode, content length
CHUNK_HEAD = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
FOOTER_LEN = 9 + 20
KNOWN_OPCODES = {int(op) for op in Opcode}
# what parsing a damaged record that has no CRC of its own can raise
UNREADABLE = (ValueError, UnicodeDecodeError, struct.error, McapError)
# what reading a corrupt chunk can raise (decompressors included)
CHUNK_ERRORS = (OSError, ValueError, struct.error, zstandard.ZstdError, RuntimeError)


@dataclass(frozen=True)
class RawMessage:
    channel_id: int
    log_time: int
    data: memoryview


@dataclass
class Block:
    """An intact run of schema/channel/message records: a chunk, or un-chunked records."""

    offset: int  # file offset of the chunk record (or of the first plain record)
    length: int  # bytes of the whole record (or of the run)
    compression: str | None  # None for plain (un-chunked) records
    crc: int = 0
    start_ns: int = 0
    end_ns: int = 0
    counts: dict[int, int] = field(default_factory=dict)  # channel id -> messages
    spans: dict[int, tuple[int, int]] = field(default_factory=dict)  # channel -> (min, max) time
    lost: bool = False  # found corrupt only when read (layouts taken on trust from the summary)


def decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        return bytes(lz4.frame.decompress(data))
    raise ValueError(f"unsupported chunk compression {compression!r}")


def inner_records(buf: bytes | memoryview) -> Iterator[tuple[int, memoryview]]:
    """(opcode, content) of each record in a chunk's records (or a plain run); ValueError
    when a length runs past the end."""
    view = memoryview(buf)
    pos, end = 0, len(view)
    while pos < end:
        if pos + 9 > end:
            raise ValueError("record header cut short")
        opcode, length = RECORD_HEAD.unpack_from(view, pos)
        if pos + 9 + length > end:
            raise ValueError(f"record of {length} bytes runs past the end")
        yield opcode, view[pos + 9 : pos + 9 + length]
        pos += 9 + length


def parse_schema(content: memoryview) -> Schema:
    return Schema.read(ReadDataStream(io.BytesIO(content)))


def parse_channel(content: memoryview) -> Channel:
    return Channel.read(ReadDataStream(io.BytesIO(content)))


def messages_of(buf: bytes | memoryview) -> Iterator[RawMessage]:
    for opcode, content in inner_records(buf):
        if opcode == Opcode.MESSAGE:
            channel, _seq, log_time, _pub = MESSAGE_HEAD.unpack_from(content)
            yield RawMessage(channel, log_time, content[MESSAGE_HEAD.size :])


@dataclass(frozen=True)
class ChunkHeader:
    """The fixed fields of a chunk record's body, and where its compressed records start."""

    start_ns: int
    end_ns: int
    size: int  # uncompressed
    crc: int  # of the uncompressed records; 0 = not computed by the writer
    compression: str
    data_at: int


def chunk_header(content: bytes | memoryview) -> ChunkHeader:
    """Parse a chunk record's body; ValueError (or struct.error) when it is too short."""
    start, end, size, crc = CHUNK_HEAD.unpack_from(content)
    clen = struct.unpack_from("<I", content, CHUNK_HEAD.size)[0]
    name = bytes(content[CHUNK_HEAD.size + 4 : CHUNK_HEAD.size + 4 + clen]).decode()
    return ChunkHeader(start, end, size, crc, name, CHUNK_HEAD.size + 4 + clen + 8)


def chunk_records(content: bytes | memoryview) -> tuple[ChunkHeader, bytes]:
    """A chunk's header and its records, decompressed and checked against the CRC; one of
    CHUNK_ERRORS when anything is wrong."""
    head = chunk_header(content)
    data = decompress(head.compression, bytes(content[head.data_at :]), head.size)
    if head.crc and zlib.crc32(data) != head.crc:
        raise ValueError("CRC mismatch")
    return head, data


def block_bytes(f: BinaryIO, block: Block) -> bytes:
    """The records of an intact block, decompressed; one of CHUNK_ERRORS if it is no longer
    intact."""
    f.seek(block.offset)
    raw = f.read(block.length)
    if block.compression is None:
        return raw
    return chunk_records(memoryview(raw)[9:])[1]
