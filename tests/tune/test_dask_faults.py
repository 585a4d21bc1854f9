"""A sweep on a Dask cluster fails clearly, and soon, where it used to wait forever: a
scheduler with no workers, a listener that is no Dask scheduler, a malformed address."""

from __future__ import annotations

import socket
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from doorbench.cli import main
from doorbench.errors import DoorbenchError
from doorbench.tune.sweep import Execution, MemoryStore, run_sweep

sys.path.insert(0, str(Path(__file__).parent))
from tune_standins import ToyEvaluator, ToyParams, toy_frames  # noqa: E402

distributed = pytest.importorskip("distributed")


def _sweep(scheduler: str) -> None:
    run_sweep(
        [ToyParams()], toy_frames(2), ToyEvaluator(), MemoryStore(),
        Execution(scheduler=scheduler, progress=False, worker_timeout_s=2.0),
    )  # fmt: skip


def test_a_scheduler_without_workers_is_an_error_not_a_wait() -> None:
    with distributed.LocalCluster(
        n_workers=0, processes=False, host="127.0.0.1", protocol="tcp", dashboard_address=":0"
    ) as cluster:
        start = time.monotonic()
        with pytest.raises(DoorbenchError, match="has no workers"):
            _sweep(cluster.scheduler_address)
        assert time.monotonic() - start < 30


@pytest.fixture
def silent_listener() -> Iterator[int]:
    """A TCP listener on loopback that accepts and never speaks (not a Dask scheduler)."""
    server = socket.create_server(("127.0.0.1", 0))
    held: list[socket.socket] = []

    def accept() -> None:
        while True:
            try:
                held.append(server.accept()[0])
            except OSError:
                return

    threading.Thread(target=accept, daemon=True).start()
    yield server.getsockname()[1]
    server.close()
    for s in held:
        s.close()


def test_a_listener_that_is_no_scheduler_is_refused(silent_listener: int) -> None:
    start = time.monotonic()
    with pytest.raises(DoorbenchError, match="cannot reach a Dask scheduler"):
        _sweep(f"tcp://127.0.0.1:{silent_listener}")
    assert time.monotonic() - start < 30


def test_a_malformed_address_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["tune", str(tmp_path / "r.mcap"), "--space", "s.yaml", "--out", str(tmp_path),
              "--scheduler", "127.0.0.1:notaport"])  # fmt: skip
    assert exit_.value.code == 2
    assert "not a scheduler address" in capsys.readouterr().err
