"""Reading speed of a recording: scan (CRC of every chunk), full read with image decode, and
worker-style subset reads, measured in one run."""

from __future__ import annotations

import time
from typing import Any

from doorbench.benchmarks import BenchRow
from doorbench.data.messages import typestore
from doorbench.data.spec import RecordingSpec


def _timed(fn: Any) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def run(spec: RecordingSpec, **kw: Any) -> list[BenchRow]:
    typestore()  # built once per process (~0.2 s); not part of reading
    rec, t_open = _timed(lambda: spec.open())
    _, t_trusted = _timed(lambda: spec.open(verify=False))
    n, t_full = _timed(lambda: sum(1 for _ in rec.frames()))
    step = max(len(rec) // 20, 1)
    spread = list(range(0, len(rec), step))[:20]
    m, t_spread = _timed(lambda: sum(1 for _ in rec.frames(spread)))
    half, t_half = _timed(lambda: sum(1 for _ in rec.frames(range(len(rec) // 2))))
    size_mb = spec.path.stat().st_size / 1e6
    per_frame = t_full / max(n, 1)
    return [
        BenchRow(
            "data",
            "open: scan + CRC of every chunk",
            size_mb / t_open,
            "MB/s",
            f"{size_mb:.1f} MB, {rec.kind}",
        ),
        BenchRow(
            "data",
            "open trusting the summary (worker) / verified open, time",
            t_trusted / t_open,
            "ratio",
            "no chunk decompressed until read",
        ),
        BenchRow("data", "read + decode all frames", n / t_full, "frames/s", f"{n} frames"),
        BenchRow(
            "data",
            "contiguous half (a worker's share) / full read, time",
            t_half / t_full,
            "ratio",
            f"{half} frames; ideal 0.5",
        ),
        BenchRow(
            "data",
            "20 scattered frames, time per frame / full read's",
            t_spread / max(m, 1) / per_frame,
            "ratio",
            "each scattered frame costs its chunk (~1 MiB) and neighbours",
        ),
    ]
