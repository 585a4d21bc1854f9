"""A report folder written as a transaction: checked before any work, filled in a hidden
sibling folder, and put in place by a rename only when every file is written. So ``--out``
is either the complete new run or left as it was; a failed run leaves its partial files in
``.NAME.failed/`` beside it, with a ``FAILED`` file saying why, and never a mix of two runs.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from doorbench.errors import DoorbenchError


def check_output_folder(out: Path) -> None:
    """Refuse at once (before hours of work) an ``--out`` that cannot become a folder."""
    if out.exists() and not out.is_dir():
        raise DoorbenchError(f"{out}: --out names a file, not a folder")
    parent = out.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise DoorbenchError(f"{out}: --out lies under {parent}, which is a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise DoorbenchError(f"{out}: cannot write in {parent} (permission denied)")


@contextmanager
def report_folder(out: Path, keep: Sequence[str] = ()) -> Iterator[Path]:
    """Yield a fresh staging folder for the files of ``out``; on success it replaces ``out``.

    ``keep``: files of the previous run worth carrying over (a resumable store, say);
    nothing else of an earlier run survives in the new one."""
    check_output_folder(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = out.parent / f".{out.name}.partial"
    failed = out.parent / f".{out.name}.failed"
    for stale in (staging, failed):
        if stale.exists():
            shutil.rmtree(stale)
    staging.mkdir()
    for name in keep:
        if (out / name).is_file():
            shutil.copy2(out / name, staging / name)
    try:
        yield staging
    except BaseException as exc:
        why = (exc.strerror if isinstance(exc, OSError) else str(exc)) or type(exc).__name__
        try:
            (staging / "FAILED").write_text(f"this run did not finish: {why}\n")
            staging.rename(failed)
        except OSError:
            failed = staging  # disk full or gone: the staging folder's name says it is partial
        if isinstance(exc, OSError):
            raise DoorbenchError(
                f"{out}: could not write the report ({why}); {out} is as it was, the partial "
                f"files are in {failed}"
            ) from exc
        raise
    old = out.parent / f".{out.name}.previous"
    if old.exists():
        shutil.rmtree(old)
    if out.exists():
        out.rename(old)
    staging.rename(out)
    if old.exists():
        shutil.rmtree(old)
