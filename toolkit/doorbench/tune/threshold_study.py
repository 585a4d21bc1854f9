"""The papers'-choices study of the ``doorbench eval`` report, within the eval's time budget.

``make tune`` sweeps every threshold on all frames and stores each configuration's figures
(``reports/tune/results.jsonl``; the eval looks in the ``tune`` folder beside its own output
folder unless told otherwise). The eval reads them from there when that store holds every
configuration for this very recording (same file: size and modification time are part of
the key), which costs nothing. Otherwise, to stay within the evaluation's time budget, it
runs a reduced sweep of the detector's and the tracker's thresholds (same values) on
:data:`REDUCED_FRAMES` frames in blocks of :data:`BLOCK` consecutive frames spread over the
recording (blocks, so the tracker still sees sequences), and says so. Lee's thresholds are
left to ``make tune``: the classifier needs whole passes along the wall, not blocks of
frames. The reduced results go to ``store_dir`` (the eval's own output folder), so the next
eval into it reads them back; without one, to the tune store.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from doorbench.config import Params
from doorbench.data.spec import RecordingSpec
from doorbench.tune.papers_choices import (
    PAPERS_CHOICES,
    PaperChoice,
    PapersChoicesResult,
    pending,
    plan,
    run_papers_choices,
)
from doorbench.tune.store import JsonlStore, RecordingFrames
from doorbench.tune.sweep import Execution, frame_blocks

REDUCED_STORE = "papers-choices.jsonl"  # in the eval's output folder
REDUCED_FRAMES = 30
BLOCK = 10


def study(
    spec: RecordingSpec,
    params: Any,
    store_path: Path,
    workers: int = 2,
    progress: bool = True,
    choices: Sequence[PaperChoice] = PAPERS_CHOICES,
    store_dir: Path | None = None,
) -> PapersChoicesResult:
    """The papers' choices around the paper defaults (matching as in ``params``), from the
    full sweep stored in ``store_path`` when it holds every configuration, else reduced."""
    base = Params(match=params.match)
    store = JsonlStore(store_path)
    execution = Execution(workers=workers, progress=progress)
    full = RecordingFrames(spec)
    name = spec.path.name
    if pending(plan(base, choices), full, store) == 0:
        return run_papers_choices(
            base, full, store, execution, choices=choices, frames=f"all frames of {name}",
            note=f"Figures read from {store.path} (written by `make tune`).",
        )  # fmt: skip
    n_total = len(spec.open())
    indices = frame_blocks(n_total, REDUCED_FRAMES, BLOCK)
    subset = RecordingFrames(spec, indices)
    shown = n_total if indices is None else len(indices)
    quick = [c for c in choices if c.level != "bayes"]
    reduced = store if store_dir is None else JsonlStore(Path(store_dir) / REDUCED_STORE)
    return run_papers_choices(
        base, subset, reduced, execution, choices=quick,
        frames=f"{shown} of the {n_total} frames of {name} "
        f"(blocks of {BLOCK} consecutive frames)",
        note=f"A reduced sweep, to keep the evaluation fast; Lee's thresholds need whole passes "
        f"and are swept by `make tune`, which sweeps every threshold on all frames into "
        f"{store.path}; the report then shows those figures.",
    )  # fmt: skip
