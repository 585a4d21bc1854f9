"""Search spaces and configuration hashes."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import optuna
import pytest
from tune_standins import Edges, Lines, ToyParams

from doorbench.errors import DoorbenchError
from doorbench.params import canonical_json
from doorbench.tune.sweep import SearchSpace, apply, config_hash, get_path


def test_hash_is_sha256_of_sorted_compact_json() -> None:
    p = ToyParams(Edges(gain=2.5), Lines(weight=1.0, mode="lsd"))
    text = '{"edges":{"gain":2.5},"lines":{"mode":"lsd","weight":1.0}}'  # written by hand
    assert canonical_json(p) == text
    assert config_hash(p) == hashlib.sha256(text.encode()).hexdigest()


def test_hash_does_not_depend_on_how_values_were_set() -> None:
    a = apply(ToyParams(), {"lines.weight": 3, "edges.gain": 2})  # ints, set in one order
    b = apply(ToyParams(), {"edges.gain": 2.0, "lines.weight": 3.0})  # floats, other order
    assert a == b and config_hash(a) == config_hash(b)
    assert config_hash(a) != config_hash(apply(a, {"lines.weight": 3.0000001}))


def test_grid_is_the_cartesian_product_in_file_order() -> None:
    space = SearchSpace.from_mapping(
        {"edges.gain": {"grid": [1, 2]}, "lines.mode": {"choice": ["split", "lsd", "hough"]}},
        base=ToyParams(),
    )
    grid = space.grid()
    assert len(grid) == 6
    assert grid[0] == {"edges.gain": 1, "lines.mode": "split"}
    assert grid[-1] == {"edges.gain": 2, "lines.mode": "hough"}
    assert len({config_hash(apply(ToyParams(), g)) for g in grid}) == 6


def test_ranges_in_grid_and_random_search() -> None:
    space = SearchSpace.from_mapping(
        {
            "edges.gain": {"uniform": [1.0, 2.0], "steps": 5},
            "lines.weight": {"loguniform": [0.1, 10.0], "steps": 3},
        }
    )
    grid = space.grid()
    assert [g["edges.gain"] for g in grid[::3]] == [1.0, 1.25, 1.5, 1.75, 2.0]
    assert [g["lines.weight"] for g in grid[:3]] == pytest.approx([0.1, 1.0, 10.0])
    a, b = space.sample(50, seed=3), space.sample(50, seed=3)
    assert a == b
    gains = np.array([s["edges.gain"] for s in a])
    assert gains.min() >= 1.0 and gains.max() <= 2.0 and gains.std() > 0.1


def test_int_dimension_is_inclusive() -> None:
    space = SearchSpace.from_mapping({"edges.gain": {"int": [2, 4]}})
    assert [g["edges.gain"] for g in space.grid()] == [2, 3, 4]
    assert {s["edges.gain"] for s in space.sample(60, seed=0)} == {2, 3, 4}


def test_optuna_suggestions_stay_in_the_domain() -> None:
    space = SearchSpace.from_mapping(
        {"edges.gain": {"uniform": [1.0, 2.0]}, "lines.mode": {"choice": ["split", "lsd"]}}
    )
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    for _ in range(5):
        trial = study.ask()
        values = space.suggest(trial)
        assert 1.0 <= values["edges.gain"] <= 2.0 and values["lines.mode"] in ("split", "lsd")
        study.tell(trial, values["edges.gain"])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"edges.gian": {"grid": [1]}}, "edges.gian"),
        ({"edges.gain": [1, 2]}, "expected e.g."),
        ({"edges.gain": {"grid": [1], "uniform": [0, 1]}}, "exactly one"),
        ({"edges.gain": {"uniform": [2, 1]}}, "[low, high]"),
        ({"edges.gain": {"grid": ["x"]}}, "expected a number"),
        ({}, "expected a mapping"),
    ],
)
def test_bad_spaces_name_the_key(data: dict, message: str) -> None:
    with pytest.raises(DoorbenchError, match=None) as info:
        SearchSpace.from_mapping(data, where="space.yaml", base=ToyParams())
    assert message in str(info.value) and "space.yaml" in str(info.value)


def test_uniform_without_steps_is_refused_for_grid_search() -> None:
    space = SearchSpace.from_mapping({"edges.gain": {"uniform": [1.0, 2.0]}})
    with pytest.raises(DoorbenchError, match="steps"):
        space.grid()


def test_get_path_reads_dotted_names() -> None:
    p = ToyParams(Edges(gain=4.0))
    assert get_path(p, "edges.gain") == 4.0
    with pytest.raises(DoorbenchError, match="edges.nope"):
        get_path(p, "edges.nope")
    assert json.loads(canonical_json(p))["edges"]["gain"] == 4.0
