"""``doorbench eval``'s whole run, from a recording to a report folder: the figures
(:mod:`doorbench.evaluate`, and the threshold study of :mod:`doorbench.tune` through the
report's sections), then every file (:mod:`doorbench.report.outputs`). Commands and the
benchmark call this; the layers below never write a report."""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
from tqdm import tqdm

from doorbench import config
from doorbench.data.dataset_file import DatasetEntry
from doorbench.data.detections import read_detections
from doorbench.data.reader import Recording
from doorbench.data.spec import RecordingSpec
from doorbench.detect.registry import (
    DETECTORS,
    Detector,
    DetectorOutput,
    detector_names,
    load_plugins,
    register_detector,
)
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import DatasetResult, run_dataset
from doorbench.evaluate.domains import domains_table
from doorbench.evaluate.pooled import pool, recordings_table
from doorbench.evaluate.summary import Evaluation, summarise
from doorbench.provenance import provenance
from doorbench.records import Frame
from doorbench.report.evaluation import (
    DATASET_PROVIDERS,
    PROVIDERS,
    ImageLoader,
    ReportInput,
    SectionProvider,
    build_sections,
    figure_index,
    sibling_sweep_store,
)
from doorbench.report.folder import check_output_folder, report_folder
from doorbench.report.outputs import write_outputs
from doorbench.tune.sweep import run_on_dask
from doorbench.tune.threshold_study import REDUCED_STORE
from doorbench.workers import leave_interrupts_to_parent


def evaluate(
    spec: RecordingSpec,
    out: Path,
    params: config.Params,
    workers: int = 2,
    progress: bool = True,
    providers: Sequence[SectionProvider] = PROVIDERS,
    sweep_store: Path | None = None,
    detections: Path | None = None,
    reduced_sweep: bool = False,
) -> Evaluation:
    """Run, summarise and write every output; returns the evaluation.

    ``sweep_store``: the stored papers'-choices sweep the report reads (default: the
    ``tune`` folder beside ``out``, where ``make tune`` writes for ``make eval``).
    ``detections``: another detector's output (:mod:`doorbench.data.detections`), scored
    beside doorbench's own detectors under its own name. ``reduced_sweep``: the threshold
    study on a few frames when the store lacks figures, instead of on all frames."""
    if not spec.path.exists():
        raise DoorbenchError(f"{spec.path}: no such recording")
    if workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {workers}")
    check_output_folder(out)
    with scored_file(spec, detections) as check:
        ev = _evaluate(
            spec, out, params, workers, progress, providers, sweep_store, check, reduced_sweep,
            {"recording": spec.path, "labels": spec.labels, "detections": detections},
        )  # fmt: skip
    return ev


@contextmanager
def scored_file(
    spec: RecordingSpec, path: Path | None
) -> Iterator[Callable[[DatasetResult], None]]:
    """The detections of ``path`` as a detector of this run (and only of this run); yields
    the check, run on the dataset before any report is written, that they were stamped like
    the recording's images."""
    if path is None:
        yield lambda _: None
        return
    name, found = read_detections(path, spec.topics)

    def lookup(frame: Frame, *_: object) -> DetectorOutput:
        return DetectorOutput(found.get(frame.stamp_ns, ()))

    def check(result: DatasetResult) -> None:
        if not {f.stamp_ns for f in result.frames} & found.keys():
            raise DoorbenchError(
                f"{path}: none of its {len(found)} records is stamped like an image of "
                f"{spec.path}"
            )

    if name in detector_names():
        name = f"{name} ({path.name})"
    register_detector(Detector(name, f"{name} (from {path.name})", lookup))
    try:
        yield check
    finally:
        del DETECTORS[name]


def _evaluate(
    spec: RecordingSpec,
    out: Path,
    params: config.Params,
    workers: int,
    progress: bool,
    providers: Sequence[SectionProvider],
    sweep_store: Path | None,
    check: Callable[[DatasetResult], None],
    reduced_sweep: bool,
    inputs: dict[str, Path | None],
) -> Evaluation:
    start = time.perf_counter()
    result = run_dataset(spec, params, workers=workers, progress=progress)
    check(result)
    ev = summarise(result)
    ev.seconds["detection and metrics"] = time.perf_counter() - start
    rec = spec.open()

    def images(indices: Sequence[int]) -> dict[int, np.ndarray]:
        return {f.index: f.image for f in rec.frames(list(indices))}

    meta = [
        ("recording", str(spec.path)),
        ("labels", str(spec.labels) if spec.labels else "in-file"),
        ("patterns enabled", result.enabled),
    ]
    title = f"doorbench evaluation: {spec.path.name}"
    report = _Report(out, params, workers, progress, providers, sweep_store, reduced_sweep)
    report.write(ev, spec, images, inputs, title, meta)
    return ev


