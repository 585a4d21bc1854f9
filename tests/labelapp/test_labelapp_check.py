"""``doorbench labels check`` finds what the test plants, and nothing in a clean file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from eval_recording import CAMERA, stamp, write_recording

from doorbench.cli import main
from doorbench.data.hand_labels import HandDoor, HandFrame, frame_record
from doorbench.data.label_check import check_labels
from doorbench.data.reader import open_recording


def post(bearing_deg: float, lean_deg: float = 0.0) -> tuple[float, float, float, float]:
    """A post at this bearing between elevations 30 and -20 deg; its foot turned by ``lean``."""
    top = CAMERA.pixel_of(math.radians(bearing_deg), math.radians(30))
    foot = CAMERA.pixel_of(math.radians(bearing_deg + lean_deg), math.radians(-20))
    return (float(top[0]), float(top[1]), float(foot[0]), float(foot[1]))


def door(name: str, b0: float, b1: float, lean: float = 0.0) -> HandDoor:
    return HandDoor(name, (post(b0), post(b1, lean)), None)


def write(path: Path, records: list[dict]) -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return path


def test_a_clean_file_has_nothing_to_report(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "rec.mcap", frames=3, labelled=False)
    labels = write(
        tmp_path / "ok.jsonl",
        [
            frame_record(HandFrame(stamp(i), (door("door1", 30 + 2 * i, 50 + 2 * i),)), CAMERA)
            for i in range(3)
        ],
    )
    assert check_labels(open_recording(rec), labels) == []
    assert main(["labels", "check", str(rec), str(labels)]) == 0


def test_every_planted_inconsistency_is_reported(tmp_path: Path, capsys) -> None:
    rec = write_recording(tmp_path / "rec.mcap", frames=4, labelled=False)
    records = [
        frame_record(
            HandFrame(stamp(0), (door("door1", 30, 50), door("door2", -60, -40, 4))), CAMERA
        ),
        frame_record(HandFrame(stamp(1), (door("door1", 120, 140),)), CAMERA),
        frame_record(HandFrame(stamp(1), ()), CAMERA),
        frame_record(HandFrame(stamp(2), (door("d", 0, 10), door("d", 90, 100))), CAMERA),
        frame_record(HandFrame(12345, ()), CAMERA),
    ]
    problems = check_labels(open_recording(rec), write(tmp_path / "bad.jsonl", records))
    text = "\n".join(problems)
    assert "bad.jsonl:1: door 'door2' post 1 is not radial" in text
    lean = float(
        np.degrees(
            abs(
                math.remainder(
                    CAMERA.bearing(np.array(post(-40, 4)[:2]))
                    - CAMERA.bearing(np.array(post(-40, 4)[2:])),
                    2 * math.pi,
                )
            )
        )
    )
    assert f"differ by {lean:.1f} deg" in text and 3.5 < lean < 4.5
    # 90 deg apart, less what 0.12 m of driving moves a door 1-2 m away (a few degrees)
    (jump,) = [p for p in problems if "door 'door1' jumps" in p]
    assert "bad.jsonl:2: door 'door1' jumps" in jump
    assert 80 < float(jump.split(" jumps ")[1].split(" deg")[0]) < 100
    assert "bad.jsonl:3: frame stamp_ns 1100000000 labelled twice (first on line 2)" in text
    assert "bad.jsonl:4: door id 'd' used twice in the frame" in text
    assert "bad.jsonl:5: stamp_ns 12345 is no image" in text
    assert len(problems) == 5
    assert main(["labels", "check", str(rec), str(tmp_path / "bad.jsonl")]) == 1
    assert "5 inconsistencies" in capsys.readouterr().out
