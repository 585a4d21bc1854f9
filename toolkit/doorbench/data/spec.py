"""What recording to read and how: one small picklable object built once from the command
line (:mod:`doorbench.data.arguments`) and handed to every command and worker."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from doorbench.camera import OmniCamera
from doorbench.data.reader import Recording, open_recording
from doorbench.data.topics import DEFAULT_TOPICS, Topics


@dataclass(frozen=True)
class RecordingSpec:
    """``rate_hz``: frame rate of a folder of images or a video (stamps ``i / rate``)."""

    path: Path
    labels: Path | None = None
    topics: Topics = DEFAULT_TOPICS
    camera: OmniCamera | None = None
    tolerance_s: float = 0.05
    max_delay_s: float = 1.0
    rate_hz: float | None = None

    def open(self, verify: bool = True) -> Recording:
        return open_recording(
            self.path,
            labels=self.labels,
            topics=self.topics,
            tolerance_s=self.tolerance_s,
            camera=self.camera,
            max_delay_s=self.max_delay_s,
            verify=verify,
            rate_hz=self.rate_hz,
        )
