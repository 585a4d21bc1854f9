"""Files behind a parameter sweep (:mod:`doorbench.tune.sweep`): the append-only results
store that makes sweeps resumable, and the frames a worker reads from a recording.

The store is JSON Lines, one finished configuration a line, written and flushed as each
configuration's batch returns. A killed sweep leaves at most one half-written last line,
which is dropped (and the file cut back to its last full line) when the store is reopened.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from doorbench.data.spec import RecordingSpec
from doorbench.data.topics import DEFAULT_TOPICS
from doorbench.detect.edges import to_grey
from doorbench.errors import DoorbenchError
from doorbench.params import to_mapping
from doorbench.tune.sweep import SweepData

Figures = dict[str, float]


class JsonlStore:
    """Finished configurations in ``path``, keyed by (context, configuration hash)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.records: dict[tuple[str, str], dict[str, Any]] = {}
        self.dropped_partial_line = False
        if self.path.exists():
            self._load()

    def _load(self) -> None:
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # a writer was killed mid-line: that configuration did not finish
            self.dropped_partial_line = True
            with self.path.open("r+b") as f:
                f.truncate(end)
        for number, line in enumerate(data[:end].decode().splitlines(), start=1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                key = (str(rec["context"]), str(rec["config"]))
                figures = {str(k): float(v) for k, v in rec["figures"].items()}
            except (ValueError, KeyError, TypeError, AttributeError) as exc:
                raise DoorbenchError(
                    f"{self.path}: line {number}: not a sweep result "
                    f"(expected JSON with context, config, figures): {exc}"
                ) from exc
            rec["figures"] = figures
            self.records[key] = rec

    def get(self, context: str, config: str) -> Figures | None:
        rec = self.records.get((context, config))
        return None if rec is None else rec["figures"]

    def params(self, context: str, config: str) -> Any:
        """The full parameter mapping stored with a configuration."""
        return self.records[(context, config)]["params"]

    def put(self, context: str, config: str, params: Any, figures: Figures, seconds: float) -> None:
        rec = {
            "context": context,
            "config": config,
            "figures": figures,
            "seconds": round(seconds, 6),
            "params": to_mapping(params),
        }
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a") as f:
            f.write(json.dumps(rec, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())
        self.records[(context, config)] = rec

    def __len__(self) -> int:
        return len(self.records)

    @contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the store for this process alone: a second sweep writing the same store
        would duplicate every line, so it is refused (the lock goes with the process, even
        when it is killed)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path.with_name(self.path.name + ".lock"), "w") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError as exc:
                raise DoorbenchError(
                    f"{self.path}: another doorbench tune is writing this store; wait for it "
                    "to finish, or give another --out"
                ) from exc
            try:
                yield
            finally:
                fcntl.flock(f, fcntl.LOCK_UN)


def _stat_key(path: Path) -> str:
    st = path.stat()
    return f"{path.resolve()}:{st.st_size}:{st.st_mtime_ns}"


@dataclass(frozen=True)
class RecordingFrames:
    """Frames ``indices`` (all when None) of a recording, read by each worker itself.

    On a Dask cluster every worker must see the recording's path (a shared file system). The
    key holds the file's size and modification time, so results of a re-written recording
    are not reused, and how the recording is read (topics, pairing, camera).
    """

    spec: RecordingSpec
    indices: tuple[int, ...] | None = None

    @property
    def key(self) -> str:
        s = self.spec
        parts = [_stat_key(s.path), _stat_key(s.labels) if s.labels else "-"]
        parts.append("all" if self.indices is None else ",".join(map(str, self.indices)))
        reading = (s.topics, s.tolerance_s, s.max_delay_s, s.camera)
        if reading != (DEFAULT_TOPICS, 0.05, 1.0, None):
            parts.append(repr(reading))
        return hashlib.sha256("|".join(parts).encode()).hexdigest()[:20]

    def load(self) -> SweepData:
        """The frames with grey images: every stage a sweep runs (detector, knob finder)
        converts to grey the same way first, and a worker holds a third of the memory."""
        recording = self.spec.open()
        indices: Sequence[int] | None = self.indices
        frames = [replace(f, image=to_grey(f.image)) for f in recording.frames(indices)]
        return SweepData(recording.camera, frames, tuple(recording.areas()))
