"""What names a recording to read: the file and every option that changes how it is read
(frozen and picklable, so workers re-open the same thing)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from doorbench.camera import Camera, Rig
from doorbench.data.reader import Recording, open_recording
from doorbench.data.topics import DEFAULT_TOPICS, Topics


@dataclass(frozen=True)
class RecordingSpec:
    path: Path
    labels: Path | None = None
    topics: Topics = DEFAULT_TOPICS
    camera: Camera | None = None  # instead of the recording's camera metadata (--camera FILE)
    tolerance_s: float = 0.05
    max_delay_s: float = 1.0
    rig: Rig | None = None  # rig values over the camera's (--rig FILE without --camera)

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
        )
