"""The ``doorbench`` command's exit codes and messages, through ``cli.main`` and, where the
process itself matters (``--version``, usage errors, Ctrl-C), through a real subprocess:
0 done, 2 a usage error or bad input (one line naming the command), 130 interrupted."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from doorbench import __version__
from doorbench.cli import main

sys.path.insert(0, str(Path(__file__).parent / "evaluate"))
sys.path.insert(0, str(Path(__file__).parent / "detect"))
from eval_recording import write_recording  # noqa: E402

TOOLKIT = Path(__file__).resolve().parents[1] / "toolkit"


def doorbench(*args: str, **kw) -> subprocess.CompletedProcess:  # type: ignore[no-untyped-def]
    env = {**os.environ, "PYTHONPATH": str(TOOLKIT)}
    return subprocess.run([sys.executable, "-m", "doorbench.cli", *args], env=env,
                          capture_output=True, text=True, timeout=300, **kw)  # fmt: skip


def test_version_in_a_subprocess() -> None:
    done = doorbench("--version")
    assert done.returncode == 0
    assert done.stdout.strip() == f"doorbench {__version__}"
    import tomllib

    project = tomllib.loads((TOOLKIT.parent / "pyproject.toml").read_text())["project"]
    assert __version__ == project["version"]


def test_usage_errors_exit_2(tmp_path: Path, capsys) -> None:
    done = doorbench()  # the process itself: argparse's exit status
    assert done.returncode == 2 and "the following arguments are required: COMMAND" in done.stderr
    assert "Traceback" not in done.stderr
    for argv, message in (
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["eval", str(tmp_path / "r.mcap")], "the following arguments are required: --out"),
        (["eval", "r.mcap", "--out", "o", "--workers", "two"], "'two' is not a positive integer"),
        (["detect", "r.mcap", "--extractor", "canny"], "invalid choice: 'canny'"),
        (["tune", "r.mcap", "--out", "o", "--method", "annealing"], "invalid choice"),
    ):
        with pytest.raises(SystemExit) as usage:
            main(argv)
        assert usage.value.code == 2, argv
        assert message in capsys.readouterr().err, argv


def _one_line_error(err: str, command: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"doorbench {command}: error: ")
    return lines[0]


def test_bad_input_exits_2_with_one_line_for_each_command(tmp_path: Path, capsys) -> None:
    missing = str(tmp_path / "nope.mcap")
    assert main(["eval", missing, "--out", str(tmp_path / "o")]) == 2
    assert "nope.mcap: no such recording" in _one_line_error(capsys.readouterr().err, "eval")
    assert main(["detect", missing]) == 2
    assert "nope.mcap" in _one_line_error(capsys.readouterr().err, "detect")
    assert main(["tune", missing, "--papers-choices", "--out", str(tmp_path / "t")]) == 2
    assert "nope.mcap" in _one_line_error(capsys.readouterr().err, "tune")
    rec = write_recording(tmp_path / "r.mcap", frames=2)
    with pytest.raises(SystemExit) as usage:  # a usage error, before any work
        main(["eval", str(rec), "--out", str(tmp_path / "o"), "--workers", "0"])
    assert usage.value.code == 2
    assert "'0' is not a positive integer" in capsys.readouterr().err
    assert main(["detect", str(rec), "--frame", "5"]) == 2
    assert "--frame 5 is out of range (the recording has 2 frames)" in _one_line_error(
        capsys.readouterr().err, "detect"
    )
    bad = tmp_path / "bad.yaml"
    bad.write_text("detector:\n  lines:\n    vertical_max_degrees: 10\n")
    assert main(["eval", str(rec), "--params", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "vertical_max_degrees" in _one_line_error(capsys.readouterr().err, "eval")


def test_detect_exits_0_and_prints_the_frames_doors(tmp_path: Path, capsys) -> None:
    rec = write_recording(tmp_path / "r.mcap", frames=2)
    assert main(["detect", str(rec), "--frame", "1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("frame 1: ") and "extractor split" in out


def _rate(j: dict) -> str:
    return "–" if j["value"] is None else f"{j['value']:.2f} ({j['k']}/{j['n']})"


def test_eval_run_writes_the_report_and_prints_its_summary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """What `make eval` runs, on a 6-frame recording: exit 0, every output, and a summary
    whose figures are those of metrics.json."""
    monkeypatch.chdir(tmp_path)  # the papers' choices look for reports/tune here: none
    rec = write_recording(tmp_path / "small.mcap", frames=6)
    out = tmp_path / "report"
    assert main(["eval", str(rec), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    lines = capsys.readouterr().out.splitlines()
    metrics = json.loads((out / "metrics.json").read_text())
    assert lines[0].startswith(f"doorbench eval: {rec.name}: 6 frames, 6 labelled, ")
    assert lines[0].endswith(" s")
    assert lines[1].split() == ["extractor", "precision", "recall", "img", "false", "door",
                                "img", "missed", "door"]  # fmt: skip
    fbf = metrics["frame_by_frame"]
    n = len(fbf)
    table = lines[2 : 2 + n]
    assert sorted(line.split()[0] for line in table) == sorted(fbf)
    assert {"split", "lsd", "hough", "posada+geometry"} <= set(fbf)
    for line in table:
        r = fbf[line.split()[0]]
        pr = r["paper_rates"]
        cells = [r["precision"], r["recall"], pr["images_with_false_door"],
                 pr["images_with_missed_door"]]  # fmt: skip
        assert line.split()[1:] == " ".join(_rate(c) for c in cells).split()
    split = fbf["split"]["paper_rates"]
    assert lines[2 + n] == (
        "  paper (Posada §4): 3 % false positives, 5 % false negatives; per detection "
        f"{_rate(split['false_positive_detections'])} / {_rate(split['false_negative_doors'])}"
    )
    mf = metrics["multiframe"]
    assert (
        f"  tracks: precision {_rate(mf['precision'])}, recall {_rate(mf['recall'])}, "
        f"{mf['identity_switches']} identity switches"
    ) in lines
    assert any(line.startswith("  time: ") for line in lines)
    skipped = [f"  skipped {k}: {v}" for k, v in metrics["skipped"].items()]
    assert skipped and all(s in lines for s in skipped)
    assert lines[-3:] == [f"  report: {out / 'report.html'}", f"  report: {out / 'report.pdf'}",
                          f"  metrics: {out / 'metrics.json'}"]  # fmt: skip
    for name in ("report.html", "report.pdf", "params.yaml", "matches.csv", "tracks.csv"):
        assert (out / name).stat().st_size > 0, name
    assert metrics["frames"] == metrics["labelled_frames"] == 6
    assert [s["id"] for s in metrics["sections"]][-1] == "papers-choices"


def test_summary_without_labels_or_tracks(tmp_path: Path) -> None:
    """An images-only recording: no table, no tracks line, the skipped parts listed."""
    from doorbench.commands.eval import summary_lines
    from doorbench.config import Params
    from doorbench.data.spec import RecordingSpec
    from doorbench.evaluate.dataset import run_dataset
    from doorbench.evaluate.summary import summarise

    rec = write_recording(tmp_path / "bare.mcap", frames=2, odometry=False, labelled=False)
    ev = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    ev.seconds.update({"detection and metrics": 1.25, "tiny": 0.1})
    lines = summary_lines(ev, tmp_path / "o", 3.04)
    assert lines[0] == f"doorbench eval: {rec.name}: 2 frames, 0 labelled, 3.0 s"
    assert lines[1].startswith("  no labels, detections only: split ")
    assert "  time: detection and metrics 1.2 s" in lines  # parts under 0.5 s left out
    skipped = [f"  skipped {k}: {v}" for k, v in ev.metrics["skipped"].items()]
    assert all(s in lines for s in skipped)
    assert set(ev.metrics["skipped"]) >= {"frame-by-frame", "ekf"}
    assert "frame-by-frame" in ev.skipped and not any("extractor" in x for x in lines)
    assert not any(x.startswith("  tracks:") for x in lines)


def test_interrupt_inside_a_command_exits_130(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    from doorbench.commands import inspect

    def interrupted(args):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt

    monkeypatch.setattr(inspect, "run", interrupted)
    assert main(["inspect", "any.mcap"]) == 130
    assert capsys.readouterr().err == "doorbench inspect: interrupted\n"


def test_ctrl_c_exits_130_with_one_line(tmp_path: Path) -> None:
    """SIGINT to a running `doorbench simulate` (a long one, interrupted once it has
    started writing frames): exit 130, one line on stderr after the progress bar."""
    env = {**os.environ, "PYTHONPATH": str(TOOLKIT)}
    out = tmp_path / "long.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "doorbench.cli", "simulate", "--out", str(out), "--frames",
         "100000", "--size", "96"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 240
        while not (out.exists() and out.stat().st_size > 0):  # running: the writer is open
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "simulate did not start"
            time.sleep(0.2)
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    # the progress bar (tqdm, carriage returns) may share the message's line: one message
    assert stderr.count("doorbench simulate: interrupted\n") == 1
    assert stderr.count("doorbench") == 1
