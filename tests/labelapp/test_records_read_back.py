"""What the labelling app writes is what ``doorbench eval --labels`` reads: a door given by
its clicks alone comes back with its bearings, unknowns as unknown, and the pattern derived
by the simulator's rules (three single parts: d)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.data.hand_labels import HandDoor, HandFrame, frame_record
from doorbench.data.jsonl import read_labels

CAMERA = OmniCamera()


def _radial(bearing: float, r0: float, r1: float) -> tuple[float, float, float, float]:
    cx, cy = CAMERA.centre
    return (cx + r0 * np.cos(bearing), cy + r0 * np.sin(bearing),
            cx + r1 * np.cos(bearing), cy + r1 * np.sin(bearing))  # fmt: skip


def test_a_clicked_door_reads_back_with_its_pattern_derived(tmp_path: Path) -> None:
    lintel = (*_radial(0.5, 40, 40)[:2], *_radial(0.9, 40, 40)[:2])
    door = HandDoor(id="d1", posts=(_radial(0.5, 40, 150), _radial(0.9, 40, 150)),
                    lintel=lintel, post_double=(False, False), lintel_double=False,
                    double_door=False, state=None, open_angle=None, distance=None,
                    contrast=None)  # fmt: skip
    path = tmp_path / "labels.jsonl"
    record = frame_record(HandFrame(stamp_ns=100, doors=(door,), sequence="s", pass_index=0),
                          CAMERA)  # fmt: skip
    path.write_text(json.dumps(record) + "\n")
    (label,) = read_labels(path, CAMERA)[100].doors
    assert label.pattern == "d"
    assert label.state is None and label.contrast is None
    assert label.post_bearing == pytest.approx((0.5, 0.9), abs=1e-4)  # points kept to 1e-3 px
