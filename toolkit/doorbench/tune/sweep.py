"""Run many parameter configurations over the same frames: search spaces, configuration
hashes, per-process stage caches, and execution on local processes or a Dask cluster.

Why it is shaped like this:

- A configuration is a full composite parameter object; its identity is the SHA-256 of the
  canonical JSON of all its values (:func:`config_hash`), so the same values always give
  the same key whatever the order they were set in, and a resumed sweep finds its work.
- Work is sent as *batches* of configurations to workers that load the frames once per
  process and keep a :class:`StageCache`, so configurations that share upstream parameters
  (e.g. the same Canny settings) share edge maps and contours. Batches are ordered by the
  evaluator's ``group_key`` so that sharing configurations travel together.
- Finished configurations are handed to a :class:`ResultStore` as each batch returns; the
  store decides how they persist (``doorbench.tune.store`` appends JSON lines), and
  what it already holds is not computed again.
- Local processes by default (a ``concurrent.futures`` process pool kept for the run), or
  an existing Dask cluster (``distributed.Client``) with a scheduler address; nothing
  home-made.

This module does no file I/O: frames come from a :class:`FrameSource` and results go to a
:class:`ResultStore`, both supplied by the caller.
"""

from __future__ import annotations

import gc
import hashlib
import itertools
import math
import multiprocessing
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np
from tqdm import tqdm

from doorbench.camera import Camera
from doorbench.errors import DoorbenchError
from doorbench.params import digest, replace_path
from doorbench.provenance import code_digest, tree_digest  # noqa: F401 (tests patch them here)
from doorbench.records import Frame, WallAreas
from doorbench.workers import leave_interrupts_to_parent

Figures = dict[str, float]

# ---- identity ------------------------------------------------------------------------------


def config_hash(params: Any) -> str:
    """The key of a configuration: the digest of the canonical JSON of the full parameters."""
    return digest(params)


def get_path(obj: Any, dotted: str) -> Any:
    """Value of the dotted parameter ``a.b.c`` of nested parameter objects."""
    for name in dotted.split("."):
        if not hasattr(obj, name):
            raise DoorbenchError(f"unknown parameter {dotted}")
        obj = getattr(obj, name)
    return obj


def apply(base: Any, assignment: Mapping[str, Any]) -> Any:
    """``base`` with each dotted parameter of ``assignment`` set (validated like YAML)."""
    for name, value in assignment.items():
        base = replace_path(base, name, value)
    return base


