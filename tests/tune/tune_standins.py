"""Small stand-ins for the sweep machinery tests: a two-stage parameter object, frames made
of random images, and an evaluator whose figures are known in closed form.

The evaluator computes an "upstream" value per frame (the image mean times ``edges.gain``,
cached by the upstream digest) and a "downstream" figure from it; ``score`` is therefore
``gain * mean(all images) * weight`` exactly, which the tests compute by hand. Every call
is logged (one line per evaluation) when ``log`` is set, so tests can count evaluations
across processes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.params import digest
from doorbench.records import Frame
from doorbench.tune.sweep import InMemoryFrames, StageCache, SweepData, config_hash


@dataclass(frozen=True)
class Edges:
    gain: float = 1.0


@dataclass(frozen=True)
class Lines:
    weight: float = 1.0
    mode: str = "split"


@dataclass(frozen=True)
class ToyParams:
    edges: Edges = field(default_factory=Edges)
    lines: Lines = field(default_factory=Lines)


def toy_frames(n: int = 4, seed: int = 0) -> InMemoryFrames:
    rng = np.random.default_rng(seed)
    frames = tuple(
        Frame(index=i, stamp_ns=i * 100_000_000, image=rng.integers(0, 256, (8, 8), dtype=np.uint8))
        for i in range(n)
    )
    return InMemoryFrames(OmniCamera(), frames, name=f"toy-{seed}")


def expected_score(params: ToyParams, source: InMemoryFrames) -> float:
    """The closed form of :class:`ToyEvaluator`'s score."""
    mean = float(np.mean([f.image.astype(float).mean() for f in source.frames]))
    return params.edges.gain * mean * params.lines.weight


@dataclass(frozen=True)
class ToyEvaluator:
    log: str | None = None
    delay_s: float = 0.0
    name: str = "toy"

    def group_key(self, params: ToyParams) -> str:
        return digest(params.edges)

    def __call__(self, params: ToyParams, data: SweepData, cache: StageCache) -> dict[str, float]:
        frames = data.frames
        if self.log:
            with Path(self.log).open("a") as f:
                f.write(config_hash(params) + "\n")
        time.sleep(self.delay_s)
        key = digest(params.edges)
        ups = [
            cache.get_or_compute(
                ("upstream", key, fr.index),
                lambda fr=fr: float(fr.image.astype(float).mean()) * params.edges.gain,
            )
            for fr in frames
        ]
        return {"score": float(np.mean(ups)) * params.lines.weight, "frames": float(len(frames))}
