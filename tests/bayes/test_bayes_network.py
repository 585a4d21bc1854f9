"""Eq. (1)/(2) and the decision against hand computation from Lee's Tables 2-6."""

from __future__ import annotations

import dataclasses
import math

import pytest

from doorbench.bayes.network import Features, classify, entropy
from doorbench.bayes.params import BayesParams, Tables
from doorbench.errors import DoorbenchError
from doorbench.params import from_mapping, to_mapping


def test_tables_yaml_holds_the_papers_numbers() -> None:
    t = Tables()  # typed from the paper by hand, Tables 2-6 (defaults come from tables.yaml)
    assert (t.width_mean_mm, t.width_sd_mm, t.width_divisor) == (840.0, 127.4, 1.8)
    assert (t.frames_2, t.frames_1, t.frames_0) == (0.6, 0.5, 0.4)
    assert (t.depth_plus, t.depth_zero, t.depth_minus) == (0.5, 0.04, 0.91)
    assert (t.knob_exist, t.knob_not_exist) == (0.6, 0.03)
    assert (t.oc_change, t.oc_no_change) == (0.94, 0.5)


def test_standard_door_all_features_by_hand() -> None:
    # width 840 mm, two frames, depth -, knob, change: p(door|f) = 1/1.8, .6, .91, .6, .94
    door = (1 / 1.8) * 0.6 * 0.91 * 0.6 * 0.94
    wall = (1 - 1 / 1.8) * 0.4 * 0.09 * 0.4 * 0.06
    p = door / (door + wall)
    h = -p * math.log2(p) - (1 - p) * math.log2(1 - p)
    c = classify(Features(840.0, 2, "-", True, True), BayesParams())
    assert c.p_door == pytest.approx(p, rel=1e-12)
    assert c.p_door == pytest.approx(0.99776, abs=1e-5)
    assert c.entropy == pytest.approx(h, rel=1e-12)
    assert c.decision == "door"
    assert c.factors == pytest.approx((1 / 1.8, 0.6, 0.91, 0.6, 0.94))


def test_plain_wall_by_hand() -> None:
    # 2000 mm, no frames, flush, no knob, no change
    q = math.exp(-0.5 * ((2000 - 840) / 127.4) ** 2) / 1.8
    door = q * 0.4 * 0.04 * 0.03 * 0.5
    wall = (1 - q) * 0.6 * 0.96 * 0.97 * 0.5
    p = door / (door + wall)
    c = classify(Features(2000.0, 0, "0", False, False), BayesParams())
    assert c.p_door == pytest.approx(p, rel=1e-9)
    assert c.decision == "wall"


def test_width_far_off_gives_p_zero_and_zero_entropy() -> None:
    c = classify(Features(1e5, 2, "-", True, True), BayesParams())  # exp underflows to 0
    assert c.p_door == 0.0
    assert c.entropy == 0.0
    assert c.decision == "wall"


def test_maximum_entropy_is_one_bit_and_undecided() -> None:
    half = dataclasses.replace(
        Tables(),
        width_divisor=2.0,
        frames_2=0.5,
        depth_minus=0.5,
        knob_exist=0.5,
        oc_change=0.5,
    )
    c = classify(Features(840.0, 2, "-", True, True), BayesParams(tables=half))
    assert c.p_door == pytest.approx(0.5)
    assert c.entropy == pytest.approx(1.0)
    assert c.decision == "possible door"


def test_entropy_base_e_and_threshold_effect() -> None:
    p = 0.8
    assert float(entropy(p, math.e)) == pytest.approx(-(p * math.log(p) + 0.2 * math.log(0.2)))
    f = Features(700.0, 1, "-", False, False)  # a door without knob: middling p
    q = [math.exp(-0.5 * (140 / 127.4) ** 2) / 1.8, 0.5, 0.91, 0.03, 0.5]
    door = math.prod(q)
    wall = math.prod(1 - x for x in q)
    p = door / (door + wall)
    h = -p * math.log2(p) - (1 - p) * math.log2(1 - p)
    assert classify(f, BayesParams()).p_door == pytest.approx(p)
    assert classify(f, BayesParams(entropy_threshold=h + 1e-9)).decision == "wall"
    assert classify(f, BayesParams(entropy_threshold=h - 1e-9)).decision == "possible door"


def test_prior_and_mean_readings_by_hand() -> None:
    q = [1 / 1.8, 0.5, 0.04, 0.6, 0.5]  # 840 mm, one frame, flush, knob, no change
    f = Features(840.0, 1, "0", True, False)
    assert classify(f, BayesParams(combination="mean")).p_door == pytest.approx(sum(q) / 5)
    prior = 0.2  # naive Bayes: p(X|f1..5) ∝ p(X)^(1-5) prod p(X|fi)
    door = prior**-4 * math.prod(q)
    wall = (1 - prior) ** -4 * math.prod(1 - x for x in q)
    got = classify(f, BayesParams(door_prior=prior)).p_door
    assert got == pytest.approx(door / (door + wall))


def test_bad_values_name_the_key() -> None:
    data = to_mapping(Tables())
    data["knob_exist"] = 1.5
    with pytest.raises(DoorbenchError, match="knob_exist"):
        from_mapping(Tables, data, "tables")
    with pytest.raises(DoorbenchError, match="DF"):
        Features(840.0, 3, "-", True, True)
    partial = from_mapping(BayesParams, {"tables": {"knob_exist": 0.7}})  # the rest as printed
    assert (partial.tables.knob_exist, partial.tables.depth_minus) == (0.7, 0.91)
    with pytest.raises(DoorbenchError, match="entropy_base"):
        from_mapping(BayesParams, {"entropy_base": 1.0})
