"""Damaged recordings: every intact chunk is read, and the loss is reported exactly.

Truth comes from the intact file, read with the mcap library's own summary (chunk offsets
and time ranges), and from the messages the test wrote.
"""

from __future__ import annotations

import argparse
import random
import struct
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from data_recordings import Written, write_recording
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, MessageIndex
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap_regions import records

from doorbench.commands import inspect as inspect_command
from doorbench.data.reader import open_recording
from doorbench.errors import DoorbenchError


def chunk_indexes(path: Path) -> list:
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    return sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)


IMAGE_TIMES: dict[tuple[Path, int], set[int]] = {}  # (file, chunk offset) -> image log times


def chunk_contents(path: Path) -> dict[int, Counter[str]]:
    """Chunk offset -> messages per topic in it, by the mcap library's own stream reader
    (also fills IMAGE_TIMES)."""
    topics: dict[int, str] = {}
    out: dict[int, Counter[str]] = {}
    offsets = iter(c.chunk_start_offset for c in chunk_indexes(path))
    with open(path, "rb") as f:
        for record in StreamReader(f, emit_chunks=True).records:
            if isinstance(record, Chunk):
                counts: Counter[str] = Counter()
                images: set[int] = set()
                for inner in breakup_chunk(record):
                    if isinstance(inner, Channel):
                        topics[inner.id] = inner.topic
                    elif isinstance(inner, Message):
                        counts[topics[inner.channel_id]] += 1
                        if topics[inner.channel_id] == "/omni/image/compressed":
                            images.add(inner.log_time)
                offset = next(offsets)
                out[offset] = counts
                IMAGE_TIMES[(path, offset)] = images
    return out


def recovered(path: Path) -> Counter[str]:
    return Counter({t: n for t, n in open_recording(path).topic_counts().items() if n})


def inspect_status(path: Path) -> int:
    parser = argparse.ArgumentParser()
    inspect_command.add_arguments(parser)
    return inspect_command.run(parser.parse_args([str(path), "--no-decode"]))


@pytest.fixture
def written(tmp_path: Path) -> Written:
    w = write_recording(tmp_path / "rec.mcap", 60, chunk_size=8192)
    assert len(chunk_indexes(w.path)) >= 8
    return w