def frame_blocks(n_total: int, n: int, block: int = 1) -> tuple[int, ...] | None:
    """About ``n`` frame indices out of ``n_total``: blocks of ``block`` consecutive frames
    spread evenly (``block`` 1: single frames; blocks keep sequences for the tracker and
    the classifier). None when ``n`` covers everything."""
    if n <= 0 or n >= n_total:
        return None
    block = max(1, min(block, n))
    k = max(1, n // block)
    starts = [round(i * (n_total - block) / (k - 1)) for i in range(k)] if k > 1 else [0]
    return tuple(sorted({s + j for s in starts for j in range(block)}))


# ---- search spaces -------------------------------------------------------------------------

Kind = Literal["grid", "choice", "uniform", "loguniform", "int"]
KINDS: tuple[str, ...] = ("grid", "choice", "uniform", "loguniform", "int")


def _plain(value: Any) -> Any:
    """numpy scalars to Python ones, so parameter validation and JSON accept them."""
    return value.item() if isinstance(value, np.generic) else value


@dataclass(frozen=True)
class Dimension:
    """One searched parameter: a dotted name and its domain.

    ``grid``/``choice`` list values; ``uniform``/``loguniform`` give ``(low, high)`` and, for
    grid search, ``steps`` evenly spaced values (geometrically for ``loguniform``); ``int``
    gives inclusive ``(low, high)``.
    """

    name: str
    kind: Kind
    values: tuple[Any, ...]
    steps: int = 0

    def grid_values(self) -> tuple[Any, ...]:
        if self.kind in ("grid", "choice"):
            return self.values
        low, high = self.values
        if self.kind == "int":
            return tuple(range(int(low), int(high) + 1))
        if self.steps < 1:
            raise DoorbenchError(
                f"search space {self.name}: a {self.kind} range needs 'steps: N' for grid search"
            )
        space = np.geomspace if self.kind == "loguniform" else np.linspace
        return tuple(_round(float(v)) for v in space(low, high, self.steps))

    def sample(self, rng: np.random.Generator) -> Any:
        if self.kind in ("grid", "choice"):
            return self.values[int(rng.integers(len(self.values)))]
        low, high = self.values
        if self.kind == "int":
            return int(rng.integers(int(low), int(high) + 1))
        if self.kind == "loguniform":
            return _round(float(np.exp(rng.uniform(math.log(low), math.log(high)))))
        return _round(float(rng.uniform(low, high)))

    def suggest(self, trial: Any) -> Any:
        """Ask an Optuna trial for a value of this dimension."""
        if self.kind in ("grid", "choice"):
            # Optuna's categorical values must be scalars: index lists/tuples by position.
            if all(isinstance(v, bool | int | float | str) for v in self.values):
                return trial.suggest_categorical(self.name, list(self.values))
            return self.values[trial.suggest_categorical(self.name, list(range(len(self.values))))]
        low, high = self.values
        if self.kind == "int":
            return trial.suggest_int(self.name, int(low), int(high))
        return trial.suggest_float(self.name, low, high, log=self.kind == "loguniform")


def _round(x: float) -> float:
    """Six significant digits: sampled values stay readable and their hashes stable."""
    return float(f"{x:.6g}")


@dataclass(frozen=True)
class SearchSpace:
    """The parameters a search varies, in file order."""

    dimensions: tuple[Dimension, ...]

    @classmethod
    def from_mapping(cls, data: Any, where: str = "search space", base: Any = None) -> SearchSpace:
        """Parse ``{dotted.name: {grid: [...]}|{uniform: [a, b], steps: n}|...}``.

        With ``base`` given, every name and every grid value is checked against it, so a
        typo fails before any work starts, with the name in the message.
        """
        if not isinstance(data, Mapping) or not data:
            raise DoorbenchError(f"{where}: expected a mapping of dotted names to domains")
        dims = []
        for name, spec in data.items():
            at = f"{where}: {name}"
            if not isinstance(spec, Mapping):
                raise DoorbenchError(f"{at}: expected e.g. {{grid: [10, 15, 20]}}, got {spec!r}")
            kinds = [k for k in spec if k in KINDS]
            extra = sorted(set(spec) - set(KINDS) - {"steps"})
            if len(kinds) != 1 or extra:
                raise DoorbenchError(
                    f"{at}: give exactly one of {', '.join(KINDS)} (and optionally steps), "
                    f"got {sorted(spec)}"
                )
            kind = kinds[0]
            values = spec[kind]
            if not isinstance(values, list) or not values:
                raise DoorbenchError(f"{at}: {kind} expects a non-empty list, got {values!r}")
            if kind in ("uniform", "loguniform", "int"):
                ok = len(values) == 2 and all(
                    isinstance(v, int | float) and not isinstance(v, bool) for v in values
                )
                if not ok or values[0] > values[1] or (kind == "loguniform" and values[0] <= 0):
                    raise DoorbenchError(f"{at}: {kind} expects [low, high], got {values!r}")
            steps = spec.get("steps", 0)
            if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
                raise DoorbenchError(f"{at}: steps expects a positive integer, got {steps!r}")
            dims.append(Dimension(str(name), kind, tuple(values), steps))
        space = cls(tuple(dims))
        if base is not None:
            space.check(base, where)
        return space

    def check(self, base: Any, where: str = "search space") -> None:
        for dim in self.dimensions:
            probe = dim.values if dim.kind in ("grid", "choice") else dim.values[:1]
            for value in probe:
                try:
                    replace_path(base, dim.name, value)
                except DoorbenchError as exc:
                    raise DoorbenchError(f"{where}: {dim.name}: {exc}") from exc

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(d.name for d in self.dimensions)

    def grid(self) -> list[dict[str, Any]]:
        """Every combination (the Cartesian product of the grid values), in a fixed order."""
        axes = [d.grid_values() for d in self.dimensions]
        return [dict(zip(self.names, combo, strict=True)) for combo in itertools.product(*axes)]

    def sample(self, n: int, seed: int) -> list[dict[str, Any]]:
        """``n`` random assignments, reproducible from ``seed``."""
        rng = np.random.default_rng(seed)
        return [{d.name: _plain(d.sample(rng)) for d in self.dimensions} for _ in range(n)]

    def suggest(self, trial: Any) -> dict[str, Any]:
        return {d.name: d.suggest(trial) for d in self.dimensions}


# ---- stage cache ---------------------------------------------------------------------------


class StageCache:
    """A bounded least-recently-used cache of stage outputs within one worker process.

    Keys are ``(stage, inputs, frame index)``, the inputs being the digest of the parameters
    up to that stage (or the stage's inputs themselves): an output is reused by every
    configuration whose inputs to that stage are the same.
    """

    def __init__(self, max_entries: int = 4096) -> None:
        self.max_entries = max_entries
        self._data: OrderedDict[tuple[str, Hashable, int], Any] = OrderedDict()
        self._lock = threading.Lock()  # a Dask worker may run several tasks in threads
        self.hits = 0
        self.misses = 0

    def get_or_compute(self, key: tuple[str, Hashable, int], compute: Callable[[], Any]) -> Any:
        with self._lock:
            if key in self._data:
                self.hits += 1
                self._data.move_to_end(key)
                return self._data[key]
            self.misses += 1
        value = compute()  # outside the lock: two threads may both compute; same value
        with self._lock:
            self._data[key] = value
            if len(self._data) > self.max_entries:
                self._data.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._data)

    def entries(self, stage: str) -> int:
        """How many outputs of ``stage`` the cache holds."""
        with self._lock:
            return sum(1 for k in self._data if k[0] == stage)


