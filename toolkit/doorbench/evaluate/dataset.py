"""Run the detector over a whole recording and gather tidy tables (design notes, Metrics).

Frames are processed in parallel by worker processes; each opens the recording itself and
reads its own slice of frame indices (``Recording.frames(indices)``), so no image crosses a
process boundary. Every frame is detected with the three line extractors (the paper's split
approach, LSD and Hough, Posada §2.2) with *all* patterns a–j enabled; which patterns the
configuration enables is kept as a flag, so the configured run is the all-pattern run
filtered (the detector tries patterns in priority order and a–h come before i and j, so
leaving out i and j does not change what a–h find). Results are put back in frame order, so
every number is the same whatever the number of workers. Workers are forked (so scripts
and notebooks need no ``__main__`` guard) while OpenCV is set to one thread, so each worker
runs it single-threaded: the parallelism is the processes, not oversubscribed threads.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import pandas as pd
from tqdm import tqdm

from doorbench.camera import OmniCamera
from doorbench.data.reader import Recording, open_recording
from doorbench.detect.pipeline import detect
from doorbench.evaluate.tables import (
    EXTRACTORS,
    FrameResult,
    detections_table,
    frames_table,
    labels_table,
    matches_table,
)
from doorbench.records import PATTERNS, Detection, Frame
from doorbench.track.state import door_state

if TYPE_CHECKING:
    from doorbench.config import Params
CHUNK = 16  # frames per task: small enough for a lively progress bar, large enough to amortise


@dataclass
class DatasetResult:
    """All frame results in frame order, with the tables built from them."""

    recording: str
    camera: OmniCamera
    description: dict[str, str]
    params: Params
    frames: list[FrameResult]
    topics: dict[str, int] = field(default_factory=dict)  # message count per topic
    damage: tuple[str, ...] = ()  # the reader's account of what was lost or skipped

    @property
    def enabled(self) -> str:
        return self.params.detector.patterns.patterns_enabled

    def frames_table(self) -> pd.DataFrame:
        return frames_table(self.frames)

    def labels_table(self) -> pd.DataFrame:
        return labels_table(self.frames)

    def detections_table(self) -> pd.DataFrame:
        return detections_table(self.frames, self.enabled)

    def matches_table(self) -> pd.DataFrame:
        return matches_table(self.frames, self.enabled, self.params.match)


# ---- per-frame work (runs in the workers) ---------------------------------------------------
def detect_frame(frame: Frame, camera: OmniCamera, params: Params) -> FrameResult:
    """Detections of one frame with every extractor, all patterns enabled."""

    everything = dataclasses.replace(params.detector.patterns, patterns_enabled=PATTERNS)
    found: dict[str, tuple[Detection, ...]] = {}
    for extractor in EXTRACTORS:
        p = dataclasses.replace(params.detector, extractor=extractor, patterns=everything)
        found[extractor] = tuple(detect(frame.image, camera, p))
    enabled = params.detector.patterns.patterns_enabled
    states = tuple(
        door_state(frame.image, camera, d, frame.scan, params.state)[0]
        if d.pattern in enabled and all(d.post_present)
        else ""
        for d in found["split"]
    )
    return FrameResult(
        index=frame.index,
        stamp_ns=frame.stamp_ns,
        labels=frame.labels,
        odom=frame.odom.pose if frame.odom is not None else None,
        ground_truth=frame.ground_truth,
        has_scan=frame.scan is not None,
        flags=tuple(frame.flags),
        detections=found,
        states=states,
    )


_worker: dict[str, Any] = {}


def _open(path: str, labels: str | None, camera: OmniCamera | None) -> Recording:
    return open_recording(Path(path), labels=Path(labels) if labels else None, camera=camera)


def _init_worker(path: str, labels: str | None, camera: OmniCamera | None, params: Params) -> None:
    rec = _open(path, labels, camera)
    _worker.update(recording=rec, camera=rec.camera, params=params)


def _run_chunk(indices: Sequence[int]) -> tuple[list[FrameResult], list[str]]:
    """Frame results of a slice of indices, and the frames of it the reader skipped (why)."""
    rec, camera, params = _worker["recording"], _worker["camera"], _worker["params"]
    results = [detect_frame(f, camera, params) for f in rec.frames(list(indices))]
    wanted = set(indices)
    skipped = [
        f"skipped frame {s.index} (stamp {s.stamp_ns} ns, {s.topic}): {s.reason}"
        for s in rec.skipped
        if s.index in wanted
    ]
    return results, skipped


def _chunks(n: int, size: int) -> list[list[int]]:
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def run_dataset(
    recording_path: str | Path,
    params: Params,
    labels: str | Path | None = None,
    workers: int = 2,
    progress: bool = True,
    camera: OmniCamera | None = None,
) -> DatasetResult:
    """Detect every frame of a recording with ``workers`` processes (1: in this process)."""
    path, lab = str(recording_path), (str(labels) if labels else None)
    rec = _open(path, lab, camera)
    n = len(rec)
    bar = tqdm(total=n, desc="detect", unit="frame", disable=not progress, leave=False)
    chunks = _chunks(n, CHUNK)
    if workers <= 1:
        _init_worker(path, lab, camera, params)
        results, skipped = _collect(map(_run_chunk, chunks), bar)
    else:
        threads = cv2.getNumThreads()
        cv2.setNumThreads(1)  # inherited by the forked workers
        try:
            with ProcessPoolExecutor(
                max_workers=workers,
                mp_context=multiprocessing.get_context("fork"),
                initializer=_init_worker,
                initargs=(path, lab, camera, params),
            ) as pool:
                results, skipped = _collect(pool.map(_run_chunk, chunks), bar)
        finally:
            cv2.setNumThreads(threads)
    bar.close()
    results.sort(key=lambda r: r.index)
    lost = rec.damage.lines() if rec.damage.damaged else []
    damage = tuple(line for line in lost if not line.startswith("skipped frame")) + tuple(skipped)
    return DatasetResult(
        recording=path,
        camera=rec.camera,
        description=dict(rec.description),
        params=params,
        frames=results,
        topics=dict(rec.topic_counts()),
        damage=damage,
    )


def _collect(
    parts: Iterable[tuple[list[FrameResult], list[str]]], bar: tqdm
) -> tuple[list[FrameResult], list[str]]:
    out: list[FrameResult] = []
    skipped: list[str] = []
    for part, lost in parts:
        out.extend(part)
        skipped.extend(lost)
        bar.update(len(part))
    return out, skipped
