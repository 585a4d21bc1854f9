"""How to open one recording, as the command line said it: one small picklable object that
every command builds once (:func:`doorbench.data.arguments.spec_from_args`) and hands to
every stage and worker, so each opens the recording the same way."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from doorbench.camera import Camera, Rig
from doorbench.data.reader import Recording, open_recording
from doorbench.data.topics import DEFAULT_TOPICS, Topics


@dataclass(frozen=True)
class RecordingSpec:
    """A recording and how to read it: topics, camera and rig, external labels, pairing."""

    path: Path
    labels: Path | None = None  # external JSON Lines labels; override in-file ones
    topics: Topics = DEFAULT_TOPICS
    camera: Camera | None = None  # instead of the recording's camera metadata (--camera FILE)
    tolerance_s: float = 0.05  # how far a side message (odometry, scan, pose) may be
    max_delay_s: float = 1.0  # how late a message may be logged after its header stamp
    rig: Rig | None = None  # rig values over the camera's (--rig FILE)
    rate_hz: float | None = None  # frame rate of a folder of images or a video (stamps i / rate)
    label_tolerance_s: float | None = None  # external labels to images (None: half a period)
    on_stamp_conflict: str = "skip"  # duplicate or backward image stamps (assembly.STAMP_POLICIES)

    def open(self, verify: bool = True) -> Recording:
        return open_recording(
            self.path,
            labels=self.labels,
            topics=self.topics,
            tolerance_s=self.tolerance_s,
            camera=self.camera,
            max_delay_s=self.max_delay_s,
            verify=verify,
            rig=self.rig,
            rate_hz=self.rate_hz,
            label_tolerance_s=self.label_tolerance_s,
            on_stamp_conflict=self.on_stamp_conflict,
        )

    def with_path(self, path: Path, labels: Path | None = None) -> RecordingSpec:
        """Another recording read the same way (a held-out one, say)."""
        return replace(self, path=Path(path), labels=labels)
