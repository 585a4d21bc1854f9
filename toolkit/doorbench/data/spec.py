"""How to open one recording, as the command line said it: one small picklable object that
every command builds once (:func:`doorbench.data.arguments.spec_from_args`) and hands to
every stage and worker, so each opens the recording the same way."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from doorbench.camera import OmniCamera
from doorbench.data.reader import Recording, open_recording
from doorbench.data.topics import DEFAULT_TOPICS, Topics


@dataclass(frozen=True)
class RecordingSpec:
    """A recording and how to read it: topics, camera, external labels, pairing."""

    path: Path
    labels: Path | None = None  # external JSON Lines labels; override in-file ones
    topics: Topics = DEFAULT_TOPICS
    camera: OmniCamera | None = None  # None: the recording's own camera metadata
    tolerance_s: float = 0.05  # how far a side message (odometry, scan, pose) may be
    max_delay_s: float = 1.0  # how late a message may be logged after its header stamp

    def open(self, verify: bool = True) -> Recording:
        return open_recording(
            self.path,
            labels=self.labels,
            topics=self.topics,
            tolerance_s=self.tolerance_s,
            camera=self.camera,
            max_delay_s=self.max_delay_s,
            verify=verify,
        )

    def with_path(self, path: Path, labels: Path | None = None) -> RecordingSpec:
        """Another recording read the same way (a held-out one, say)."""
        return replace(self, path=Path(path), labels=labels)
