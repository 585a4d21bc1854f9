"""The papers'-choices section of the ``doorbench eval`` report, within the eval's time budget.

``make tune`` sweeps every threshold on all frames and stores each configuration's figures in
``reports/tune/results.jsonl``. The eval report reads them from there when that store holds
every configuration for this very recording (same file: size and modification time are part
of the key), which costs nothing. Otherwise, to stay within the evaluation's time budget, it
runs a reduced sweep of the detector's and the tracker's thresholds (same values) on
:data:`REDUCED_FRAMES` frames in blocks of :data:`BLOCK` consecutive frames spread over the
recording (blocks, so the tracker still sees sequences), and says so in the section. Lee's
thresholds are left to ``make tune``: the classifier needs whole passes along the wall, not
blocks of frames. The reduced results go to ``store_dir`` (the eval's own output folder:
never a path relative to the working folder), so the next eval into it reads them back;
without one, to the tune store.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from doorbench.data.sweep_store import JsonlStore, RecordingFrames
from doorbench.evaluate.papers_choices import (
    PAPERS_CHOICES,
    PaperChoice,
    pending,
    plan,
    run_papers_choices,
)
from doorbench.evaluate.papers_choices import sections as choices_sections
from doorbench.evaluate.sweep import Execution, frame_blocks
from doorbench.report.section import Section

TUNE_DIR = Path("reports/tune")  # where `make tune` writes (relative to the working folder)
STORE = "results.jsonl"
REDUCED_STORE = "papers-choices.jsonl"  # in the eval's output folder
REDUCED_FRAMES = 30
BLOCK = 10


def sections(
    recording: Path,
    params: Any,
    labels: Path | None = None,
    workers: int = 2,
    tune_dir: Path = TUNE_DIR,
    progress: bool = True,
    choices: Sequence[PaperChoice] = PAPERS_CHOICES,
    store_dir: Path | None = None,
) -> list[Section]:
    """The papers' choices around the paper defaults (matching as in ``params``)."""
    from doorbench.config import Params
    from doorbench.data.reader import open_recording

    base = Params(match=params.match)
    store = JsonlStore(tune_dir / STORE)
    execution = Execution(workers=workers, progress=progress)
    full = RecordingFrames(Path(recording), None, labels)
    if pending(plan(base, choices), full, store) == 0:
        result = run_papers_choices(
            base, full, store, execution, choices=choices,
            frames=f"all frames of {Path(recording).name}",
            note=f"Figures read from {store.path} (written by `make tune`).",
        )  # fmt: skip
        return choices_sections(result)
    n_total = len(open_recording(recording, labels=labels))
    indices = frame_blocks(n_total, REDUCED_FRAMES, BLOCK)
    subset = RecordingFrames(Path(recording), indices, labels)
    shown = n_total if indices is None else len(indices)
    quick = [c for c in choices if c.level != "bayes"]
    reduced = store if store_dir is None else JsonlStore(Path(store_dir) / REDUCED_STORE)
    result = run_papers_choices(
        base, subset, reduced, execution, choices=quick,
        frames=f"{shown} of the {n_total} frames of {Path(recording).name} "
        f"(blocks of {BLOCK} consecutive frames)",
        note=f"A reduced sweep, to keep the evaluation fast; Lee's thresholds need whole passes "
        f"and are swept by `make tune`, which sweeps every threshold on all frames into "
        f"{store.path}; the report then shows those figures.",
    )  # fmt: skip
    return choices_sections(result)
