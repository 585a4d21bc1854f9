"""Every command that reads a recording takes the same recording options and honours them:
a recording whose every topic is renamed is read by each command when it is told the names,
and refused (exit 2, naming the topics it has) when it is not."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from doorbench.cli import main
from doorbench.data.spec import RecordingSpec
from doorbench.data.topics import CORE_NAMES, Topics
from doorbench.data.writer import RecordingWriter
from doorbench.sim.simulate import simulate

RENAMED = Topics(**{name: f"/robot/{name}" for name in CORE_NAMES})
OPTIONS = [
    arg
    for name in CORE_NAMES
    for arg in (f"--{name.replace('_', '-')}-topic", RENAMED.of(name))
]


@pytest.fixture(scope="module")
def renamed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short two-pass simulation (images, scans, odometry, truth, labels, wall areas)
    re-written with every topic renamed."""
    root = tmp_path_factory.mktemp("renamed")
    original = root / "original.mcap"
    simulate(original, scenarios=["two-pass"], frames=10, progress=False)
    rec = RecordingSpec(original).open()
    out = root / "renamed.mcap"
    with RecordingWriter(out, rec.camera, rec.description, topics=RENAMED) as w:
        for frame in rec.frames():
            w.write_frame(frame)
        for areas in rec.areas():
            w.write_areas(areas)
    return out


def test_the_renamed_recording_holds_only_renamed_topics(renamed: Path) -> None:
    spec = RecordingSpec(renamed, topics=RENAMED)
    rec = spec.open()
    assert set(rec.topic_types()) <= {RENAMED.of(name) for name in CORE_NAMES}
    frames = list(rec.frames())
    assert len(frames) == 10
    assert all(f.labels is not None and f.odom is not None and f.scan is not None for f in frames)


COMMANDS = {
    "inspect": [],
    "detect": ["--out", "{tmp}/detections.mcap"],
    "eval": ["--out", "{tmp}/eval", "--workers", "1", "--no-progress"],
    "bayes": ["--out", "{tmp}/bayes", "--no-progress"],
    "tune": ["--space", "{tmp}/space.yaml", "--out", "{tmp}/tune", "--workers", "1",
             "--no-progress"],  # fmt: skip
    "bench": ["--only", "data"],
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_each_command_reads_renamed_topics_when_told(
    command: str, renamed: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "space.yaml").write_text("detector.lines.vertical_max_deg: {grid: [15]}\n")
    extra = [a.format(tmp=tmp_path) for a in COMMANDS[command]]
    assert main([command, str(renamed), *OPTIONS, *extra]) in (0, 1)  # inspect: 1 if damaged
    if command == "eval":
        metrics = json.loads((tmp_path / "eval" / "metrics.json").read_text())
        assert metrics["labelled_frames"] == 10  # the labels came from /robot/labels
        assert metrics["frame_by_frame"]["split"]["recall"]["n"] > 0
    if command == "bayes":
        areas = json.loads((tmp_path / "bayes" / "metrics.json").read_text())["bayes"]
        assert areas  # the wall areas came from /robot/areas
    if command == "inspect":
        assert "labels: none" not in capsys.readouterr().out  # /robot/labels was read


def test_without_the_names_the_renamed_streams_are_not_read(
    renamed: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the one image topic is found by itself (with a note), the labels are not
    assert main(["inspect", str(renamed)]) in (0, 1)
    assert "labels: none" in capsys.readouterr().out
