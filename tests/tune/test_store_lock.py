"""A second `doorbench tune` on a store another one is writing is refused with a message
(two writers would duplicate every line), and the lock goes with the process that held it,
even when that process is killed."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from doorbench.cli import main
from doorbench.errors import DoorbenchError
from doorbench.tune.store import JsonlStore

HOLD = """
import sys, time
from doorbench.tune.store import JsonlStore
with JsonlStore(sys.argv[1]).locked():
    print("held", flush=True)
    time.sleep(120)
"""


@pytest.fixture
def held_by_another_process(tmp_path: Path) -> Iterator[subprocess.Popen[str]]:
    """``tmp_path/out/results.jsonl`` with one stored line, locked by another process."""
    store = tmp_path / "out" / "results.jsonl"
    store.parent.mkdir()
    store.write_text('{"config": "c", "context": "x", "figures": {"f1": 0.5}}\n')
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(store)], stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )  # fmt: skip
    assert holder.stdout is not None and holder.stdout.readline() == "held\n"
    yield holder
    holder.kill()
    holder.wait()


def _tune(tmp_path: Path) -> list[str]:
    return ["tune", str(tmp_path / "missing.mcap"), "--space", str(tmp_path / "space.yaml"),
            "--out", str(tmp_path / "out"), "--no-progress"]  # fmt: skip


def test_a_second_tune_on_a_locked_store_is_refused(
    tmp_path: Path, held_by_another_process: subprocess.Popen[str],
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    store = tmp_path / "out" / "results.jsonl"
    before = store.read_bytes()
    assert main(_tune(tmp_path)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1:] == [  # (a line before it may say the kernels are being compiled)
        f"doorbench tune: error: {store}: another doorbench tune is writing this store; wait "
        "for it to finish, or give another --out"
    ]
    assert store.read_bytes() == before  # not a byte written by the refused one

    held_by_another_process.kill()  # killed: its lock is released with it
    held_by_another_process.wait()
    assert main(_tune(tmp_path)) == 2  # gets past the lock, to the next thing it lacks
    assert "missing.mcap: no such recording" in capsys.readouterr().err


def test_the_lock_is_the_stores_alone(tmp_path: Path) -> None:
    """Within one process too: a second holder of the same store is refused, another
    store is free, and the lock is free again once its holder is done."""
    a, b = JsonlStore(tmp_path / "a.jsonl"), JsonlStore(tmp_path / "b.jsonl")
    with a.locked():
        with (
            pytest.raises(DoorbenchError, match="another doorbench tune"),
            JsonlStore(a.path).locked(),
        ):
            pass
        with b.locked():
            pass
    with JsonlStore(a.path).locked():
        pass
