"""Wall time of ``doorbench eval``'s frame work (detection with the three extractors, door
state, matching, tracking, metrics) with 1 and with 2 worker processes, measured in one run.
Goal (issue 5): the 1000-frame default dataset in at most 60 s on 2 cores. The report's
figures and the other parts' sections (Bayes, papers' choices) are not included."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from doorbench.benchmarks import BenchRow
from doorbench.config import Params
from doorbench.data.reader import open_recording
from doorbench.data.writer import RecordingWriter
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.summary import summarise


def _subset(recording: Path, frames: int, out: Path) -> Path:
    """The first ``frames`` frames of a recording, written to ``out``."""
    rec = open_recording(recording)
    with RecordingWriter(out, rec.camera, rec.description, image_format="png") as w:
        for f in rec.frames(list(range(min(frames, len(rec))))):
            w.write_frame(f)
    return out


def run(recording: Path, frames: int = 0, **_: object) -> list[BenchRow]:
    """``frames`` > 0 measures on the first ``frames`` frames (a copy); 0 on all of them."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        path = _subset(recording, frames, Path(tmp) / "subset.mcap") if frames else recording
        n = len(open_recording(path))
        seconds = {}
        for workers in (1, 2):
            start = time.perf_counter()
            summarise(run_dataset(path, Params(), workers=workers, progress=False))
            seconds[workers] = time.perf_counter() - start
            rate = f"{n / seconds[workers]:.1f} frames/s"
            what = f"eval {n} frames, {workers} worker(s)"
            rows.append(BenchRow("evaluate", what, seconds[workers], "s", rate))
        rows.append(BenchRow("evaluate", "speed-up 2 workers vs 1", seconds[1] / seconds[2], "x"))
        projected = seconds[2] / n * 1000
        rows.append(BenchRow("evaluate", "projected 1000 frames, 2 workers", projected, "s",
                             "goal <= 60 s"))  # fmt: skip
    return rows
