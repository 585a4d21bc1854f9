"""The command line's own paths, in this process (measured by coverage): every command's help
through ``cli.main``, the console entry's exit statuses, Ctrl-C inside a compiled kernel, the
first-run compile notice, and eval's option checks that fail before any work."""

from __future__ import annotations

from pathlib import Path

import pytest

from doorbench import cli
from doorbench.cli import COMMANDS, main


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_has_its_help(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main([name, "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: doorbench {name}")
    assert cli.command_module(name).DESCRIPTION.splitlines()[0] in out


def _raising(exc: BaseException):  # type: ignore[no-untyped-def]
    def run(args: object) -> int:
        raise exc

    return run


def test_ctrl_c_inside_a_compiled_kernel_is_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """numba surfaces a KeyboardInterrupt raised inside a kernel as a SystemError caused by
    it; any other SystemError is a bug and is not hidden."""
    interrupted = SystemError("error return without exception set")
    interrupted.__context__ = KeyboardInterrupt()
    monkeypatch.setattr(cli.command_module("inspect"), "run", _raising(interrupted))
    assert main(["inspect", "r.mcap"]) == 130
    assert capsys.readouterr().err.strip() == "doorbench inspect: interrupted"
    monkeypatch.setattr(cli.command_module("inspect"), "run", _raising(SystemError("a bug")))
    with pytest.raises(SystemError, match="a bug"):
        main(["inspect", "r.mcap"])


@pytest.mark.parametrize("code", [0, 2, 130])
def test_the_console_entry_exits_with_mains_status(
    code: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(cli, "main", lambda argv=None: code)
    left: list[int] = []

    def _exit(status: int) -> None:  # 130: at once, with no interpreter clean-up
        left.append(status)
        raise SystemExit(status)

    monkeypatch.setattr(cli.os, "_exit", _exit)
    with pytest.raises(SystemExit) as done:
        cli.entry()
    assert done.value.code == code
    assert left == ([130] if code == 130 else [])


def test_a_first_run_says_it_compiles(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(cli, "__file__", str(tmp_path / "cli.py"))  # no compiled kernels there
    cli.say_if_compiling("eval")
    assert "compiling the detector's kernels, once" in capsys.readouterr().err
    cli.say_if_compiling("inspect")  # reads recordings only: nothing to compile
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["r.mcap", "--scheduler", "127.0.0.1:8786"],
         "--scheduler: only a dataset's recordings run on a Dask cluster"),
        (["set.yaml", "--detections", "d.jsonl"],
         "--detections: one recording's; evaluate that recording on its own"),
        (["set.yaml", "--sweep-store", "s.jsonl"],
         "--sweep-store: one recording's; evaluate that recording on its own"),
    ],
)  # fmt: skip
def test_eval_options_of_the_other_kind_of_input_are_refused(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["eval", *argv, "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == f"doorbench eval: error: {message}"
    assert not (tmp_path / "out").exists()