@dataclass(frozen=True)
class _Report:
    """Where and how an evaluation's report is written (one recording's or a dataset's)."""

    out: Path
    params: config.Params
    workers: int
    progress: bool
    providers: Sequence[SectionProvider]
    sweep_store: Path | None
    reduced_sweep: bool

    def write(
        self,
        ev: Evaluation,
        spec: RecordingSpec,
        images: ImageLoader,
        inputs: dict[str, Path | None],
        title: str,
        meta: Sequence[tuple[str, str]],
        tables: dict[str, pd.DataFrame] | None = None,
    ) -> None:
        """metrics.json (with provenance), the tables (``tables``: more of them), the
        sections' HTML and PDF, into the report folder as one transaction."""
        intervals = {"method": "wilson", "confidence": self.params.match.confidence}
        ev.metrics = provenance("eval", inputs, intervals=intervals) | ev.metrics
        store = self.sweep_store or sibling_sweep_store(self.out)
        with report_folder(self.out, keep=[REDUCED_STORE]) as staging:
            inp = ReportInput(
                ev, spec, images, self.progress, self.workers, staging, store, self.reduced_sweep
            )
            sections = []
            for provider in self.providers:
                start = time.perf_counter()
                sections += build_sections(inp, [provider])
                ev.seconds[f"section {sections[-1].id}" if sections else "section"] = (
                    time.perf_counter() - start
                )
            ev.metrics["figures"] = figure_index(sections)
            ev.metrics["sections"] = [
                {"id": s.id, "title": s.title, "skipped": s.skipped} for s in sections
            ]
            write_outputs(staging, ev, self.params, title, sections, meta)
            for name, table in (tables or {}).items():
                table.to_csv(staging / f"{name}.csv", index=False)


# ---- a dataset of many recordings -----------------------------------------------------------
def evaluate_dataset(
    source: Path,
    entries: Sequence[DatasetEntry],
    out: Path,
    params: config.Params,
    workers: int = 2,
    progress: bool = True,
    scheduler: str | None = None,
    worker_timeout_s: float = 30.0,
    providers: Sequence[SectionProvider] | None = None,
) -> Evaluation:
    """Every recording of the dataset ``source`` (:mod:`doorbench.data.dataset_file`)
    evaluated on its own, ``workers`` recordings at a time in local processes or on the Dask
    cluster at ``scheduler``, then pooled (:func:`doorbench.evaluate.pooled.pool`) into one
    report: the pooled figures, the per-recording table (``recordings.csv``, and
    ``metrics["dataset"]``) and its section. The figures do not depend on where the
    recordings ran. The papers'-choices study needs one recording: run it on each."""
    if workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {workers}")
    check_output_folder(out)
    start = time.perf_counter()
    load_plugins()  # before the workers fork: they inherit the registry
    tasks = [(i, e.spec, params) for i, e in enumerate(entries)]
    bar = tqdm(total=len(tasks), desc="recordings", unit="recording", disable=not progress)
    done: dict[int, Evaluation] = {}
    with bar:
        for i, ev in _run_recordings(tasks, workers, scheduler, worker_timeout_s):
            done[i] = ev
            bar.update()
    named = [(e.name, done[i]) for i, e in enumerate(entries)]
    pooled = pool(source.name, named, {e.name: e.domain for e in entries})
    pooled.seconds["detection and metrics"] = time.perf_counter() - start
    specs = {e.name: e.spec for e in entries}
    where = pooled.frames.set_index("frame")[["recording", "recording_frame"]]
    opened: dict[str, Recording] = {}

    def images(indices: Sequence[int]) -> dict[int, np.ndarray]:
        found: dict[int, np.ndarray] = {}
        for g in indices:
            rec, local = where.loc[g]
            if rec not in opened:
                opened[rec] = specs[rec].open()
            for f in opened[rec].frames([int(local)]):
                found[g] = f.image
        return found

    inputs: dict[str, Path | None] = {"dataset": source if source.is_file() else None}
    for e in entries:
        inputs[f"recording {e.name}"] = e.spec.path if e.spec.path.is_file() else None
        inputs[f"labels {e.name}"] = e.spec.labels
    meta = [
        ("dataset", str(source)),
        ("recordings", ", ".join(e.name for e in entries)),
        ("patterns enabled", pooled.dataset.enabled),
    ]
    report = _Report(out, params, workers, progress, providers or DATASET_PROVIDERS, None, False)
    title = f"doorbench evaluation: {source.name} ({len(entries)} recordings)"
    tables = {"recordings": recordings_table(pooled.metrics)}
    if "domains" in pooled.metrics["dataset"]:
        tables["domains"] = domains_table(pooled.metrics["dataset"]["domains"])
    report.write(pooled, entries[0].spec, images, inputs, title, meta, tables)
    return pooled


Task = tuple[int, RecordingSpec, config.Params]


def evaluate_recording(task: Task) -> tuple[int, Evaluation]:
    """One recording of a dataset, detected and summarised in this process (a worker's)."""
    i, spec, params = task
    return i, summarise(run_dataset(spec, params, workers=1, progress=False))


def _run_recordings(
    tasks: Sequence[Task], workers: int, scheduler: str | None, patience: float
) -> Iterator[tuple[int, Evaluation]]:
    kept = "no report was written: rerun when the cluster has workers"
    if scheduler:
        yield from run_on_dask(evaluate_recording, tasks, scheduler, patience, kept)
    elif workers <= 1 or len(tasks) <= 1:
        yield from map(evaluate_recording, tasks)
    else:
        threads = cv2.getNumThreads()
        cv2.setNumThreads(1)  # inherited by the forked workers
        try:
            with ProcessPoolExecutor(
                max_workers=min(workers, len(tasks)),
                mp_context=multiprocessing.get_context("fork"),
                initializer=leave_interrupts_to_parent,
            ) as pool_:
                yield from pool_.map(evaluate_recording, tasks)
        finally:
            cv2.setNumThreads(threads)
