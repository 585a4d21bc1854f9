"""The label file: every change on disk when acknowledged, never a half-written file, never a
silent overwrite."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from eval_recording import CAMERA

from doorbench.data.hand_labels import HandDoor, HandFrame, frame_record, read_hand_labels
from doorbench.errors import DoorbenchError
from doorbench.labelling.store import UNLABELLED, LabelStore, StaleRevision

DOOR = HandDoor("door1", ((250.0, 210.0, 290.0, 240.0), None), None)


def test_a_change_is_on_disk_when_put_returns(tmp_path: Path) -> None:
    store = LabelStore(tmp_path / "l.jsonl", CAMERA)
    rev = store.put(HandFrame(5, (DOOR,)), 5, UNLABELLED)
    assert [json.loads(x) for x in (tmp_path / "l.jsonl").read_text().splitlines()] == [
        frame_record(HandFrame(5, (DOOR,)), CAMERA)
    ]
    store.put(HandFrame(3, ()), 3, UNLABELLED)
    assert list(read_hand_labels(tmp_path / "l.jsonl")) == [3, 5]  # in stamp order
    store.put(None, 5, rev)
    assert list(read_hand_labels(tmp_path / "l.jsonl")) == [3]
    store.close()
    # the revision is the content's: a new store on the same file sees the same
    again = LabelStore(tmp_path / "l.jsonl", CAMERA)
    assert again.revision(3) == store.revision(3) != UNLABELLED
    again.close()


def test_a_stale_save_is_refused_and_nothing_changes(tmp_path: Path) -> None:
    store = LabelStore(tmp_path / "l.jsonl", CAMERA)
    store.put(HandFrame(5, (DOOR,)), 5, UNLABELLED)
    before = (tmp_path / "l.jsonl").read_bytes()
    with pytest.raises(StaleRevision, match="another page"):
        store.put(HandFrame(5, ()), 5, UNLABELLED)
    assert (tmp_path / "l.jsonl").read_bytes() == before
    store.close()


def test_one_process_at_a_time_and_no_overwrite_of_outside_changes(tmp_path: Path) -> None:
    path = tmp_path / "l.jsonl"
    store = LabelStore(path, CAMERA)
    with pytest.raises(DoorbenchError, match="already working on this file"):
        LabelStore(path, CAMERA)
    store.put(HandFrame(5, ()), 5, UNLABELLED)
    path.write_text(path.read_text() + json.dumps({"stamp_ns": 9, "doors": []}) + "\n")
    with pytest.raises(DoorbenchError, match="changed on disk by another program"):
        store.put(HandFrame(7, ()), 7, UNLABELLED)
    assert list(read_hand_labels(path)) == [5, 9]
    store.close()


def test_a_write_that_fails_half_way_leaves_the_old_file(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "l.jsonl"
    store = LabelStore(path, CAMERA)
    store.put(HandFrame(5, (DOOR,)), 5, UNLABELLED)
    before = path.read_bytes()

    def crash(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(OSError):
        store.put(HandFrame(6, ()), 6, UNLABELLED)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l.jsonl", "l.jsonl.lock"]
    assert store.revision(6) == UNLABELLED  # not acknowledged, not kept
    store.close()


def test_a_file_with_a_frame_twice_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "l.jsonl"
    path.write_text('{"stamp_ns": 1, "doors": []}\n{"stamp_ns": 1, "doors": []}\n')
    with pytest.raises(DoorbenchError, match=r"l.jsonl:2: stamp_ns 1 appears twice"):
        LabelStore(path, CAMERA)
    path.write_text('{"stamp_ns": 1, "doors": []}\n')
    LabelStore(path, CAMERA).close()  # the refusal released the lock