class NoCache(StageCache):
    """Recompute everything (the reference the cached path is checked and timed against)."""

    def get_or_compute(self, key: tuple[str, Hashable, int], compute: Callable[[], Any]) -> Any:
        self.misses += 1
        return compute()


# ---- what a sweep is made of ---------------------------------------------------------------


@dataclass(frozen=True)
class SweepData:
    """What every configuration is evaluated on: frames in time order, their camera, and
    the wall areas' truth of each pass (Lee's classifier; empty if the recording has none)."""

    camera: Camera
    frames: Sequence[Frame]
    areas: Sequence[WallAreas] = ()


class FrameSource(Protocol):
    """Where a worker gets its frames; ``key`` names them (file, frame subset) for the store."""

    @property
    def key(self) -> str: ...

    def load(self) -> SweepData: ...


@dataclass(frozen=True)
class InMemoryFrames:
    """Frames already in memory (tests, notebooks); pickled to each worker with each batch."""

    camera: Camera
    frames: tuple[Frame, ...]
    name: str = "in-memory"
    areas: tuple[WallAreas, ...] = ()

    @property
    def key(self) -> str:
        return f"{self.name}:{len(self.frames)}"

    def load(self) -> SweepData:
        return SweepData(self.camera, self.frames, self.areas)


class Evaluator(Protocol):
    """Computes the figures of one configuration over the frames, using the stage cache."""

    @property
    def name(self) -> str: ...  # what it computes (part of the store's context)

    def group_key(self, params: Any) -> str: ...  # configurations sharing it share caches

    def __call__(self, params: Any, data: SweepData, cache: StageCache) -> Figures: ...


class ResultStore(Protocol):
    """Finished configurations, by (context, configuration hash)."""

    def get(self, context: str, config: str) -> Figures | None: ...

    def put(
        self, context: str, config: str, params: Any, figures: Figures, seconds: float
    ) -> None: ...


@dataclass
class MemoryStore:
    """A store that forgets when the process ends (a sweep that need not resume)."""

    records: dict[tuple[str, str], Figures] = field(default_factory=dict)

    def get(self, context: str, config: str) -> Figures | None:
        return self.records.get((context, config))

    def put(self, context: str, config: str, params: Any, figures: Figures, seconds: float) -> None:
        self.records[(context, config)] = figures


def sweep_context(source: FrameSource, evaluator: Evaluator) -> str:
    """The part of a result's key that is not the configuration: which frames, which figures,
    computed by which code."""
    key = f"{source.key}\n{evaluator.name}\n{code_digest()}"
    return hashlib.sha256(key.encode()).hexdigest()[:16]


# ---- workers -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Batch:
    """Configurations evaluated together in one worker task."""

    source: FrameSource
    evaluator: Evaluator
    configs: tuple[tuple[str, Any], ...]  # (hash, params)
    cache_entries: int


@dataclass(frozen=True)
class Outcome:
    config: str
    figures: Figures
    seconds: float


# Per-process state of a worker: loaded frames and the stage cache, by source key. Kept
# across tasks (ProcessPoolExecutor and Dask workers reuse processes); at most two sources
# (a training and a held-out recording) stay loaded.
_LOADED: OrderedDict[str, tuple[SweepData, StageCache]] = OrderedDict()
_LOADING = threading.Lock()


def _worker_state(source: FrameSource, cache_entries: int) -> tuple[SweepData, StageCache]:
    key = source.key
    with _LOADING:
        if key not in _LOADED:
            data = source.load()
            _LOADED[key] = (data, StageCache(cache_entries or 5 * max(1, len(data.frames))))
            while len(_LOADED) > 2:
                _LOADED.popitem(last=False)
        _LOADED.move_to_end(key)
        return _LOADED[key]


