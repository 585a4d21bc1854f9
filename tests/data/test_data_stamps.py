"""Image stamps that cannot all be right are caught, never paired silently; a camera that does
not fit the images is refused; one frame of another size is skipped and named; records with
no CRC of their own (chunk headers, metadata) are checked against what they describe."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from data_recordings import labels_for, synthetic_image
from mcap.records import Chunk, Metadata
from mcap_regions import records

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.damage import stamp_counts
from doorbench.data.reader import open_recording
from doorbench.data.streams import STREAMS
from doorbench.data.writer import RecordingWriter
from doorbench.errors import DoorbenchError

T0, PERIOD = 1_000_000_000, 100_000_000
IMAGE_TYPE, LABELS_TYPE = STREAMS["image"].type, STREAMS["labels"].type


def _write(path: Path, stamps: list[int], repeat: int | None = None, size: int = 64) -> Path:
    """Image i logged at T0 + i * PERIOD with header stamp ``stamps[i]``; label i stamped
    with image i's true time. ``repeat``: that image's message is written twice."""
    with RecordingWriter(path, OmniCamera.fitted(size), {}, image_format="png") as w:
        for i, stamp in enumerate(stamps):
            t = T0 + i * PERIOD
            msg = m.compressed_image_msg(stamp, w.encode_image(synthetic_image(i)), "png")
            for _ in range(2 if i == repeat else 1):
                w.write_message(w.topics.image, IMAGE_TYPE, t, msg)
            w.write_message(w.topics.labels, LABELS_TYPE, t, m.labels_msg(t, labels_for(i)))
    return path


TRUE = [T0 + i * PERIOD for i in range(6)]


def _frames(path: Path, policy: str = "skip") -> tuple[list[int], dict[int, str], list]:
    rec = open_recording(path, on_stamp_conflict=policy)
    frames = list(rec.frames())
    for f in frames:  # every frame yielded carries its own labels, never a neighbour's
        assert f.labels == labels_for(f.index)
    return [f.index for f in frames], {s.index: s.reason for s in rec.skipped}, frames


def test_an_image_given_its_neighbours_stamp_is_never_scored_against_its_labels(
    tmp_path: Path,
) -> None:
    stamps = TRUE.copy()
    stamps[2] = stamps[3]  # image 2 carries image 3's stamp
    path = _write(tmp_path / "dup.mcap", stamps)
    kept, skipped, _ = _frames(path)
    assert kept == [0, 1, 4, 5] and set(skipped) == {2, 3}
    assert "duplicate stamp 1300000000 ns: frames 2 and 3" in skipped[3]
    rec = open_recording(path)
    list(rec.frames())
    assert stamp_counts(rec.damage.lines())["duplicate_stamps"] == 2
    # keep-first keeps image 2 (it has label 3's stamp, so it gets no label of its own)
    rec = open_recording(path, on_stamp_conflict="keep-first")
    frames = {f.index: f for f in rec.frames()}
    assert 3 not in frames and frames[2].labels == labels_for(3)
    with pytest.raises(DoorbenchError, match=r"dup.mcap: .* duplicate stamp 1300000000 ns"):
        list(open_recording(path, on_stamp_conflict="error").frames())


def test_an_exact_duplicate_message_is_counted_once(tmp_path: Path) -> None:
    path = _write(tmp_path / "twice.mcap", TRUE, repeat=2)
    rec = open_recording(path)
    assert len(rec) == 7  # the file holds 7 image messages
    frames = list(rec.frames())
    assert [f.stamp_ns for f in frames] == TRUE  # six images, each once
    assert [s.index for s in rec.skipped] == [3]
    assert "exact duplicate of frame 2" in rec.skipped[0].reason
    assert stamp_counts(rec.damage.lines()) == {
        "exact_duplicate_messages": 1,
        "duplicate_stamps": 0,
        "non_monotonic_stamps": 0,
    }


def test_swapped_header_stamps_do_not_swap_labels(tmp_path: Path) -> None:
    stamps = TRUE.copy()
    stamps[2], stamps[3] = stamps[3], stamps[2]
    path = _write(tmp_path / "swap.mcap", stamps)
    kept, skipped, _ = _frames(path)
    assert kept == [0, 1, 4, 5] and set(skipped) == {2, 3}
    assert "stamp goes back: frame 3 (stamp 1200000000 ns)" in skipped[3]
    rec = open_recording(path, on_stamp_conflict="keep-first")  # trusts the first: image 2
    assert [f.index for f in rec.frames()] == [0, 1, 2, 4, 5] and rec.skipped[0].index == 3
    with pytest.raises(DoorbenchError, match="stamp goes back"):
        _frames(path, "error")


def test_stamp_conflicts_are_found_the_same_in_partial_reads(tmp_path: Path) -> None:
    stamps = TRUE.copy()
    stamps[2] = stamps[3]
    rec = open_recording(_write(tmp_path / "dup.mcap", stamps))
    assert [f.index for f in rec.frames([3, 4])] == [4]
    assert set(s.index for s in rec.skipped) == {3}


def test_two_different_label_records_for_one_stamp_label_nothing(tmp_path: Path) -> None:
    path = tmp_path / "labels.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        for i, t in enumerate(TRUE):
            w.write_image(t, synthetic_image(i))
            w.write_message(w.topics.labels, LABELS_TYPE, t, m.labels_msg(t, labels_for(i)))
        w.write_message(w.topics.labels, LABELS_TYPE, TRUE[1], m.labels_msg(TRUE[1], labels_for(4)))
    rec = open_recording(path)
    assert [f.index for f in rec.frames()] == [0, 2, 3, 4, 5]
    assert "two different label records have stamp 1100000000 ns" in rec.skipped[0].reason


# ---- the camera against the images ----------------------------------------------------------
def test_a_camera_of_another_size_is_refused_naming_file_and_sizes(tmp_path: Path) -> None:
    path = _write(tmp_path / "rec.mcap", TRUE)
    with pytest.raises(DoorbenchError, match=r"rec.mcap: camera \(--camera\) is 96x96 but the "
                       r"images are 64x64 \(frames 0, 1, 2\)"):  # fmt: skip
        open_recording(path, camera=OmniCamera.fitted(96))


def test_a_usable_radius_that_does_not_fit_the_images_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path / "rec.mcap", TRUE)
    cam = OmniCamera.fitted(64)
    big = type(cam)(**{**cam.__dict__, "radius": 60.0})  # the corners are 45 px away
    with pytest.raises(DoorbenchError, match="usable radius 60 px .* does not fit the 64x64"):
        open_recording(path, camera=big)


def test_one_frame_of_another_size_is_skipped_and_named(tmp_path: Path) -> None:
    path = tmp_path / "size.mcap"
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        for i, t in enumerate(TRUE):
            w.write_image(t, synthetic_image(i, size=48 if i == 4 else 64))
    rec = open_recording(path)
    assert [f.index for f in rec.frames()] == [0, 1, 2, 3, 5]
    assert "the image is 48x48, the camera's 64x64" in rec.skipped[0].reason
    assert rec.skipped[0].index == 4 and rec.damage.damaged


# ---- records without a CRC of their own -----------------------------------------------------
def _record_offsets(path: Path, kind: type) -> list[tuple[int, int]]:
    """(offset, length) of every record of ``kind``, as the mcap library reads the file."""
    return [(pos, n) for pos, n, record in records(path) if isinstance(record, kind)]


def test_a_chunk_header_start_time_flip_is_caught_and_the_messages_times_used(
    tmp_path: Path,
) -> None:
    path = _write(tmp_path / "rec.mcap", TRUE)
    clean = [(f.index, f.stamp_ns) for f in open_recording(path).frames()]
    data = bytearray(path.read_bytes())
    offset, _ = _record_offsets(path, Chunk)[0]
    data[offset + 9 + 3] ^= 0x40  # message_start_time, third byte
    path.write_bytes(bytes(data))
    rec = open_recording(path)
    assert [(f.index, f.stamp_ns) for f in rec.frames()] == clean
    assert any(f"chunk at byte {offset}: its header says log time" in n for n in rec.damage.notes)


def test_a_flipped_camera_radius_in_the_metadata_is_caught(tmp_path: Path) -> None:
    path = _write(tmp_path / "rec.mcap", TRUE)
    data = bytearray(path.read_bytes())
    offset, length = _record_offsets(path, Metadata)[0]
    record = bytes(data[offset : offset + length])
    params = json.loads(open_recording(path).container.metadata["camera"]["params"])
    digit = f'"radius": {params["radius"]}'.encode()
    at = record.index(digit) + len(digit) - 1  # the radius' last digit: still a number
    data[offset + at] = ord("7") if record[at] != ord("7") else ord("3")
    path.write_bytes(bytes(data))
    with pytest.raises(DoorbenchError, match="'camera' metadata record cannot be trusted: the "
                       "data section fails its CRC"):  # fmt: skip
        _ = open_recording(path).camera
    cam = OmniCamera.fitted(64)
    frames = list(open_recording(path, camera=cam).frames())  # --camera: read all the same
    assert len(frames) == len(TRUE)
    assert np.array_equal(frames[0].image, synthetic_image(0))
