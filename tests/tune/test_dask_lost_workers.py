"""A Dask worker process killed during a sweep (what `doorbench tune --scheduler` and
`doorbench eval DATASET --scheduler` run, both through ``run_on_dask``): its task is retried
on a worker that is left, a task that kills every worker it lands on is reported, and a
cluster whose every worker is gone is reported; never a silent wait."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import dask
import pytest

from doorbench.errors import DoorbenchError
from doorbench.tune.sweep import Execution, MemoryStore, StageCache, SweepData, run_sweep

sys.path.insert(0, str(Path(__file__).parent))
from tune_standins import Lines, ToyEvaluator, ToyParams, expected_score, toy_frames  # noqa: E402

distributed = pytest.importorskip("distributed")

CONFIGS = [ToyParams(lines=Lines(weight=w)) for w in (1.0, 2.0, 3.0, 4.0)]
SOURCE = toy_frames(2)


@dataclass(frozen=True)
class PidLog(ToyEvaluator):
    """The toy evaluator that notes in ``starts`` which process starts each configuration
    ("pid weight"), then takes ``delay_s``; ``poison`` (a weight) makes the worker that runs
    it die."""

    starts: str = ""
    poison: float = 0.0

    def __call__(self, params: ToyParams, data: SweepData, cache: StageCache) -> dict[str, float]:
        with Path(self.starts).open("a") as f:
            f.write(f"{os.getpid()} {params.lines.weight}\n")
        if params.lines.weight == self.poison:
            os._exit(1)  # the worker process dies as if killed (no Python clean-up)
        return super().__call__(params, data, cache)


def _starts(log: Path) -> list[tuple[int, float]]:
    """The (pid, weight) of the lines written in full so far."""
    text = log.read_text() if log.exists() else ""
    return [(int(p), float(w)) for p, w in (ln.split() for ln in text.split("\n")[:-1])]


@pytest.fixture(scope="module")
def two_workers() -> Iterator[str]:
    """A scheduler with two single-threaded worker processes, each under a nanny, which
    starts a new process when its worker dies (as `dask worker` does). Dask retries a task
    whose worker died once here (allowed-failures 1; 3 by default), for speed."""
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 1}),
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=":0",
        ) as cluster,
    ):  # fmt: skip
        yield cluster.scheduler_address


def test_a_worker_killed_mid_configuration_is_retried_on_another(
    two_workers: str, tmp_path: Path
) -> None:
    log = tmp_path / "starts.log"
    killed: list[tuple[int, float]] = []

    def kill_the_first_to_start() -> None:  # while it is inside its configuration
        deadline = time.monotonic() + 120
        while not killed and time.monotonic() < deadline:
            if starts := _starts(log):
                os.kill(starts[0][0], signal.SIGKILL)
                killed.append(starts[0])
            time.sleep(0.05)

    killer = threading.Thread(target=kill_the_first_to_start, daemon=True)
    killer.start()
    start = time.monotonic()
    figures = run_sweep(
        CONFIGS, SOURCE, PidLog(starts=str(log), delay_s=1.5), MemoryStore(),
        Execution(scheduler=two_workers, progress=False, worker_timeout_s=20.0),
    )  # fmt: skip
    killer.join()
    assert time.monotonic() - start < 120
    assert [f["score"] for f in figures] == pytest.approx(
        [expected_score(p, SOURCE) for p in CONFIGS]
    )
    assert killed, "no configuration started"
    pid, weight = killed[0]
    again = [p for p, w in _starts(log) if w == weight and p != pid]
    assert again, "the killed worker's configuration was not run again elsewhere"


def test_a_configuration_that_kills_its_workers_is_reported(
    two_workers: str, tmp_path: Path
) -> None:
    log = tmp_path / "starts.log"
    start = time.monotonic()
    with pytest.raises(DoorbenchError, match="died running a task.*rerun to go on"):
        run_sweep(
            [ToyParams(lines=Lines(weight=3.0))], SOURCE, PidLog(starts=str(log), poison=3.0),
            MemoryStore(), Execution(scheduler=two_workers, progress=False, worker_timeout_s=20.0),
        )  # fmt: skip
    assert time.monotonic() - start < 120
    deaths = [p for p, _ in _starts(log)]
    assert len(deaths) == 2 and len(set(deaths)) == 2  # tried once more, in another process


def test_a_cluster_whose_every_worker_is_gone_is_reported(tmp_path: Path) -> None:
    """One worker process with no nanny (nothing starts it again), killed mid-configuration:
    the sweep ends within the patience, saying so."""
    log = tmp_path / "starts.log"
    with distributed.LocalCluster(
        n_workers=0, processes=False, host="127.0.0.1", protocol="tcp", dashboard_address=":0"
    ) as cluster:
        address = cluster.scheduler_address
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--no-nanny",
             "--nthreads", "1", "--no-dashboard"],
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        try:
            with distributed.Client(address) as client:
                client.wait_for_workers(1, timeout=60)

            def kill_at_first_start() -> None:
                deadline = time.monotonic() + 60
                while not _starts(log) and time.monotonic() < deadline:
                    time.sleep(0.05)
                worker.kill()

            killer = threading.Thread(target=kill_at_first_start, daemon=True)
            killer.start()
            start = time.monotonic()
            with pytest.raises(DoorbenchError, match="every worker .* is gone.*rerun to go on"):
                run_sweep(
                    CONFIGS, SOURCE, PidLog(starts=str(log), delay_s=5.0), MemoryStore(),
                    Execution(scheduler=address, progress=False, worker_timeout_s=3.0),
                )  # fmt: skip
            killer.join()
            assert _starts(log)[0][0] == worker.pid
            assert time.monotonic() - start < 60
        finally:
            worker.kill()
            worker.wait()
