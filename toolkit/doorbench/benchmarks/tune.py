"""Speed of tuning by reuse (``doorbench bench --only tune``).

Measured in one run, on ``frames`` frames of the recording, over configurations that vary
only line and pattern parameters (the case the cache is for):

- the detector's upstream half (edges, linked contours) and downstream half per frame;
- one configuration on one frame through the sweep's cached path (downstream + matching),
  evaluated as a worker does (``sweep.evaluate``), and recomputing everything (upstream
  too): their ratio is the speed-up of reuse;
- a real sweep on 2 local worker processes (start-up, loading and all), ``sweep_configs``
  configurations over the same frames, its wall time and that rate scaled to the goal, 1000
  configurations over 1000 frames on 2 cores (<= 5 min; ``doorbench bench --frames 1000
  --sweep-configs 1000`` measures the goal itself);
- the projection to the goal from the cached per-(configuration, frame) cost, plus each
  worker's upstream pass.

Single-process timings are the best of three rounds (the machines are shared).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterable

from doorbench.benchmarks import BenchRow
from doorbench.config import Params
from doorbench.data.spec import RecordingSpec
from doorbench.tune.store import RecordingFrames
from doorbench.tune.sweep import (
    Execution,
    MemoryStore,
    NoCache,
    SearchSpace,
    StageCache,
    apply,
    evaluate,
    frame_blocks,
    run_sweep,
    shutdown_workers,
)
from doorbench.tune.tuning import DoorbenchEvaluator

SPACE = {  # line and pattern parameters only (Posada §2.2, §2.3)
    "detector.lines.split_tolerance": {"uniform": [1.0, 3.0]},
    "detector.lines.vertical_max_deg": {"uniform": [8.0, 25.0]},
    "detector.lines.horizontal_min_deg": {"uniform": [35.0, 60.0]},
    "detector.lines.merge_gap_ratio": {"uniform": [0.1, 1.0]},
    "detector.patterns.patterns_enabled": {"choice": ["abcdefgh", "abcdefghij"]},
}
PATTERNS_ONLY = {  # recognition only (Posada §2.3): the line stage is reused as well
    "detector.patterns.patterns_enabled": {"choice": ["abcdefgh", "abcdefghij"]},
    "detector.patterns.min_post_length": {"uniform": [0.05, 0.12]},
}
GOAL_S = 300.0  # 1000 configurations x 1000 frames on 2 cores


REPEATS = 3  # each timing is the best of this many rounds (the machine is shared and noisy)


def _clock(calls: Callable[[], Iterable[object]]) -> float:
    """Seconds to run the calls ``calls()`` yields, keeping none of their results (a list of
    them all would cost the timed code garbage-collection time)."""
    t0 = time.perf_counter()
    deque(calls(), maxlen=0)
    return time.perf_counter() - t0


def _best(round_seconds: Callable[[], float], pairs: int) -> float:
    """Best of ``REPEATS`` rounds (each returns the seconds it timed), per pair."""
    return min(round_seconds() for _ in range(REPEATS)) / pairs


def _verdict(seconds: float) -> str:
    return "met" if seconds <= GOAL_S else "not met"


def run(
    spec: RecordingSpec, frames: int = 200, configs: int = 12, sweep_configs: int = 40
) -> list[BenchRow]:
    from doorbench.detect.pipeline import downstream, upstream

    indices = frame_blocks(len(spec.open()), frames)
    source = RecordingFrames(spec, indices)
    data = source.load()
    n = len(data.frames)
    base = Params()
    space = SearchSpace.from_mapping(SPACE, base=base)
    cfgs = [apply(base, a) for a in space.sample(configs, seed=1)]
    only = [apply(base, a) for a in SearchSpace.from_mapping(PATTERNS_ONLY).sample(configs, 3)]
    evaluator = DoorbenchEvaluator()
    camera, det = data.camera, base.detector
    contours = [upstream(f.image, camera, det)[1] for f in data.frames]

    def warm() -> StageCache:
        """A cache holding every frame's upstream and the paper's lines (not timed)."""
        cache = StageCache(8 * n)
        evaluator(base, data, cache)
        return cache

    def sweep_round(configs: list[Params], make_cache: Callable[[], StageCache]) -> float:
        cache = make_cache()
        return _clock(lambda: (evaluate(evaluator, p, data, cache) for p in configs))

    t_up = _best(lambda: _clock(lambda: (upstream(f.image, camera, det) for f in data.frames)), n)
    t_down = _best(
        lambda: _clock(lambda: (downstream(c, camera, p.detector) for p in cfgs for c in contours)),
        len(cfgs) * n,
    )
    t_cached = _best(lambda: sweep_round(cfgs, warm), len(cfgs) * n)
    t_patterns = _best(lambda: sweep_round(only, warm), len(only) * n)
    t_fresh = _best(lambda: sweep_round(cfgs[:3], NoCache), 3 * n)

    many = [apply(base, a) for a in space.sample(sweep_configs, seed=2)]
    shutdown_workers()  # a pool an earlier part left running would hide the start-up
    t0 = time.perf_counter()
    run_sweep(many, source, evaluator, MemoryStore(), Execution(workers=2, progress=False))
    t_sweep = time.perf_counter() - t0
    shutdown_workers()

    projected = 1000 * 1000 * t_cached / 2 + 1000 * t_up
    scaled = t_sweep * 1000 * 1000 / (len(many) * n)
    full = len(many) * n >= 1000 * 1000
    note = f"{n} frames, configurations varying lines and patterns only"
    return [
        BenchRow("tune", "upstream (edges, contours) per frame", t_up * 1e3, "ms", note),
        BenchRow("tune", "downstream (lines, patterns) per frame", t_down * 1e3, "ms",
                 "the detector alone, same configurations; the goal needs about 0.6 ms"),
        BenchRow("tune", "cached: one configuration on one frame", t_cached * 1e3, "ms",
                 "downstream + matching + figures, upstream from the cache"),
        BenchRow("tune", "tuning's own cost per (configuration, frame)",
                 (t_cached - t_down) * 1e3, "ms", "cached minus the detector's downstream"),
        BenchRow("tune", "cached, only pattern parameters vary", t_patterns * 1e3, "ms",
                 "recognition + matching, lines from the cache too"),
        BenchRow("tune", "recomputed: one configuration on one frame", t_fresh * 1e3, "ms",
                 "everything from the image"),
        BenchRow("tune", "speed-up of reuse", t_fresh / t_cached, "x", "recomputed / cached"),
        BenchRow("tune", f"sweep of {len(many)} configurations x {n} frames, 2 processes",
                 t_sweep, "s", f"{len(many) * n / t_sweep:.0f} (configuration, frame)/s, wall, "
                 "start-up and loading included"),
        BenchRow("tune", "1000 configs x 1000 frames at that sweep's rate", scaled / 60, "min",
                 f"measured: goal {GOAL_S / 60:.0f} min {_verdict(scaled)}" if full else
                 "scaled from the sweep above, its start-up counted in full; measure it "
                 "directly with --frames 1000 --sweep-configs 1000"),
        BenchRow("tune", "projected 1000 configs x 1000 frames, 2 cores", projected / 60, "min",
                 f"from the cached cost above; goal {GOAL_S / 60:.0f} min {_verdict(projected)}"),
    ]  # fmt: skip
