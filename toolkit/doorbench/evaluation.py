"""``doorbench eval``'s whole run, from a recording to a report folder: the figures
(:mod:`doorbench.evaluate`, and the threshold study of :mod:`doorbench.tune` through the
report's sections), then every file (:mod:`doorbench.report.outputs`). Commands and the
benchmark call this; the layers below never write a report."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from doorbench import config
from doorbench.data.spec import RecordingSpec
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.summary import Evaluation, summarise
from doorbench.report.evaluation import (
    PROVIDERS,
    ReportInput,
    SectionProvider,
    build_sections,
    figure_index,
    sibling_sweep_store,
)
from doorbench.report.outputs import write_outputs


def evaluate(
    spec: RecordingSpec,
    out: Path,
    params: config.Params,
    workers: int = 2,
    progress: bool = True,
    providers: Sequence[SectionProvider] = PROVIDERS,
    sweep_store: Path | None = None,
) -> Evaluation:
    """Run, summarise and write every output; returns the evaluation.

    ``sweep_store``: the stored papers'-choices sweep the report reads (default: the
    ``tune`` folder beside ``out``, where ``make tune`` writes for ``make eval``)."""
    if not spec.path.exists():
        raise DoorbenchError(f"{spec.path}: no such recording")
    if workers < 1:
        raise DoorbenchError(f"--workers: expected at least 1, got {workers}")
    start = time.perf_counter()
    result = run_dataset(spec, params, workers=workers, progress=progress)
    ev = summarise(result)
    ev.seconds["detection and metrics"] = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    rec = spec.open()

    def images(indices: Sequence[int]) -> dict[int, np.ndarray]:
        return {f.index: f.image for f in rec.frames(list(indices))}

    store = sweep_store or sibling_sweep_store(out)
    inp = ReportInput(ev, spec, images, progress, workers, out, store)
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
    write_outputs(out, ev, params, f"doorbench evaluation: {spec.path.name}", sections, meta)
    return ev
