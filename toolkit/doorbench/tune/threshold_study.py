"""The papers'-choices study of the ``doorbench eval`` report.

``make tune`` sweeps every threshold on all frames and stores each configuration's figures
(``reports/tune/results.jsonl``; the eval looks in the ``tune`` folder beside its own output
folder unless told otherwise). The eval reads them from there when that store holds every
configuration for this very recording (same file: size and modification time are part of
the key), which costs nothing; otherwise it sweeps what is missing on every frame and keeps
it in the store, so every verdict rests on all frames and the next eval reads them back.

Only when asked (``reduced``, ``doorbench eval --reduced-sweep``) does it run a quick sweep
of the detector's and the tracker's thresholds on :data:`REDUCED_FRAMES` frames in blocks of
:data:`BLOCK` consecutive frames (blocks, so the tracker still sees sequences), and says so;
Lee's thresholds are left out of it (the classifier needs whole passes along the wall). Its
results go to ``store_dir`` (the eval's own output folder), so the next eval into it reads
them back.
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
    reduced: bool = False,
) -> PapersChoicesResult:
    """The papers' choices around the paper defaults (matching as in ``params``) on every
    frame: read from ``store_path`` where it holds them, computed (and stored there) where
    not. ``reduced``: when the store does not hold them all, a quick sweep on a few frames
    instead, kept in ``store_dir``."""
    base = Params(match=params.match)
    store = JsonlStore(store_path)
    execution = Execution(workers=workers, progress=progress)
    full = RecordingFrames(spec)
    name = spec.path.name
    todo = pending(plan(base, choices), full, store)
    if todo == 0 or not reduced:
        n_total = len(spec.open())
        how = "read from" if todo == 0 else f"computed now ({todo} configurations) and kept in"
        return run_papers_choices(
            base, full, store, execution, choices=choices,
            frames=f"all {n_total} frames of {name}",
            note=f"Figures {how} {store.path}, the store `make tune` writes.",
        )  # fmt: skip
    n_total = len(spec.open())
    indices = frame_blocks(n_total, REDUCED_FRAMES, BLOCK)
    subset = RecordingFrames(spec, indices)
    shown = n_total if indices is None else len(indices)
    quick = [c for c in choices if c.level != "bayes"]
    quick_store = store if store_dir is None else JsonlStore(Path(store_dir) / REDUCED_STORE)
    return run_papers_choices(
        base, subset, quick_store, execution, choices=quick,
        frames=f"{shown} of the {n_total} frames of {name} "
        f"(blocks of {BLOCK} consecutive frames)",
        note=f"A reduced sweep, to keep the evaluation fast; Lee's thresholds need whole passes "
        f"and are swept by `make tune`, which sweeps every threshold on all frames into "
        f"{store.path}; the report then shows those figures.",
    )  # fmt: skip