def test_cut_at_half(written: Written, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = written.path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    chunks = chunk_indexes(written.path)
    whole = [c for c in chunks if c.chunk_start_offset + c.chunk_length <= len(data) // 2]
    contents = chunk_contents(written.path)
    truth = sum((contents[c.chunk_start_offset] for c in whole), Counter())
    rec = open_recording(cut)
    assert recovered(cut) == truth
    assert len(list(rec.frames())) == truth["/omni/image/compressed"]
    damage = rec.damage
    assert damage.damaged and damage.summary == "missing"
    assert len(damage.lost) == 1  # the chunk the cut went through (its header survives)
    partial = next(c for c in chunks if c not in whole)
    assert damage.lost_ranges() == [(partial.message_start_time, partial.message_end_time)]
    # what is left of the cut chunk is counted (never recovered: its CRC cannot be checked)
    seen = Counter(damage.lost[0].counts or {})
    assert not damage.lost[0].complete and not damage.counts_exact
    assert seen <= contents[partial.chunk_start_offset]
    assert inspect_status(cut) == 1
    assert "no summary section" in capsys.readouterr().out


def test_no_summary_recovers_everything(written: Written, tmp_path: Path) -> None:
    """A writer that never finished: the file stops where the data section ends."""
    data = written.path.read_bytes()
    chunks = chunk_indexes(written.path)
    with open(written.path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
    assert summary is not None
    end = chunks[-1].chunk_start_offset + chunks[-1].chunk_length + chunks[-1].message_index_length
    unfinished = tmp_path / "unfinished.mcap"
    unfinished.write_bytes(data[:end])
    assert recovered(unfinished) == Counter(written.counts)
    rec = open_recording(unfinished)
    assert len(list(rec.frames())) == 60
    assert rec.damage.summary == "missing" and rec.damage.lost == []
    assert rec.camera == open_recording(written.path).camera  # metadata precedes the chunks
    assert inspect_status(unfinished) == 1


@pytest.mark.parametrize("keep_summary", [True, False])
def test_flipped_byte_loses_one_chunk(written: Written, tmp_path: Path, keep_summary: bool) -> None:
    data = bytearray(written.path.read_bytes())
    chunks = chunk_indexes(written.path)
    victim = chunks[len(chunks) // 2]
    # the middle of the chunk's compressed records (past the 9-byte record head and chunk header)
    at = victim.chunk_start_offset + victim.chunk_length // 2
    data[at] ^= 0x40
    if not keep_summary:
        end = (
            chunks[-1].chunk_start_offset
            + chunks[-1].chunk_length
            + chunks[-1].message_index_length
        )
        data = data[:end]
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    lost = chunk_contents(written.path)[victim.chunk_start_offset]
    assert sum(lost.values()) > 0
    rec = open_recording(bad)
    assert recovered(bad) == Counter(written.counts) - lost
    assert [b.offset for b in rec.damage.lost] == [victim.chunk_start_offset]
    assert rec.damage.lost_messages == dict(lost)
    assert rec.damage.counts_exact
    assert rec.damage.lost_ranges() == [(victim.message_start_time, victim.message_end_time)]
    frames = list(rec.frames())
    assert len(frames) == 60 - lost["/omni/image/compressed"]
    images_in_victim = IMAGE_TIMES[(written.path, victim.chunk_start_offset)]
    assert len(images_in_victim) == lost["/omni/image/compressed"]
    assert {f.stamp_ns for f in frames}.isdisjoint(images_in_victim)
    # frames after the lost chunk keep the indices they have in the intact file
    index_of = {f.stamp_ns: f.index for f in written.frames}
    assert all(f.index == index_of[f.stamp_ns] for f in frames)
    assert len(rec) == 60  # the index range, lost images included
    assert len(list(rec.frames(range(len(rec))))) == len(frames)
    assert inspect_status(bad) == 1


def test_intact_file_is_not_damaged(written: Written) -> None:
    rec = open_recording(written.path)
    assert not rec.damage.damaged and rec.damage.summary == "present"
    assert inspect_status(written.path) == 0


def test_random_damage_is_reported_or_harmless(tmp_path: Path) -> None:
    """Flipped bits, cuts and overwritten bytes anywhere: opening either fails with one
    DoorbenchError, or reads frames that are exactly the originals, with any loss reported."""
    written = write_recording(tmp_path / "rec.mcap", 30, chunk_size=8192)
    data = written.path.read_bytes()
    original = {f.stamp_ns: f for f in open_recording(written.path).frames()}
    rng = random.Random(3)
    bad = tmp_path / "bad.mcap"
    outcomes: Counter[str] = Counter()
    for case in range(90):
        damaged = bytearray(data)
        pos = rng.randrange(len(damaged))
        if case % 3 == 0:
            damaged[pos] ^= 1 << rng.randrange(8)
        elif case % 3 == 1:
            damaged = damaged[:pos]
        else:
            damaged[pos : pos + 8] = bytes(rng.randrange(256) for _ in range(8))
        bad.write_bytes(bytes(damaged))
        try:
            rec = open_recording(bad, verify=case % 2 == 0)  # half trust the summary
            frames = list(rec.frames())
        except DoorbenchError:
            outcomes["refused"] += 1
            continue
        for f in frames:  # whatever survives is exactly what was written; the rest is flagged
            want = original[f.stamp_ns]
            np.testing.assert_array_equal(f.image, want.image)
            assert f.labels == want.labels or (
                f.labels is None and "no-labels-for-stamp" in f.flags
            )
            assert f.odom == want.odom or (f.odom is None and "no-odom-within-tolerance" in f.flags)
        if len(frames) < len(original):
            assert rec.damage.damaged, f"case {case}: frames lost without a report"
        outcomes["damaged" if rec.damage.damaged else "harmless"] += 1
    assert outcomes["damaged"] > 30  # most damage is detected, not just tolerated


def test_trusting_the_summary_finds_the_damage_when_reading(
    written: Written, tmp_path: Path
) -> None:
    """A worker re-opening with verify=False decompresses nothing at open; the corrupt chunk
    is found and reported when read, and the frames are those of a verified reading."""
    data = bytearray(written.path.read_bytes())
    victim = chunk_indexes(written.path)[3]
    data[victim.chunk_start_offset + victim.chunk_length // 2] ^= 0x01
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(data))
    verified = open_recording(bad)
    trusted = open_recording(bad, verify=False)
    assert not trusted.damage.damaged  # nothing read yet
    assert len(trusted) == len(verified) == 60
    want = [(f.index, f.stamp_ns) for f in verified.frames()]
    assert [(f.index, f.stamp_ns) for f in trusted.frames()] == want
    assert [b.offset for b in trusted.damage.lost] == [victim.chunk_start_offset]
    assert trusted.damage.lost[0].counts == verified.damage.lost[0].counts
    subset = [i for i, _ in want[::5]]
    again = open_recording(bad, verify=False)
    assert [f.index for f in again.frames(subset)] == subset
    assert trusted.camera == verified.camera and trusted.description == verified.description


def test_cut_chunk_messages_are_counted_not_recovered(tmp_path: Path) -> None:
    """A cut 1 MiB chunk: the zstd blocks that survived are decompressed only to count the
    messages lost with it (a lower bound, said so); none of them is yielded."""
    written = write_recording(tmp_path / "big.mcap", 60, chunk_size=1 << 20, noise=True, size=96)
    (first, *_rest) = chunk_indexes(written.path)
    contents = chunk_contents(written.path)[first.chunk_start_offset]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(
        written.path.read_bytes()[: first.chunk_start_offset + first.chunk_length * 3 // 4]
    )
    rec = open_recording(cut)
    (lost,) = rec.damage.lost
    seen = Counter(lost.counts or {})
    assert sum(seen.values()) > 0 and seen <= contents and not lost.complete
    assert len(rec) == 0 and list(rec.frames()) == []
    assert any("at least" in line for line in rec.damage.lines())


def test_corrupt_summary_is_ignored_and_reported(written: Written, tmp_path: Path) -> None:
    data = bytearray(written.path.read_bytes())
    # the footer (MCAP spec): summary_start u64, summary_offset_start u64, crc u32, then magic
    (summary_start,) = struct.unpack_from("<Q", data, len(data) - 8 - 20)
    assert summary_start > 0
    data[summary_start + 20] ^= 0xFF  # inside the summary's first record
    bad = tmp_path / "summary.mcap"
    bad.write_bytes(bytes(data))
    rec = open_recording(bad)
    assert rec.damage.summary == "corrupt" and rec.damage.damaged and rec.damage.lost == []
    assert recovered(bad) == Counter(written.counts)  # every chunk is still read
    assert open_recording(bad, verify=False).damage.summary == "corrupt"  # never trusted


def _damaged_index(path: Path, field: str) -> bytes:
    """``path`` with one message index damaged on purpose: its first entry's offset off the
    record boundary, its log time one nanosecond later, or its record length running into
    the next chunk (the record is the last index before that chunk)."""
    data = bytearray(path.read_bytes())
    layout = records(path)
    (pos, length, record), (after, _, _) = next(
        (a, b)
        for a, b in zip(layout, layout[1:], strict=False)
        if isinstance(a[2], MessageIndex) and isinstance(b[2], Chunk) and a[2].records
    )
    entry = pos + 9 + 2 + 4  # the first (log time, offset) pair
    if field == "offset":
        struct.pack_into("<Q", data, entry + 8, record.records[0][1] + 1)
    elif field == "log_time":
        struct.pack_into("<Q", data, entry, record.records[0][0] + 1)
    else:  # the record's length, now ending 20 bytes into the next chunk
        struct.pack_into("<Q", data, pos + 1, after + 20 - pos - 9)
    assert bytes(data) != path.read_bytes() and length == after - pos
    return bytes(data)


@pytest.mark.parametrize("field", ["offset", "log_time", "length"])
@pytest.mark.parametrize("verify", [True, False])
def test_damaged_message_index_pairs_no_wrong_message(
    tmp_path: Path, field: str, verify: bool
) -> None:
    """Messages come from the chunk's own records (under its CRC), never through the index:
    an index entry that points off a record, names another log time, or a record length
    that runs over the next chunk changes no frame, and the full scan says what is wrong."""
    clean = write_recording(tmp_path / "clean.mcap", 12, chunk_size=4096)
    bad = tmp_path / f"{field}.mcap"
    bad.write_bytes(_damaged_index(clean.path, field))
    rec = open_recording(bad, verify=verify)
    frames, want = list(rec.frames()), list(open_recording(clean.path).frames())
    assert [(f.index, f.stamp_ns) for f in frames] == [(f.index, f.stamp_ns) for f in want]
    assert [f.stamp_ns for f in want] == [f.stamp_ns for f in clean.frames]
    for got, frame in zip(frames, want, strict=True):
        assert np.array_equal(got.image, frame.image) and got.labels == frame.labels
        assert got.odom == frame.odom and got.flags == frame.flags
    if verify:
        notes = " ".join(rec.damage.notes)
        assert not rec.damage.lost and not rec.damage.metadata_doubt
        if field == "length":
            assert "message index record at byte" in notes and "damaged length" in notes
        else:
            assert "its message index for channel" in notes and "damaged index" in notes


@pytest.mark.parametrize("delta", [40, -40])
def test_damaged_chunk_length_takes_the_summarys(tmp_path: Path, delta: int) -> None:
    """A chunk's record length (no CRC) off by ``delta``: the summary's length is used, the
    chunk's CRC then holds, every frame is read and the damaged length is reported."""
    clean = write_recording(tmp_path / "clean.mcap", 12, chunk_size=4096)
    pos, length, _ = [r for r in records(clean.path) if isinstance(r[2], Chunk)][2]
    data = bytearray(clean.path.read_bytes())
    struct.pack_into("<Q", data, pos + 1, length - 9 + delta)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    rec = open_recording(bad)
    want = [(f.index, f.stamp_ns) for f in open_recording(clean.path).frames()]
    assert [(f.index, f.stamp_ns) for f in rec.frames()] == want and len(want) == 12
    assert not rec.damage.lost
    assert rec.damage.notes == [
        f"chunk at byte {pos}: its record length says {length + delta} bytes, the summary "
        f"{length} (damaged length; the summary's is used)"
    ]
