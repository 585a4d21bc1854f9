"""The closed loop as a tuning objective: the share of seeded episodes done right.

Posada §3.2 gives the behaviour but no gains (servo, approach) and §3.1 no triangulation
thresholds; ``doorbench traverse --space`` searches them with the same machinery as
``doorbench tune`` (:func:`doorbench.tune.tuning.tune`: grid, random or Optuna, the
resumable store, local processes or Dask, a held-out check). Here the "frames" are episodes
``0 .. runs - 1`` of a series (:class:`Episodes`, drawn from the seed alone,
:func:`doorbench.traverse.episodes.draw_episode`) and a configuration's figures are those
of ``doorbench traverse`` on them (:func:`doorbench.evaluate.traversal.summarise`). One
configuration's episodes run in one worker, one after another; configurations run in
parallel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from doorbench.camera import OmniCamera
from doorbench.evaluate.traversal import CAUSES, summarise
from doorbench.rates import Rate
from doorbench.traverse.episodes import draw_episode
from doorbench.traverse.loop import run_episode
from doorbench.traverse.params import Perception
from doorbench.tune.sweep import Figures, StageCache, SweepData

FIGURES = ("success", "closed_refused", "correct")  # what a traversal objective maximises


@dataclass(frozen=True)
class EpisodeData(SweepData):
    """What a worker evaluates a configuration on: a series of episodes (no frames; the
    episodes' camera is the simulator's, as in ``doorbench traverse``)."""

    seed: int = 0
    runs: int = 0
    perception: Perception = "oracle"


@dataclass(frozen=True)
class Episodes:
    """Episodes ``0 .. runs - 1`` of series ``seed`` with ``perception`` (a FrameSource)."""

    seed: int
    runs: int
    perception: Perception = "oracle"

    @property
    def key(self) -> str:
        return f"traverse:{self.perception}:seed={self.seed}:runs={self.runs}"

    def load(self) -> EpisodeData:
        return EpisodeData(OmniCamera(), (), (), self.seed, self.runs, self.perception)


def _share(rate: Rate) -> float:
    value = rate.value
    return float("nan") if value is None else value


@dataclass(frozen=True)
class TraversalEvaluator:
    """The figures of one ``TraverseParams`` configuration over the episodes."""

    name: str = "doorbench/traversal"

    def group_key(self, params: Any) -> str:
        return ""  # episodes share no stage outputs across configurations

    def __call__(self, params: Any, data: SweepData, cache: StageCache) -> Figures:
        if not isinstance(data, EpisodeData):
            raise TypeError("a traversal objective runs on Episodes, not on a recording")
        results = [
            run_episode(draw_episode(data.seed, i, params.episodes), params, data.perception)
            for i in range(data.runs)
        ]
        s = summarise(results, params.passing, params.robot.width)
        figures: Figures = {
            "success": _share(s.success),
            "closed_refused": _share(s.refused),
            "correct": _share(s.correct),
            "passed": float(s.success.k),
            "open_doors": float(s.success.n),
            "episodes": float(len(results)),
        }
        counts = {str(row.cause): int(row.episodes) for row in s.causes.itertuples()}
        figures |= {f"failed: {c}": float(counts.get(c, 0)) for c in CAUSES}
        return figures
