"""Peak memory of ``doorbench eval`` against the number of frames: the same recording's
first N and 2N frames, each evaluated in a fresh process (one worker, so the peak is one
process's), and the growth per frame between the two. Goal (benchmark issue): at most
5 KB a frame of growth, so an hour of a robot at 10 Hz fits in memory."""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from doorbench.benchmarks import BenchRow
from doorbench.benchmarks.evaluate import subset
from doorbench.data.spec import RecordingSpec


def _peak_kb(spec: RecordingSpec, out: Path) -> int:
    """Peak resident memory (KB) of an eval of ``spec`` in a new process."""
    cmd = [sys.executable, "-m", "doorbench", "eval", str(spec.path), "--out", str(out),
           "--workers", "1", "--no-progress", "--reduced-sweep"]  # fmt: skip
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if after <= before:  # ru_maxrss of children is the largest child so far: start low first
        raise RuntimeError("memory bench: measure the smaller run first")
    return after


def run(spec: RecordingSpec, frames: int = 200, **_: object) -> list[BenchRow]:
    """``frames`` and twice as many (capped by the recording)."""
    n_all = len(spec.open())
    small, large = min(frames, n_all // 2), min(2 * frames, n_all)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        peaks = {}
        for n in (small, large):
            part = subset(spec, n, Path(tmp) / f"first{n}.mcap")
            peaks[n] = _peak_kb(part, Path(tmp) / f"out{n}")
            rows.append(BenchRow("memory", f"eval peak RSS, {n} frames", peaks[n] / 1024, "MB"))
        growth = (peaks[large] - peaks[small]) / max(large - small, 1)
        rows.append(BenchRow("memory", "growth per frame", growth, "KB", "goal <= 5 KB"))
    return rows
