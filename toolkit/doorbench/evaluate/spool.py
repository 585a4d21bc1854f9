"""Frame results kept on disk while an evaluation runs, so its memory does not grow with the
number of frames (benchmark issue, item 4: at most 5 KB a frame of growth).

The driver appends each frame's :class:`~doorbench.evaluate.tables.FrameResult` as the
workers return them, in frame order; each chunk of frames (the tables' part,
:data:`~doorbench.evaluate.tables.CHUNK`) is pickled into one file of a private temporary
folder (the same pickling that brought them from the worker processes). Every later pass
(the tables, the tracker, the papers' readings, the Bayes section) reads the chunks back one
at a time, so at most one chunk is in memory beside what the pass keeps. The folder goes
when the spool does. Pickled whole (to a Dask or process-pool caller) a spool carries its
chunks' bytes and unpacks them into a new folder on arrival.
"""

from __future__ import annotations

import pickle
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import overload

from doorbench.errors import DoorbenchError
from doorbench.evaluate import tables
from doorbench.evaluate.tables import FrameResult


class FrameSpool(Sequence[FrameResult]):
    """An append-only, on-disk sequence of frame results in ascending frame index;
    ``chunk`` frames a file (default :data:`doorbench.evaluate.tables.CHUNK`, the tables'
    part, so a table's part is one file)."""

    def __init__(self, chunk: int | None = None) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="doorbench-frames-")
        self._chunk = chunk or tables.CHUNK
        self._files: list[Path] = []
        self._pending: list[FrameResult] = []
        self._last = -1  # index of the last frame appended
        self._cached: tuple[int, list[FrameResult]] | None = None  # (chunk number, frames)

    def append(self, frame: FrameResult) -> None:
        if frame.index <= self._last:
            raise DoorbenchError(
                f"frame spool: frame {frame.index} after frame {self._last} (not in order)"
            )
        self._last = frame.index
        self._pending.append(frame)
        if len(self._pending) == self._chunk:
            self._write(pickle.dumps(self._pending, protocol=pickle.HIGHEST_PROTOCOL))
            self._pending = []

    def extend(self, frames: Iterable[FrameResult]) -> None:
        for f in frames:
            self.append(f)

    @property
    def folder(self) -> Path:
        """Where the chunks are (removed with the spool)."""
        return Path(self._dir.name)

    def _write(self, data: bytes) -> None:
        path = self.folder / f"{len(self._files):06d}.pickle"
        path.write_bytes(data)
        self._files.append(path)

    def _load(self, k: int) -> list[FrameResult]:
        if k == len(self._files):
            return self._pending
        if self._cached is None or self._cached[0] != k:
            self._cached = (k, pickle.loads(self._files[k].read_bytes()))
        return self._cached[1]

    def chunks(self) -> Iterator[list[FrameResult]]:
        """The frames, one chunk at a time (without touching the random-access cache)."""
        for path in self._files:
            yield pickle.loads(path.read_bytes())
        if self._pending:
            yield self._pending

    def __iter__(self) -> Iterator[FrameResult]:
        for chunk in self.chunks():
            yield from chunk

    def __len__(self) -> int:
        return len(self._files) * self._chunk + len(self._pending)

    @overload
    def __getitem__(self, i: int) -> FrameResult: ...

    @overload
    def __getitem__(self, i: slice) -> Sequence[FrameResult]: ...

    def __getitem__(self, i: int | slice) -> FrameResult | Sequence[FrameResult]:
        if isinstance(i, slice):
            return _View(self, range(len(self))[i])
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"frame spool: no position {i} (it holds {n} frames)")
        i %= n
        return self._load(i // self._chunk)[i % self._chunk]

    def __reduce__(self) -> tuple[object, tuple[int, list[bytes], list[FrameResult]]]:
        return _unpack, (self._chunk, [p.read_bytes() for p in self._files], self._pending)


class _View(Sequence[FrameResult]):
    """Some of a spool's frames (a slice), read from it when asked: a tracked run's frames."""

    def __init__(self, spool: FrameSpool, positions: range) -> None:
        self._spool, self._positions = spool, positions

    def __len__(self) -> int:
        return len(self._positions)

    @overload
    def __getitem__(self, i: int) -> FrameResult: ...

    @overload
    def __getitem__(self, i: slice) -> Sequence[FrameResult]: ...

    def __getitem__(self, i: int | slice) -> FrameResult | Sequence[FrameResult]:
        if isinstance(i, slice):
            return _View(self._spool, self._positions[i])
        return self._spool[self._positions[i]]

    def __iter__(self) -> Iterator[FrameResult]:
        return (self._spool[j] for j in self._positions)


def _unpack(chunk: int, files: list[bytes], pending: list[FrameResult]) -> FrameSpool:
    spool = FrameSpool(chunk)
    for data in files:
        spool._write(data)
    spool._pending = list(pending)
    spool._last = spool[-1].index if len(spool) else -1
    return spool
