"""Run the detector over a whole recording and gather tidy tables (design notes, Metrics).

Frames are processed in parallel by worker processes; each opens the recording itself and
reads its own slice of frame indices (``Recording.frames(indices)``), so no image crosses a
process boundary. Every frame is detected by every registered detector
(:mod:`doorbench.detect.registry`: Posada's with the paper's split approach, LSD and Hough,
§2.2, and any other) with *all* patterns a–j enabled; which patterns the
configuration enables is kept as a flag, so the configured run is the all-pattern run
filtered (the detector tries patterns in priority order and a–h come before i and j, so
leaving out i and j does not change what a–h find). The frame is made grey once for all of
it. When the recording has wall-area truth, the workers also observe the frame's wall areas
for Lee's classifier (:func:`doorbench.bayes.experiment.observe`) from the vertical lines the
configured extractor has just found, so the report's Bayes section only folds them in
order instead of reading and detecting every frame again. The workers also recognise the
split lines again under the papers' other readings and observe the areas under the other
pose source (:func:`doorbench.evaluate.readings.frame_readings`). Results are put back in
frame order, so every number is the same whatever the number of workers, and kept on disk as
they come (:class:`~doorbench.evaluate.spool.FrameSpool`), so memory does not grow with the
recording's length. Workers are forked
(so scripts and notebooks need no ``__main__`` guard) while OpenCV is set to one thread, so
each worker runs it single-threaded: the parallelism is the processes, not oversubscribed
threads.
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

from doorbench.bayes.experiment import PassKey, observe, stage_bearings, truth_by_pass
from doorbench.camera import Camera
from doorbench.data.reader import Recording
from doorbench.data.spec import RecordingSpec
from doorbench.detect.edges import to_grey
from doorbench.detect.lines import LineStage
from doorbench.detect.pipeline import downstream_matches, upstream
from doorbench.detect.registry import DETECTORS, LINE_EXTRACTORS, PAPER_DETECTOR, load_plugins
from doorbench.detect.rig import for_camera
from doorbench.errors import DoorbenchError
from doorbench.evaluate.readings import frame_readings
from doorbench.evaluate.spool import FrameSpool
from doorbench.evaluate.tables import (
    FrameResult,
    detections_table,
    frames_table,
    labels_table,
    matches_table,
)
from doorbench.records import PATTERNS, Detection, Frame, WallAreas
from doorbench.track.state import door_state
from doorbench.workers import leave_interrupts_to_parent

if TYPE_CHECKING:
    from doorbench.config import Params
CHUNK = 16  # frames per task: small enough for a lively progress bar, large enough to amortise


@dataclass
class DatasetResult:
    """All frame results in frame order (on disk when run here), with the tables built from
    them."""

    recording: str
    camera: Camera
    description: dict[str, str]
    params: Params
    frames: Sequence[FrameResult]
    topics: dict[str, int] = field(default_factory=dict)  # message count per topic
    damage: tuple[str, ...] = ()  # the reader's account of what was lost or skipped
    wall_areas: tuple[WallAreas, ...] = ()  # the recording's wall-area truth (Lee), per pass
    label_notes: tuple[str, ...] = ()  # what the external labels did (overrides, unmatched)
    external_labels: dict[str, Any] = field(default_factory=dict)  # how they met the images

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
def detect_frame(
    frame: Frame,
    camera: Camera,
    params: Params,
    wall_areas: dict[PassKey, WallAreas] | None = None,
) -> FrameResult:
    """Detections of one frame with every extractor, all patterns enabled; door states of the
    split detections; and, when there is wall-area truth, the frame's areas for Lee's
    classifier from the configured extractor's vertical lines (detected once, used twice)."""
    grey = to_grey(frame.image)  # once: every extractor, the door state and the knobs read it
    everything = dataclasses.replace(params.detector.patterns, patterns_enabled=PATTERNS)
    found: dict[str, tuple[Detection, ...]] = {}
    lines: dict[str, LineStage] = {}
    edges = None  # the edge stage does not depend on the extractor: computed once, shared
    for extractor in LINE_EXTRACTORS:
        p = dataclasses.replace(params.detector, extractor=extractor, patterns=everything)
        edges, contours = upstream(grey, camera, p, edges)
        lines[extractor], matches = downstream_matches(contours, camera, p)
        found[extractor] = tuple(m.detection for m in matches)
    every = dataclasses.replace(params.detector, patterns=everything)
    seen = dataclasses.replace(frame, image=grey)
    rejected = {}
    for name, detector in DETECTORS.items():
        out = detector.detect(seen, camera, every, {"edges": edges})
        found[name] = out.detections
        if detector.reasons:
            rejected[name] = out.rejected
    enabled = params.detector.patterns.patterns_enabled
    states = tuple(
        door_state(grey, camera, d, frame.scan, params.state)[0]
        if d.pattern in enabled and all(d.post_present)
        else ""
        for d in found[PAPER_DETECTOR]
    )
    areas, bearings = None, None
    seen = dataclasses.replace(frame, image=grey)
    if wall_areas:
        stage = lines[params.detector.extractor]
        bearings = (
            (lambda _f, c: stage_bearings(stage, c, params.bayes))
            if params.bayes.vertical_lines == "detector"
            else None
        )
        areas = observe(seen, camera, wall_areas, params.bayes, bearings)
    other = frame_readings(seen, camera, lines["split"], params, wall_areas, bearings)
    return FrameResult.of(frame, found, states, areas, other, rejected)


