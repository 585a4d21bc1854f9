"""The closed loop as a tuning objective: ``doorbench tune``'s search on traversal episodes."""

from __future__ import annotations

import math

import pytest

from doorbench.errors import DoorbenchError
from doorbench.evaluate.traversal import summarise
from doorbench.traverse.params import TraverseParams
from doorbench.traverse.run import Execution as RunExecution
from doorbench.traverse.run import run_episodes
from doorbench.tune.sweep import Execution, MemoryStore, SearchSpace
from doorbench.tune.traversal import Episodes, TraversalEvaluator
from doorbench.tune.tuning import Objective, TuneSettings, tune


def test_traversal_objectives_parse() -> None:
    assert Objective.parse("traverse_success").figure == "success"
    assert isinstance(Objective.parse("traverse_correct").evaluator(), TraversalEvaluator)
    with pytest.raises(DoorbenchError, match="traverse_success"):
        Objective.parse("traverse")


def test_a_traversal_timeout_too_short_to_pass_loses_the_search() -> None:
    """Episode 0 of series 0 is an open door the oracle passes in 10-16 s; a traversal cut
    off after 0.5 s cannot pass it, whatever else happens. The search must pick 15 s, and its
    figures are those of ``doorbench traverse`` on the same episode."""
    base = TraverseParams()
    space = SearchSpace.from_mapping({"passing.timeout_s": {"grid": [0.5, 15.0]}}, base=base)
    train = Episodes(seed=0, runs=1, perception="oracle")
    result = tune(
        space, Objective.parse("traverse_success"), base, train, MemoryStore(),
        settings=TuneSettings(method="grid"), execution=Execution(progress=False),
    )  # fmt: skip
    assert result.best.passing.timeout_s == 15.0
    rows = result.table.set_index("passing.timeout_s")
    assert rows.loc[0.5, "success"] == 0.0 and rows.loc[0.5, "failed: servo oscillation"] == 1
    direct = summarise(
        run_episodes(1, 0, base, "oracle", execution=RunExecution(progress=False)),
        base.passing,
        base.robot.width,
    )
    assert direct.success.k == 1
    assert rows.loc[15.0, "success"] == 1.0 and rows.loc[15.0, "passed"] == direct.success.k
    assert not math.isnan(rows.loc[15.0, "correct"])
