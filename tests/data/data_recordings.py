"""Small recordings built by the tests themselves: synthetic 64x64 frames with known content.

(A module of its own, not conftest.py: other test folders have a conftest too.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.data.writer import RecordingWriter
from doorbench.records import (
    DistractorLabel,
    DoorLabel,
    Frame,
    FrameLabels,
    Odometry,
    Pose2D,
    Scan,
    Segment,
)

PERIOD_NS = 100_000_000  # 10 Hz


def synthetic_image(i: int, size: int = 64, noise: bool = False) -> np.ndarray:
    """A BGR frame unique to ``i``: gradients plus a moving square (or noise, incompressible)."""
    if noise:
        return np.random.default_rng(i).integers(0, 256, (size, size, 3), dtype=np.uint8)
    v, u = np.mgrid[0:size, 0:size]
    img = np.stack([(u * 4 + i) % 256, (v * 4) % 256, np.full_like(u, (i * 7) % 256)], axis=-1)
    img = img.astype(np.uint8)
    k = (i * 3) % (size - 8)
    img[k : k + 8, k : k + 8] = 255
    return img


def _wrapped(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def labels_for(i: int) -> FrameLabels:
    door = DoorLabel(
        id=f"door{i % 3}",
        post_bearing=(_wrapped(0.1 * i), _wrapped(0.1 * i + 0.4)),  # bearings are in [-pi, pi]
        post_segment=(Segment(10, 11, 12, 13 + i), Segment(20, 21, 22, 23)),
        post_visible=(True, i % 2 == 0),
        post_double=(i % 3 == 0, False),
        lintel_bearing=_wrapped(0.1 * i + 0.2),
        lintel_segment=Segment(1.5, 2.5, 3.5, 4.5),
        lintel_visible=i % 4 != 0,
        lintel_double=True,
        double_door=i % 5 == 0,
        pattern="abcdefghij"[i % 10] if i % 11 else "",
        state=("closed", "open", "ajar")[i % 3],
        open_angle=0.01 * i,
        distance=1.0 + 0.05 * i,
        width=0.9,
        contrast=0.5,
        occlusion=0.25 if i % 6 == 0 else 0.0,
        occluded_by="person1" if i % 6 == 0 else "",
        robot_in_door=Pose2D(0.3, -1.2 - 0.01 * i, 0.05 * i),
    )
    distractors = (DistractorLabel("person1", "person", (0.5, 0.7), 2.0),) if i % 2 else ()
    return FrameLabels(
        doors=(door,), distractors=distractors, sequence="corridor", pass_index=i % 2
    )


def make_frame(i: int, noise: bool = False, size: int = 64) -> Frame:
    t = 1_000_000_000 + i * PERIOD_NS
    return Frame(
        index=i,
        stamp_ns=t,
        image=synthetic_image(i, size, noise),
        labels=labels_for(i),
        odom=Odometry(t, Pose2D(0.1 * i, 0.02 * i, 0.01 * i)),
        scan=Scan(t, -np.pi, 2 * np.pi / 90, np.linspace(0.5, 5.0, 90) + 0.01 * i, 0.1, 8.0),
        ground_truth=Pose2D(0.1 * i + 0.01, 0.02 * i, 0.01 * i + 0.001),
    )


@dataclass
class Written:
    path: Path
    frames: list[Frame]
    counts: dict[str, int]


def write_recording(
    path: Path,
    n: int,
    image_format: str = "png",
    chunk_size: int = 16 * 1024,
    noise: bool = False,
    size: int = 64,
) -> Written:
    frames = [make_frame(i, noise, size) for i in range(n)]
    with RecordingWriter(
        path,
        OmniCamera.fitted(size),
        {"seed": "7", "schema": "1"},
        image_format=image_format,
        chunk_size=chunk_size,
    ) as w:
        for f in frames:
            w.write_frame(f)
    return Written(path, frames, dict(w.counts))
