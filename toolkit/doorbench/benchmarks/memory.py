"""Peak memory of ``doorbench eval`` against the number of frames: N and 10 N frames of the
same recording (repeated when it is shorter, :func:`repeated`), each evaluated in a fresh
process (one worker, so the peak is one process's), and the growth per frame between the
two. Goal (benchmark issue, item 4): at most 5 KB a frame of growth, so an hour of a robot
at 10 Hz fits in memory."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import tempfile
from pathlib import Path

from doorbench.benchmarks import BenchRow
from doorbench.data.spec import RecordingSpec
from doorbench.data.writer import RecordingWriter
from doorbench.records import Frame

# run in a fresh interpreter: its children's peak is then the one eval's (ru_maxrss in KB)
_MEASURE = (
    "import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
    "stdout=subprocess.DEVNULL); print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
)


def repeated(spec: RecordingSpec, frames: int, out: Path) -> RecordingSpec:
    """A recording of ``frames`` frames written to ``out``: the source's first frames, or
    all of them again and again. Each repeat k > 0 is a new visit of the same places: its
    stamps shifted on by k times the recording's length, its sequences named ``NAME~k``
    (so it is tracked and scored as runs of its own) with the wall-area truth copied under
    those names; every frame keeps its own labels, so the labels stay true."""
    rec = spec.open()
    n = len(rec)
    stamps = rec.image_stamps()
    period = (stamps[-1] - stamps[0]) // max(n - 1, 1)
    length = stamps[-1] - stamps[0] + period
    areas = list(rec.areas()) if rec.has_topic(rec.topics.areas) else []
    description = dict(rec.description) | {"frames": str(frames)}
    with RecordingWriter(out, rec.camera, description) as w:
        written, k = 0, 0
        while written < frames:
            shift = k * length
            for a in areas:
                seq = _visit(a.sequence, k)
                w.write_areas(dataclasses.replace(a, sequence=seq, stamp_ns=a.stamp_ns + shift))
            for f in rec.frames(list(range(min(n, frames - written)))):
                w.write_frame(_shifted(f, shift, k))
                written += 1
            k += 1
    return RecordingSpec(out)


def _visit(sequence: str, k: int) -> str:
    return sequence if k == 0 else f"{sequence}~{k}"


def _shifted(f: Frame, shift: int, k: int) -> Frame:
    """The frame of repeat ``k``: every stamp ``shift`` ns later, its sequence renamed."""
    labels, odom, scan = f.labels, f.odom, f.scan
    if labels is not None:
        labels = dataclasses.replace(labels, sequence=_visit(labels.sequence, k))
    if odom is not None:
        odom = dataclasses.replace(odom, stamp_ns=odom.stamp_ns + shift)
    if scan is not None:
        scan = dataclasses.replace(scan, stamp_ns=scan.stamp_ns + shift)
    return dataclasses.replace(f, stamp_ns=f.stamp_ns + shift, labels=labels, odom=odom, scan=scan)


def peak_kb(spec: RecordingSpec, out: Path) -> int:
    """Peak resident memory (KB) of ``doorbench eval`` of ``spec`` in a new process."""
    cmd = [sys.executable, "-m", "doorbench", "eval", str(spec.path), "--out", str(out),
           "--workers", "1", "--no-progress", "--reduced-sweep"]  # fmt: skip
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, *cmd], check=True, stdout=subprocess.PIPE, text=True
    )
    return int(done.stdout.split()[-1])


def run(spec: RecordingSpec, frames: int = 200, **_: object) -> list[BenchRow]:
    """``frames`` and ten times as many."""
    small, large = frames, 10 * frames
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        peaks = {}
        for n in (small, large):
            part = repeated(spec, n, Path(tmp) / f"frames{n}.mcap")
            peaks[n] = peak_kb(part, Path(tmp) / f"out{n}")
            rows.append(BenchRow("memory", f"eval peak RSS, {n} frames", peaks[n] / 1024, "MB"))
        growth = (peaks[large] - peaks[small]) / (large - small)
        rows.append(BenchRow("memory", "growth per frame", growth, "KB", "goal <= 5 KB"))
    return rows
