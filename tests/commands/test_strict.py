"""Damage is reported where a script sees it: in metrics.json and on the console, and with
``--strict`` as exit status 1, while the results of what could be read are written."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from doorbench.cli import main
from doorbench.data.spec import RecordingSpec
from doorbench.data.writer import RecordingWriter

sys.path.insert(0, str(Path(__file__).parents[1] / "evaluate"))
from eval_recording import write_recording  # noqa: E402


@pytest.fixture(scope="module")
def cut(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A recording in small chunks cut short, as a robot's disk filling up leaves it."""
    root = tmp_path_factory.mktemp("cut")
    rec = RecordingSpec(write_recording(root / "whole.mcap", frames=10)).open()
    chunked = root / "chunked.mcap"
    with RecordingWriter(chunked, rec.camera, rec.description, image_format="png",
                         chunk_size=20_000) as w:  # fmt: skip
        for frame in rec.frames():
            w.write_frame(frame)
    data = chunked.read_bytes()
    cut = root / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    return cut


def test_a_recording_with_no_readable_frame_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = write_recording(tmp_path / "whole.mcap", frames=4).read_bytes()
    (tmp_path / "stub.mcap").write_bytes(data[: len(data) // 10])
    argv = ["eval", str(tmp_path / "stub.mcap"), "--out", str(tmp_path / "o"), "--workers", "1"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "no frame" in err or "the recording has: none" in err


def test_eval_reports_damage_in_metrics_and_on_the_console(
    cut: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["eval", str(cut), "--out", str(out), "--workers", "1", "--no-progress",
            "--reduced-sweep"]  # fmt: skip
    assert main(argv) == 0
    assert "damage:" in capsys.readouterr().out
    damage = json.loads((out / "metrics.json").read_text())["damage"]
    assert damage["damaged"] and damage["report"]
    assert main([*argv, "--strict"]) == 1  # the same run, for CI


def test_strict_is_quiet_on_a_sound_recording(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "sound.mcap", frames=3)
    argv = ["detect", str(rec), "--out", str(tmp_path / "d.mcap"), "--strict"]
    assert main(argv) == 0
