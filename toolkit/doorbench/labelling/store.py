"""The label file behind the labelling app: every change on disk before it is acknowledged.

Each change rewrites the whole JSON Lines file atomically (a temporary file in the same
directory, flushed and fsynced, then ``os.replace`` and an fsync of the directory), so a
server killed at any moment leaves either the file before the change or the file after it,
never a half-written one, and the page hears "saved" only after the rename.

Conflicts. Each frame's labels have a *revision*: a digest of its record (``"none"`` when
unlabelled), so it means the same across restarts. A page saves with the revision it last
saw; if the frame has changed since (another page saved it), the save is refused with
:class:`StaleRevision` and the page reloads the frame. One process at a time may hold a
label file (a lock file beside it), and a file changed on disk behind the server's back is
never overwritten: the save is refused until the labeller restarts the app.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

from doorbench.camera import Camera
from doorbench.data.hand_labels import HandFrame, frame_from_record, frame_record, iter_hand_labels
from doorbench.errors import DoorbenchError

UNLABELLED = "none"


class StaleRevision(DoorbenchError):
    """A save based on labels that another page has changed since."""


def revision_of(record: dict[str, Any] | None) -> str:
    if record is None:
        return UNLABELLED
    text = json.dumps(record, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _signature(path: Path) -> tuple[int, int, int] | None:
    try:
        st = path.stat()
    except FileNotFoundError:
        return None
    return (st.st_ino, st.st_size, st.st_mtime_ns)


class LabelStore:
    """Stamp -> JSON record of one label file, held by one process."""

    def __init__(self, path: str | Path, camera: Camera) -> None:
        self.path = Path(path)
        self.camera = camera
        if self.path.exists() and not self.path.is_file():
            raise DoorbenchError(f"{self.path}: is not a file")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock_path = self.path.with_name(self.path.name + ".lock")
        self._lock = open(self._lock_path, "a+")  # noqa: SIM115 (held until close)
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as exc:
            self._lock.close()
            raise DoorbenchError(
                f"{self.path}: another doorbench label is already working on this file "
                f"(lock {self._lock_path}); use that page, or stop it first"
            ) from exc
        self.records: dict[int, dict[str, Any]] = {}
        if self.path.exists():
            for number, frame in iter_hand_labels(self.path):
                if frame.stamp_ns in self.records:
                    self.close()
                    raise DoorbenchError(
                        f"{self.path}:{number}: stamp_ns {frame.stamp_ns} appears twice "
                        "(doorbench labels check lists every inconsistency)"
                    )
                self.records[frame.stamp_ns] = frame_record(frame, camera)
        self._seen = _signature(self.path)

    def close(self) -> None:
        if not self._lock.closed:
            self._lock_path.unlink(missing_ok=True)
            self._lock.close()

    def revision(self, stamp_ns: int) -> str:
        return revision_of(self.records.get(stamp_ns))

    def frame(self, stamp_ns: int) -> HandFrame | None:
        record = self.records.get(stamp_ns)
        return None if record is None else frame_from_record(record)

    def put(self, frame: HandFrame | None, stamp_ns: int, base_revision: str) -> str:
        """Set (or with ``None`` remove) a frame's labels if nobody changed them since
        ``base_revision``; on disk when this returns. Returns the new revision."""
        current = self.revision(stamp_ns)
        if base_revision != current:
            raise StaleRevision(
                "these labels were changed by another page since you loaded them "
                f"(revision {current}, yours {base_revision}): the frame is reloaded, "
                "redo your change on it"
            )
        if _signature(self.path) != self._seen:
            raise DoorbenchError(
                f"{self.path} was changed on disk by another program since the labeller "
                "read it; nothing was overwritten. Restart doorbench label to load it."
            )
        records = dict(self.records)
        if frame is None:
            records.pop(stamp_ns, None)
        else:
            records[stamp_ns] = frame_record(frame, self.camera)
        self._write(records)
        self.records = records
        return self.revision(stamp_ns)

    def _write(self, records: dict[int, dict[str, Any]]) -> None:
        text = "".join(json.dumps(records[s]) + "\n" for s in sorted(records))
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=self.path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        dir_fd = os.open(self.path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
        self._seen = _signature(self.path)
