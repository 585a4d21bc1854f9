"""External labels meet images by nearest stamp, within a tolerance (default half a frame
period); what cannot be matched is counted, and what cannot be told apart is an error."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from data_recordings import PERIOD_NS, labels_for, write_recording

from doorbench.data.jsonl import labels_to_json, write_labels
from doorbench.data.pairing import default_label_tolerance_ns, match_labels
from doorbench.data.reader import open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.errors import DoorbenchError

T0 = 1_000_000_000  # data_recordings' first image stamp; images every PERIOD_NS (0.1 s)


def _where(stamp: int) -> str:
    return f"f.jsonl:{stamp}"


def test_each_label_goes_to_the_nearest_image_within_the_tolerance() -> None:
    images = [0, 100, 200, 300]
    m = match_labels([-40, 130, 170, 299, 460], images, 50, _where)
    assert m.by_image == {0: -40, 100: 130, 200: 170, 300: 299}
    assert m.unmatched == (460,) and m.records == 5 and m.nearer_of_two == ()
    wide = match_labels([130], images, 80, _where)  # within 80 of 100 and of 200: the nearer
    assert wide.by_image == {100: 130} and wide.nearer_of_two == (130,)


def test_default_tolerance_is_half_the_median_frame_period() -> None:
    assert default_label_tolerance_ns([0, 100, 200, 400, 500]) == 50
    assert default_label_tolerance_ns([7]) == 0  # one image: exact stamps only


def test_what_cannot_be_told_apart_is_an_error_naming_both_records() -> None:
    with pytest.raises(DoorbenchError, match=r"f\.jsonl:110: stamp_ns 110 and f\.jsonl:90"):
        match_labels([90, 110], [0, 100, 200], 50, _where)
    with pytest.raises(DoorbenchError, match=r"f\.jsonl:150: stamp_ns 150 is as near"):
        match_labels([150], [100, 200], 60, _where)
    with pytest.raises(
        DoorbenchError, match=r"none of 2 records is within 5e-08 s of an image stamp; "
        r"the recording's images span 0\.\.200 ns",
    ):  # fmt: skip
        match_labels([260, 1000], [0, 100, 200], 50, _where)


def _jsonl(path: Path, records: list[tuple[int, int]]) -> Path:
    """(stamp, labels_for index) records, one per line."""
    path.write_text(
        "".join(json.dumps(labels_to_json(s, labels_for(i))) + "\n" for s, i in records)
    )
    return path


def test_offset_stamps_label_their_own_images(tmp_path: Path) -> None:
    """Labels 30 ms late (under half the 100 ms period) and one far from any image: each
    frame gets its own label, the stray record is counted with its line, and the recording's
    in-file labels are said to be overridden."""
    written = write_recording(tmp_path / "r.mcap", 5)
    late = [(T0 + i * PERIOD_NS + 30_000_000, 4 - i) for i in range(5)]
    path = _jsonl(tmp_path / "l.jsonl", [*late, (T0 + 20 * PERIOD_NS, 0)])
    rec = open_recording(written.path, labels=path)
    frames = list(rec.frames())
    assert [f.labels for f in frames] == [labels_for(4 - i) for i in range(5)]
    assert rec.label_match is not None and rec.label_match.unmatched == (T0 + 20 * PERIOD_NS,)
    assert rec.label_match.tolerance_ns == PERIOD_NS // 2
    notes = " | ".join(rec.label_notes)
    assert f"{path} overrides the recording's 5 in-file label records" in notes
    assert "1 of 6 records are within 0.05 s of no image stamp" in notes and "l.jsonl:6" in notes
    # a tolerance below the offset leaves every record unmatched: an error, not "0 labelled"
    with pytest.raises(DoorbenchError, match=r"LABELS: none of 6 records is within 0\.01 s"):
        RecordingSpec(written.path, labels=path, label_tolerance_s=0.01).open()


def test_two_records_on_one_image_name_both_lines(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "r.mcap", 3)
    path = _jsonl(tmp_path / "l.jsonl", [(T0 + 10_000_000, 0), (T0 - 10_000_000, 1)])
    with pytest.raises(DoorbenchError, match=r"l\.jsonl:1: stamp_ns .* and .*l\.jsonl:2"):
        open_recording(written.path, labels=path)


def test_an_empty_labels_file_is_an_error(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "r.mcap", 2)
    empty = tmp_path / "empty.jsonl"
    empty.write_text("\n")
    with pytest.raises(DoorbenchError, match=r"LABELS: .*empty\.jsonl holds no label record"):
        open_recording(written.path, labels=empty)


def test_exact_stamps_still_match_and_export_round_trips(tmp_path: Path) -> None:
    written = write_recording(tmp_path / "r.mcap", 4)
    out = tmp_path / "exported.jsonl"
    write_labels(out, open_recording(written.path).labels())
    rec = open_recording(written.path, labels=out)
    assert [f.labels for f in rec.frames()] == [f.labels for f in written.frames]
    assert rec.label_match is not None and rec.label_match.unmatched == ()