def release_worker_state() -> None:
    """Drop this process's loaded frames and caches."""
    _LOADED.clear()


def evaluate(evaluator: Evaluator, params: Any, data: SweepData, cache: StageCache) -> Figures:
    """The figures of one configuration, with Python's cyclic garbage collector paused.

    Reference counting frees everything an evaluation drops (the detector and the figures
    make no reference cycles); what the collector would do is traverse, again and again,
    the many objects a warm stage cache keeps alive (about a tenth of a millisecond per
    configuration and frame). Cycles made meanwhile (e.g. by a tracker's tables) are
    collected once the collector is back, so memory holds at most one configuration's. The
    collector's state is restored."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        return evaluator(params, data, cache)
    finally:
        if enabled:
            gc.enable()


def run_batch(batch: Batch) -> list[Outcome]:
    """Evaluate a batch of configurations in this process (the unit of work of a sweep)."""
    data, cache = _worker_state(batch.source, batch.cache_entries)
    out = []
    for config, params in batch.configs:
        t0 = time.perf_counter()
        figures = evaluate(batch.evaluator, params, data, cache)
        out.append(Outcome(config, figures, time.perf_counter() - t0))
    return out


# ---- running a sweep -----------------------------------------------------------------------


@dataclass(frozen=True)
class Execution:
    """Where batches run: ``workers`` local processes (1: this process), or the Dask
    scheduler at ``scheduler`` (``tcp://HOST:PORT``). ``batch_size`` configurations go in one
    task; 1 (the default) stores each configuration the moment it is done, and costs little:
    workers keep their frames and caches from task to task."""

    workers: int = 1
    scheduler: str | None = None
    batch_size: int = 1
    progress: bool = True
    cache_entries: int = 0  # stage outputs a worker keeps; 0: five per frame (one a stage)
    worker_timeout_s: float = 30.0  # how long a Dask cluster may be without a worker

    def describe(self) -> str:
        if self.scheduler:
            return f"Dask cluster at {self.scheduler}"
        return f"{self.workers} local process{'es' if self.workers != 1 else ''}"


def _batches(todo: list[tuple[str, Any]], size: int) -> list[tuple[tuple[str, Any], ...]]:
    return [tuple(todo[i : i + size]) for i in range(0, len(todo), size)]


# Local worker pools, kept for the life of this process: workers start once and keep their
# loaded frames and stage caches across the sweeps of one run (e.g. the levels of the
# papers' choices). (joblib's reusable loky pool does the same but restarts a worker whose
# memory grows by 300 MB, which is what a warm stage cache does.)
_POOLS: dict[int, ProcessPoolExecutor] = {}


def _pool(workers: int) -> ProcessPoolExecutor:
    if workers not in _POOLS:
        # spawn: no inherited threads or locks (OpenCV, tqdm) in the workers
        context = multiprocessing.get_context("spawn")
        _POOLS[workers] = ProcessPoolExecutor(
            workers, mp_context=context, initializer=leave_interrupts_to_parent
        )
    return _POOLS[workers]


def shutdown_workers() -> None:
    """Stop this process's local worker pools (they otherwise live until it exits)."""
    while _POOLS:
        _POOLS.popitem()[1].shutdown(cancel_futures=True)


def _run_local(batches: list[Batch], workers: int) -> Iterator[list[Outcome]]:
    if workers <= 1:
        for b in batches:
            yield run_batch(b)
        return
    pool = _pool(workers)
    pending: set[Future[list[Outcome]]] = {pool.submit(run_batch, b) for b in batches}
    try:
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                yield f.result()
    except BrokenProcessPool:
        _POOLS.pop(workers, None)  # a worker died (killed, out of memory): start afresh next time
        raise
    finally:
        for f in pending:
            f.cancel()


def _run_dask(batches: list[Batch], execution: Execution) -> Iterator[list[Outcome]]:
    yield from run_on_dask(
        run_batch, batches, execution.scheduler or "", execution.worker_timeout_s,
        "the configurations that finished are stored: rerun to go on",
    )  # fmt: skip


def _client(client_type: Any, scheduler: str, patience: float) -> Any:
    """A client of the scheduler at ``scheduler``, or a clear error within ``patience``: a
    listener that accepts but never speaks Dask's protocol would hold the client's handshake
    for ever, so the connection is made in a thread that is given up on."""
    made: dict[str, Any] = {}

    def connect() -> None:
        try:
            made["client"] = client_type(scheduler, timeout=f"{patience}s")
        except BaseException as exc:  # handed to the caller below
            made["error"] = exc

    thread = threading.Thread(target=connect, daemon=True, name="dask-connect")
    thread.start()
    thread.join(patience + 2.0)
    if "client" in made:
        return made["client"]
    why = f" ({made['error']})" if "error" in made else ""
    raise DoorbenchError(
        f"cannot reach a Dask scheduler at {scheduler} within {patience:g} s{why}; is it a "
        "Dask scheduler's address (tcp://HOST:PORT)?"
    )


def run_on_dask(
    function: Callable[[Any], Any], tasks: Sequence[Any], scheduler: str, patience: float,
    kept: str,
) -> Iterator[Any]:
    """``function`` of each task on the Dask cluster at ``scheduler``, yielded as each
    finishes: an address that answers but is no Dask scheduler, a cluster with no workers,
    or one whose workers are all lost is a clear error within ``patience`` seconds, never a
    silent wait; a lost worker's tasks are retried on the others (Dask's own retry).
    ``kept`` says what the caller keeps of what finished, in those errors."""
    from distributed import Client, wait
    from distributed.scheduler import KilledWorker

    client = _client(Client, scheduler, patience)
    with client:
        try:
            client.wait_for_workers(1, timeout=patience)
        except TimeoutError as exc:
            raise DoorbenchError(
                f"the Dask scheduler at {scheduler} has no workers (none joined within "
                f"{patience:g} s); start some with `dask worker {scheduler}`"
            ) from exc
        pending = set(client.map(function, tasks, pure=False))
        workerless_since: float | None = None
        try:
            while pending:
                try:
                    done, pending = wait(list(pending), timeout=1.0, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = set()
                for f in done:
                    try:
                        yield f.result()
                    except KilledWorker as exc:
                        raise DoorbenchError(
                            f"Dask workers at {scheduler} died running a task ({exc}); {kept}"
                        ) from exc
                if done or client.scheduler_info().get("workers"):
                    workerless_since = None
                    continue
                workerless_since = workerless_since or time.monotonic()
                if time.monotonic() - workerless_since > patience:
                    raise DoorbenchError(
                        f"every worker of the Dask scheduler at {scheduler} is gone, "
                        f"{len(pending)} task(s) unfinished; {kept}"
                    )
        finally:
            client.cancel(list(pending))


def missing(
    configs: Sequence[Any], source: FrameSource, evaluator: Evaluator, store: ResultStore
) -> int:
    """How many distinct configurations ``store`` does not hold yet for these frames."""
    context = sweep_context(source, evaluator)
    return len({h for h in map(config_hash, configs) if store.get(context, h) is None})


def run_sweep(
    configs: Sequence[Any],
    source: FrameSource,
    evaluator: Evaluator,
    store: ResultStore,
    execution: Execution = Execution(),
    desc: str = "configurations",
) -> list[Figures]:
    """Figures of every configuration, in order, computing only those not in ``store``.

    Each finished batch is put in the store before the next is awaited, so a killed sweep
    keeps all it finished. Results do not depend on the number of workers: each
    configuration is computed on its own; caches only return what recomputing would.
    """
    context = sweep_context(source, evaluator)
    hashes = [config_hash(p) for p in configs]
    todo: dict[str, Any] = {}
    for h, p in zip(hashes, configs, strict=True):
        if h not in todo and store.get(context, h) is None:
            todo[h] = p
    ordered = sorted(todo.items(), key=lambda hp: evaluator.group_key(hp[1]))
    size, entries = max(1, execution.batch_size), execution.cache_entries
    batches = [Batch(source, evaluator, c, entries) for c in _batches(ordered, size)]
    unique = len(set(hashes))
    bar = tqdm(
        total=unique,
        initial=unique - len(ordered),
        desc=desc,
        unit="config",
        disable=None if execution.progress else True,
        dynamic_ncols=True,
    )
    with bar:
        results: Iterable[list[Outcome]] = (
            _run_dask(batches, execution)
            if execution.scheduler
            else _run_local(batches, execution.workers)
        )
        for outcomes in results:
            for o in outcomes:
                store.put(context, o.config, todo[o.config], o.figures, o.seconds)
            bar.update(len(outcomes))
    out = []
    for h in hashes:
        figures = store.get(context, h)
        if figures is None:  # a store that loses what it was given is a bug, not bad input
            raise RuntimeError(f"configuration {h[:12]} missing from the store after the sweep")
        out.append(figures)
    return out
