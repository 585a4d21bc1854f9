"""Speed of tuning by reuse (``doorbench bench --only tune``).

Measured in one run, on ``frames`` frames of the recording, over configurations that vary
only line and pattern parameters (the case the cache is for):

- the detector's upstream half (edges, linked contours) and downstream half per frame;
- one configuration on one frame through the sweep's cached path (downstream + matching),
  and recomputing everything (upstream too): their ratio is the speed-up of reuse;
- a real sweep on 2 local worker processes (start-up, loading and all), in configurations
  per second;
- the projection to the goal, 1000 configurations over 1000 frames on 2 cores (<= 5 min),
  from the cached per-(configuration, frame) cost, plus each worker's upstream pass.
"""

from __future__ import annotations

import time
from pathlib import Path

from doorbench.benchmarks import BenchRow
from doorbench.config import Params
from doorbench.data.sweep_store import RecordingFrames
from doorbench.evaluate.sweep import (
    Execution,
    MemoryStore,
    NoCache,
    SearchSpace,
    StageCache,
    apply,
    frame_blocks,
    release_worker_state,
    run_sweep,
)
from doorbench.evaluate.tuning import DoorbenchEvaluator

SPACE = {  # line and pattern parameters only (Posada §2.2, §2.3)
    "detector.lines.split_tolerance": {"uniform": [1.0, 3.0]},
    "detector.lines.vertical_max_deg": {"uniform": [8.0, 25.0]},
    "detector.lines.horizontal_min_deg": {"uniform": [35.0, 60.0]},
    "detector.lines.merge_gap_ratio": {"uniform": [0.1, 1.0]},
    "detector.patterns.patterns_enabled": {"choice": ["abcdefgh", "abcdefghij"]},
}
GOAL_S = 300.0  # 1000 configurations x 1000 frames on 2 cores


def run(
    recording: Path, frames: int = 200, configs: int = 24, sweep_configs: int = 40
) -> list[BenchRow]:
    from doorbench.data.reader import open_recording
    from doorbench.detect.pipeline import downstream, upstream

    indices = frame_blocks(len(open_recording(recording)), frames)
    source = RecordingFrames(Path(recording), indices)
    data = source.load()
    n = len(data.frames)
    base = Params()
    space = SearchSpace.from_mapping(SPACE, base=base)
    cfgs = [apply(base, a) for a in space.sample(configs, seed=1)]
    evaluator = DoorbenchEvaluator()
    camera, det = data.camera, base.detector
    # (the cached path below also reuses a configuration's lines when only patterns change)

    t0 = time.perf_counter()
    contours = [upstream(f.image, camera, det)[1] for f in data.frames]
    t_up = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    for p in cfgs:
        for c in contours:
            downstream(c, camera, p.detector)
    t_down = (time.perf_counter() - t0) / (len(cfgs) * n)

    cache = StageCache(8 * n)
    evaluator(base, data, cache)  # warm: upstream of every frame in the cache
    t0 = time.perf_counter()
    for p in cfgs:
        evaluator(p, data, cache)
    t_cached = (time.perf_counter() - t0) / (len(cfgs) * n)
    few = cfgs[:3]
    t0 = time.perf_counter()
    for p in few:
        evaluator(p, data, NoCache())
    t_fresh = (time.perf_counter() - t0) / (len(few) * n)

    release_worker_state()
    many = [apply(base, a) for a in space.sample(sweep_configs, seed=2)]
    t0 = time.perf_counter()
    run_sweep(many, source, evaluator, MemoryStore(), Execution(workers=2, progress=False))
    t_sweep = time.perf_counter() - t0

    projected = 1000 * 1000 * t_cached / 2 + 1000 * t_up
    note = f"{n} frames, configurations varying lines and patterns only"
    return [
        BenchRow("tune", "upstream (edges, contours) per frame", t_up * 1e3, "ms", note),
        BenchRow("tune", "downstream (lines, patterns) per frame", t_down * 1e3, "ms",
                 "the detector alone, same configurations; the goal needs about 0.6 ms"),
        BenchRow("tune", "cached: one configuration on one frame", t_cached * 1e3, "ms",
                 "downstream + matching + figures, upstream from the cache"),
        BenchRow("tune", "tuning's own cost per (configuration, frame)",
                 (t_cached - t_down) * 1e3, "ms", "cached minus the detector's downstream"),
        BenchRow("tune", "recomputed: one configuration on one frame", t_fresh * 1e3, "ms",
                 "everything from the image"),
        BenchRow("tune", "speed-up of reuse", t_fresh / t_cached, "x", "recomputed / cached"),
        BenchRow("tune", f"sweep of {len(many)} configurations, 2 processes",
                 len(many) / t_sweep, "config/s",
                 f"{len(many) * n / t_sweep:.0f} (configuration, frame)/s incl. start-up"),
        BenchRow("tune", "projected 1000 configs x 1000 frames, 2 cores", projected / 60, "min",
                 f"goal {GOAL_S / 60:.0f} min: {'met' if projected <= GOAL_S else 'not met'}"),
    ]  # fmt: skip
