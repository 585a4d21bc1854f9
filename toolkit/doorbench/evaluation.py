"""``doorbench eval``'s whole run, from a recording to a report folder: the figures
(:mod:`doorbench.evaluate`, and the threshold study of :mod:`doorbench.tune` through the
report's sections), then every file (:mod:`doorbench.report.outputs`). Commands and the
benchmark call this; the layers below never write a report."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from doorbench import config
from doorbench.data.detections import read_detections
from doorbench.data.spec import RecordingSpec
from doorbench.detect.registry import (
    DETECTORS,
    Detector,
    DetectorOutput,
    detector_names,
    register_detector,
)
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import DatasetResult, run_dataset
from doorbench.evaluate.summary import Evaluation, summarise
from doorbench.provenance import provenance
from doorbench.records import Frame
from doorbench.report.evaluation import (
    PROVIDERS,
    ReportInput,
    SectionProvider,
    build_sections,
    figure_index,
    sibling_sweep_store,
)
from doorbench.report.folder import check_output_folder, report_folder
from doorbench.report.outputs import write_outputs
from doorbench.tune.threshold_study import REDUCED_STORE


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
    intervals = {"method": "wilson", "confidence": params.match.confidence}
    ev.metrics = provenance("eval", inputs, intervals=intervals) | ev.metrics
    rec = spec.open()

    def images(indices: Sequence[int]) -> dict[int, np.ndarray]:
        return {f.index: f.image for f in rec.frames(list(indices))}

    store = sweep_store or sibling_sweep_store(out)
    with report_folder(out, keep=[REDUCED_STORE]) as staging:
        inp = ReportInput(ev, spec, images, progress, workers, staging, store, reduced_sweep)
        sections = []
        for provider in providers:
            start = time.perf_counter()
            sections += build_sections(inp, [provider])
            ev.seconds[f"section {sections[-1].id}" if sections else "section"] = (
                time.perf_counter() - start
            )
        ev.metrics["figures"] = figure_index(sections)
        ev.metrics["sections"] = [
            {"id": s.id, "title": s.title, "skipped": s.skipped} for s in sections
        ]
        meta = [
            ("recording", str(spec.path)),
            ("labels", str(spec.labels) if spec.labels else "in-file"),
            ("patterns enabled", result.enabled),
        ]
        title = f"doorbench evaluation: {spec.path.name}"
        write_outputs(staging, ev, params, title, sections, meta)
    return ev
