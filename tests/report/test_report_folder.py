"""A report folder is a transaction: checked before any work, complete or untouched after,
never a mix of two runs (issue: hardening, "Outputs are transactions")."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from doorbench.cli import main
from doorbench.errors import DoorbenchError
from doorbench.report import outputs
from doorbench.report.folder import check_output_folder, report_folder

sys.path.insert(0, str(Path(__file__).parents[1] / "evaluate"))
from eval_recording import write_recording  # noqa: E402


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("rec") / "door.mcap", frames=4)


def _eval(rec: Path, out: Path) -> int:
    return main(["eval", str(rec), "--out", str(out), "--workers", "1", "--no-progress"])


def test_an_out_that_cannot_be_a_folder_is_refused_before_any_work(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a_file = tmp_path / "report.txt"
    a_file.write_text("not a folder")
    for out, why in ((a_file, "names a file"), (a_file / "sub" / "out", "which is a file")):
        start = time.perf_counter()
        assert _eval(recording, out) == 2
        assert why in capsys.readouterr().err
        assert time.perf_counter() - start < 5  # refused at once, not after the run
    assert a_file.read_text() == "not a folder"


def test_the_check_refuses_what_it_should_and_only_that(tmp_path: Path) -> None:
    check_output_folder(tmp_path / "new" / "deeper")  # missing folders are made later
    check_output_folder(tmp_path)
    (tmp_path / "f").write_text("")
    with pytest.raises(DoorbenchError, match="names a file"):
        check_output_folder(tmp_path / "f")


def test_a_rerun_keeps_no_stale_file_of_the_earlier_run(recording: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "tracks.csv").write_text("an older run's tracks\n")
    (out / "notes.txt").write_text("stale\n")
    assert _eval(recording, out) == 0
    assert not (out / "notes.txt").exists()
    written = {p.name for p in out.iterdir()}
    assert {"metrics.json", "report.html", "report.pdf", "params.yaml"} <= written
    assert not any(p.name.startswith(".out.") for p in tmp_path.iterdir())


def test_disk_full_while_writing_leaves_the_previous_run_and_a_marked_failed_one(
    recording: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    out = tmp_path / "out"
    assert _eval(recording, out) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def full(*_: object, **__: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(outputs, "write_pdf", full)  # the PDF is written last
    assert _eval(recording, out) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    failed = tmp_path / ".out.failed"
    assert "did not finish" in (failed / "FAILED").read_text()


def test_report_folder_replaces_only_on_success(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with report_folder(out) as staging:
        (staging / "a.txt").write_text("1")
    assert (out / "a.txt").read_text() == "1"
    with pytest.raises(RuntimeError), report_folder(out) as staging:
        (staging / "a.txt").write_text("2")
        raise RuntimeError("stopped")
    assert (out / "a.txt").read_text() == "1"
    assert (tmp_path / ".out.failed" / "a.txt").read_text() == "2"


def test_kill_9_while_writing_leaves_the_previous_complete_folder(
    recording: Path, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    assert _eval(recording, out) == 0
    before = json.loads((out / "metrics.json").read_text())
    cmd = [sys.executable, "-m", "doorbench", "eval", str(recording), "--out", str(out),
           "--workers", "1", "--no-progress"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    staging = tmp_path / ".out.partial"
    deadline = time.monotonic() + 120
    while not (staging / "metrics.json").exists() and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    # either the new run had finished (a complete folder) or the old one is there, whole
    assert json.loads((out / "metrics.json").read_text())["frames"] == before["frames"]
    assert {"metrics.json", "report.html", "report.pdf"} <= {p.name for p in out.iterdir()}