_worker: dict[str, Any] = {}


def _init_worker(spec: RecordingSpec, params: Params, wall_areas: Sequence[WallAreas]) -> None:
    rec = spec.open()
    truth = truth_by_pass(wall_areas) if wall_areas else None
    _worker.update(recording=rec, camera=rec.camera, params=params, truth=truth)


def _init_pool_worker(
    spec: RecordingSpec, params: Params, wall_areas: Sequence[WallAreas]
) -> None:
    leave_interrupts_to_parent()
    _init_worker(spec, params, wall_areas)


def _run_chunk(indices: Sequence[int]) -> tuple[list[FrameResult], list[str]]:
    """Frame results of a slice of indices, and the frames of it the reader skipped (why)."""
    rec, camera, params, truth = (_worker[k] for k in ("recording", "camera", "params", "truth"))
    results = [detect_frame(f, camera, params, truth) for f in rec.frames(list(indices))]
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
    spec: RecordingSpec, params: Params, workers: int = 2, progress: bool = True
) -> DatasetResult:
    """Detect every frame of a recording with ``workers`` processes (1: in this process)."""
    load_plugins()  # before the workers fork: they inherit the registry
    rec = spec.open()
    n = len(rec)
    wall_areas = tuple(rec.areas()) if rec.has_topic(rec.topics.areas) else ()
    off = None if progress else True  # None: off by itself when stderr is no terminal
    bar = tqdm(total=n, desc="detect", unit="frame", disable=off, leave=False)
    chunks = _chunks(n, CHUNK)
    given = params  # the result keeps them; the workers get this camera's thresholds
    params = dataclasses.replace(params, detector=for_camera(params.detector, rec.camera))
    if workers <= 1:
        _init_worker(spec, params, wall_areas)
        results, skipped = _collect(map(_run_chunk, chunks), bar)
    else:
        threads = cv2.getNumThreads()
        cv2.setNumThreads(1)  # inherited by the forked workers
        try:
            with ProcessPoolExecutor(
                max_workers=workers,
                mp_context=multiprocessing.get_context("fork"),
                initializer=_init_pool_worker,
                initargs=(spec, params, wall_areas),
            ) as pool:
                results, skipped = _collect(pool.map(_run_chunk, chunks), bar)
        finally:
            cv2.setNumThreads(threads)
    bar.close()
    if not len(results):
        why = "; ".join(rec.damage.lines()[:2]) if rec.damage.damaged else "it holds none"
        raise DoorbenchError(f"{spec.path}: no frame could be read ({why})")
    lost = rec.damage.lines() if rec.damage.damaged else []
    damage = tuple(line for line in lost if not line.startswith("skipped frame")) + tuple(skipped)
    return DatasetResult(
        recording=str(spec.path),
        camera=rec.camera,
        description=dict(rec.description),
        params=given,
        frames=results,
        topics=dict(rec.topic_counts()),
        damage=damage,
        wall_areas=wall_areas,
        label_notes=rec.label_notes,
        external_labels=_label_summary(rec, spec.labels),
    )


def _label_summary(rec: Recording, labels: Path | None) -> dict[str, Any]:
    """For metrics.json: the external labels file and how its records met the images."""
    match = rec.label_match
    if match is None:
        return {}
    return {
        "file": labels.name if labels else "",
        "records": match.records,
        "matched": len(match.by_image),
        "unmatched": len(match.unmatched),
        "nearer_of_two_images": len(match.nearer_of_two),
        "tolerance_s": match.tolerance_ns / 1e9,
        "overrides_in_file_labels": rec.has_topic(rec.topics.labels),
    }


def _collect(
    parts: Iterable[tuple[list[FrameResult], list[str]]], bar: tqdm
) -> tuple[FrameSpool, list[str]]:
    """The chunks' results, in order, into a spool on disk."""
    out = FrameSpool()
    skipped: list[str] = []
    for part, lost in parts:
        out.extend(part)
        skipped.extend(lost)
        bar.update(len(part))
    return out, skipped
