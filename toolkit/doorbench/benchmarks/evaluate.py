"""Wall time of the whole ``doorbench eval`` (detection with the three extractors, door
state, the Bayes areas, matching, tracking, metrics, every report section, the HTML and PDF
reports) with 1 and with 2 worker processes, each into a fresh output folder, so the
papers'-choices section runs its reduced sweep unless ``make tune``'s store is complete.
Goal (issue 5): the 1000-frame default dataset in at most 60 s on 2 cores, and metrics.json
identical for 1 and 2 workers (checked here too)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from doorbench.benchmarks import BenchRow
from doorbench.config import Params
from doorbench.data.spec import RecordingSpec
from doorbench.data.writer import RecordingWriter
from doorbench.evaluation import evaluate


def subset(spec: RecordingSpec, frames: int, out: Path) -> RecordingSpec:
    """The first ``frames`` frames of a recording, written to ``out`` (default topics)."""
    rec = spec.open()
    with RecordingWriter(out, rec.camera, rec.description, image_format="png") as w:
        for f in rec.frames(list(range(min(frames, len(rec))))):
            w.write_frame(f)
    return RecordingSpec(out)


def run(spec: RecordingSpec, frames: int = 0, **_: object) -> list[BenchRow]:
    """``frames`` > 0 measures on the first ``frames`` frames (a copy); 0 on all of them."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        part = subset(spec, frames, Path(tmp) / "subset.mcap") if frames else spec
        n = len(part.open())
        seconds, metrics, per_frame = {}, {}, {}
        for workers in (1, 2):
            out = Path(tmp) / f"out{workers}"
            start = time.perf_counter()
            ev = evaluate(part, out, Params(), workers=workers, progress=False)
            seconds[workers] = time.perf_counter() - start
            metrics[workers] = (out / "metrics.json").read_bytes()
            per_frame[workers] = ev.seconds["detection and metrics"]
            rate = f"{n / seconds[workers]:.1f} frames/s"
            what = f"eval {n} frames, {workers} worker(s)"
            rows.append(BenchRow("evaluate", what, seconds[workers], "s", rate))
            for step, s in ev.seconds.items():
                rows.append(BenchRow("evaluate", f"  {step}, {workers} worker(s)", s, "s"))
        rows.append(BenchRow("evaluate", "speed-up 2 workers vs 1", seconds[1] / seconds[2], "x"))
        # detection and metrics grow with the frames; the sections (a reduced sweep of a
        # fixed number of frames, a few example frames) and the reports hardly do
        projected = per_frame[2] / n * 1000 + (seconds[2] - per_frame[2])
        rows.append(BenchRow("evaluate", "projected 1000 frames, 2 workers", projected, "s",
                             "goal <= 60 s; frame work scaled, the rest as measured"))  # fmt: skip
        same = metrics[1] == metrics[2]
        rows.append(BenchRow("evaluate", "metrics.json identical, 1 and 2 workers", float(same),
                             "", "yes" if same else "NO"))  # fmt: skip
    return rows
