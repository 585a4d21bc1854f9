"""Many episodes: the same results and recordings on one process or two."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from doorbench.traverse.episodes import draw_episode
from doorbench.traverse.params import EpisodeParams, TraverseParams
from doorbench.traverse.run import Execution, recording_name, run_episodes

# short episodes: closed doors 1 m ahead, refused after the turn
SHORT = dataclasses.replace(
    TraverseParams(),
    episodes=EpisodeParams(start_distance=(1.0, 1.1), closed_share=1.0, ajar_share=0.0),
)


def test_episodes_are_drawn_from_the_seed_alone() -> None:
    assert draw_episode(3, 1) == draw_episode(3, 1)
    assert draw_episode(3, 1) != draw_episode(3, 2)


def test_one_or_two_workers_give_identical_episodes(tmp_path: Path) -> None:
    runs = {}
    for workers in (1, 2):
        out = tmp_path / str(workers)
        runs[workers] = run_episodes(
            2, 5, SHORT, "oracle", out, Execution(workers=workers, progress=False)
        )
    assert repr(runs[1]) == repr(runs[2])  # every float to the bit (NaN != NaN under ==)
    assert [r.index for r in runs[1]] == [0, 1]
    for i in (0, 1):
        name = recording_name("oracle", i)
        assert (tmp_path / "1" / name).read_bytes() == (tmp_path / "2" / name).read_bytes()
