"""A recording and how to read it, as one frozen, picklable value a worker can re-open."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from doorbench.camera import OmniCamera
from doorbench.data.reader import Recording, open_recording
from doorbench.data.topics import DEFAULT_TOPICS, Topics


@dataclass(frozen=True)
class RecordingSpec:
    """``labels``: external JSON Lines labels; ``tolerance_s``: side messages to images;
    ``label_tolerance_s``: external label stamps to images (None: half a frame period)."""

    path: Path
    labels: Path | None = None
    topics: Topics = DEFAULT_TOPICS
    camera: OmniCamera | None = None
    tolerance_s: float = 0.05
    max_delay_s: float = 1.0
    label_tolerance_s: float | None = None

    def open(self, verify: bool = True) -> Recording:
        return open_recording(
            self.path,
            labels=self.labels,
            topics=self.topics,
            tolerance_s=self.tolerance_s,
            camera=self.camera,
            max_delay_s=self.max_delay_s,
            verify=verify,
            label_tolerance_s=self.label_tolerance_s,
        )
