"""Many episodes, on local processes or a Dask cluster, with the same results either way.

Episode ``i`` of series ``seed`` depends on ``(seed, i)`` and the parameters alone
(:mod:`.episodes`, :mod:`.loop`), so where it runs changes nothing: results are put back in
episode order. Each worker writes its episodes' recordings itself (with a Dask cluster, at
the same path: a shared file system, as ``doorbench tune`` assumes).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from doorbench.camera import OmniCamera
from doorbench.errors import DoorbenchError
from doorbench.traverse.episodes import draw_episode
from doorbench.traverse.loop import EpisodeResult, run_episode
from doorbench.traverse.params import Perception, TraverseParams


@dataclass(frozen=True)
class Execution:
    """``workers`` local processes (1: this process), or the Dask scheduler at ``scheduler``."""

    workers: int = 1
    scheduler: str | None = None
    progress: bool = True

    def describe(self) -> str:
        if self.scheduler:
            return f"Dask cluster at {self.scheduler}"
        return f"{self.workers} local process{'es' if self.workers != 1 else ''}"


@dataclass(frozen=True)
class Task:
    seed: int
    index: int
    perception: Perception
    params: TraverseParams
    camera: OmniCamera
    out: Path | None


def recording_name(perception: str, index: int) -> str:
    return f"episodes/{perception}/episode-{index:03d}.mcap"


def run_task(task: Task) -> EpisodeResult:
    spec = draw_episode(task.seed, task.index, task.params.episodes)
    name = recording_name(task.perception, task.index)
    return run_episode(spec, task.params, task.perception, task.camera, task.out, name)


def _local(tasks: Sequence[Task], workers: int) -> Iterator[EpisodeResult]:
    if workers <= 1:
        yield from map(run_task, tasks)
        return
    # spawn: no inherited threads or locks (OpenCV, tqdm) in the workers
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=context) as pool:
        futures = [pool.submit(run_task, t) for t in tasks]
        try:
            for f in as_completed(futures):
                yield f.result()
        finally:
            for f in futures:
                f.cancel()


def _dask(tasks: Sequence[Task], scheduler: str) -> Iterator[EpisodeResult]:
    from distributed import Client
    from distributed import as_completed as dask_completed

    try:
        client = Client(scheduler, timeout="10s")
    except OSError as exc:
        raise DoorbenchError(f"cannot reach the Dask scheduler at {scheduler} ({exc})") from exc
    with client:
        futures = client.map(run_task, list(tasks), pure=False)
        try:
            for f in dask_completed(futures):
                yield f.result()
        finally:
            client.cancel(futures)


def run_episodes(
    runs: int,
    seed: int,
    params: TraverseParams,
    perception: Perception = "detector",
    out: Path | None = None,
    execution: Execution = Execution(),
    camera: OmniCamera | None = None,
) -> list[EpisodeResult]:
    """Episodes ``0 .. runs - 1`` of series ``seed``, in order; recordings under ``out``."""
    if runs < 1:
        raise DoorbenchError(f"--runs: expected at least 1, got {runs}")
    if execution.workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {execution.workers}")
    camera = OmniCamera() if camera is None else camera
    tasks = [Task(seed, i, perception, params, camera, out) for i in range(runs)]
    stream = (
        _dask(tasks, execution.scheduler)
        if execution.scheduler
        else _local(tasks, execution.workers)
    )
    results: list[EpisodeResult] = []
    bar = tqdm(
        stream, total=runs, desc=f"traverse ({perception})", unit="episode",
        disable=not execution.progress, dynamic_ncols=True,
    )  # fmt: skip
    for r in bar:
        results.append(r)
    return sorted(results, key=lambda r: r.index)
