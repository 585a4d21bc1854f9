"""Matching of detections to labelled doors on cases computed by hand (design notes, Match)."""

import math

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from doorbench.errors import DoorbenchError
from doorbench.evaluate.matching import (
    FrameDoors,
    MatchParams,
    _assign,
    in_span,
    match_frame,
    pair_cost,
)
from doorbench.params import from_mapping
from doorbench.records import Detection, DoorLabel

DEG = math.radians(1.0)
P = MatchParams()  # tolerance 3 degrees


def door(id_: str, b0: float, b1: float, pattern: str = "d", visible=(True, True)) -> DoorLabel:
    return DoorLabel(id=id_, post_bearing=(b0, b1), post_visible=visible, pattern=pattern)


def det(b0: float, b1: float, present=(True, True), pattern: str = "d") -> Detection:
    return Detection(pattern=pattern, post_present=present, post_bearing=(b0, b1))


def test_cost_is_the_largest_post_error() -> None:
    assert pair_cost(det(0.5 + 1 * DEG, 0.9 - 2 * DEG), door("A", 0.5, 0.9)) == pytest.approx(
        2 * DEG
    )


def test_cost_wraps_across_pi() -> None:
    # posts straddle the rear of the robot: 179 deg and -179 deg; the detection is 1 deg off each
    d = det(math.radians(178.0), math.radians(-178.0))
    lab = door("A", math.radians(179.0), math.radians(-179.0))
    assert pair_cost(d, lab) == pytest.approx(1 * DEG)
    m = match_frame([d], [lab], P)
    assert len(m.true_positives) == 1 and not m.false_positives and not m.false_negatives


def test_single_post_detection_is_compared_with_the_nearest_visible_post() -> None:
    lab = door("A", 0.0, 0.4)
    assert pair_cost(det(0.0, 0.4 + DEG, present=(False, True)), lab) == pytest.approx(DEG)
    assert pair_cost(det(0.4 + DEG, 0.0, present=(True, False)), lab) == pytest.approx(DEG)
    # a two-post detection of a door with one visible post: only the shared post counts
    one = door("B", 0.0, 0.4, visible=(True, False))
    assert pair_cost(det(0.0 + DEG, 1.0), one) == pytest.approx(DEG)


def test_outside_the_tolerance_is_a_false_positive_and_a_miss() -> None:
    m = match_frame([det(0.0, 0.5 + 3.5 * DEG)], [door("A", 0.0, 0.5)], P)
    assert m.true_positives == () and m.false_positives == (0,) and m.false_negatives == (0,)
    wide = MatchParams(bearing_tolerance_deg=4.0)
    assert (
        len(match_frame([det(0.0, 0.5 + 3.5 * DEG)], [door("A", 0.0, 0.5)], wide).true_positives)
        == 1
    )


def test_assignment_tie_two_identical_detections_one_door() -> None:
    d = det(1.0, 1.5)
    m = match_frame([d, d], [door("A", 1.0, 1.5)], P)
    assert len(m.true_positives) == 1 and len(m.false_positives) == 1
    assert {m.true_positives[0].det, m.false_positives[0]} == {0, 1}
    assert m.false_negatives == ()


def test_assignment_tie_one_detection_between_two_doors() -> None:
    # the detection is 1 deg from each door: it is one true positive, the other door a miss
    m = match_frame([det(0.0, 1.0)], [door("A", -DEG, 1.0 - DEG), door("B", DEG, 1.0 + DEG)], P)
    assert len(m.true_positives) == 1 and len(m.false_negatives) == 1 and not m.false_positives


def test_detection_that_could_match_two_doors_frees_the_other() -> None:
    # doors A and B 2.3 deg apart; det 0 sits exactly on B (2.3 deg from A), det 1 is 2.5 deg
    # from B and 4.8 deg from A. Nearest-first would pair det 0-B and leave det 1 and A
    # unmatched; the assignment must pair det 0-A and det 1-B (two true positives).
    a, b = door("A", 0.0, 0.3), door("B", 2.3 * DEG, 0.3 + 2.3 * DEG)
    d0 = det(2.3 * DEG, 0.3 + 2.3 * DEG)
    d1 = det(4.8 * DEG, 0.3 + 4.8 * DEG)
    m = match_frame([d0, d1], [a, b], P)
    assert [(p.det, p.door) for p in m.true_positives] == [(0, 0), (1, 1)]
    assert m.true_positives[0].error == pytest.approx(2.3 * DEG)
    assert m.true_positives[1].error == pytest.approx(2.5 * DEG)
    assert not m.false_positives and not m.false_negatives


def test_detection_of_a_non_detectable_door_is_neither_hit_nor_false() -> None:
    hidden = door("H", 2.0, 2.4, pattern="")
    seen = door("S", -1.0, -0.5)
    m = match_frame([det(2.0, 2.4)], [hidden, seen], P)
    assert m.true_positives == () and m.false_positives == ()
    assert [(p.det, p.door) for p in m.ignored] == [(0, 0)]
    assert m.false_negatives == (1,)  # the detectable one was missed
    # and a non-detectable door that nobody found is not a miss
    assert match_frame([], [hidden], P).false_negatives == ()


def test_detectable_doors_are_matched_before_non_detectable_ones() -> None:
    # the detection is 0.5 deg from a non-detectable door and 2 deg from a detectable one
    hidden = door("H", 0.5 * DEG, 0.4 + 0.5 * DEG, pattern="")
    seen = door("S", 2 * DEG, 0.4 + 2 * DEG)
    m = match_frame([det(0.0, 0.4)], [hidden, seen], P)
    assert [(p.det, p.door) for p in m.true_positives] == [(0, 1)] and m.ignored == ()


def test_span_wraps_and_has_a_margin() -> None:
    span = (math.radians(170.0), math.radians(-170.0))  # 20 deg across the rear
    assert in_span(math.pi, span, 0.0)
    assert not in_span(0.0, span, 0.0)
    assert in_span(math.radians(168.0), span, 3 * DEG)
    assert not in_span(math.radians(168.0), span, 1 * DEG)


def test_match_params_reject_bad_values_naming_the_key() -> None:
    with pytest.raises(DoorbenchError, match="bearing_tolerance"):
        from_mapping(MatchParams, {"bearing_tolerance_deg": -1.0})
    with pytest.raises(DoorbenchError, match="tolerance_degs"):
        from_mapping(MatchParams, {"tolerance_degs": 2.0})


def test_doors_beyond_the_range_are_neither_hits_nor_misses() -> None:
    far = DoorLabel("F", (0.0, 0.2), pattern="a", distance=P.max_distance_m + 0.5)
    near = DoorLabel("N", (1.0, 1.3), pattern="a", distance=P.max_distance_m - 0.5)
    found = match_frame([det(0.0, 0.2)], [far, near], P)
    assert [(p.det, p.door) for p in found.ignored] == [(0, 0)]
    assert found.true_positives == () and found.false_positives == ()
    assert found.false_negatives == (1,) and found.unseen == ()
    missed = match_frame([], [far, near], P)
    assert missed.false_negatives == (1,) and missed.unseen == (0,)
    wider = MatchParams(max_distance_m=10.0)
    assert match_frame([], [far, near], wider).false_negatives == (0, 1)


def _assign_reference(sub: np.ndarray, tol: float) -> set[tuple[int, int]]:
    """Reference assignment: scipy's solver on every problem, then the feasibility filter."""
    if sub.size == 0:
        return set()
    feasible = sub <= tol
    big = tol * (min(sub.shape) + 1) + 1.0
    rows, cols = linear_sum_assignment(np.where(feasible, sub, big))
    return {(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if feasible[r, c]}


def test_assignment_without_the_solver_is_what_the_solver_keeps() -> None:
    # small problems with many ties (costs on a coarse grid, infinities, equal rows)
    rng = np.random.default_rng(7)
    tol, direct = 0.5, 0
    for _ in range(3000):
        n, m = int(rng.integers(0, 6)), int(rng.integers(0, 5))
        costs = rng.choice([0.0, 0.25, 0.5, 0.75, 1.0, np.inf], size=(n, m))
        if n > 1 and rng.random() < 0.3:
            costs[1] = costs[0]
        rows = sorted(rng.choice(n, int(rng.integers(0, n + 1)), replace=False).tolist())
        cols = sorted(rng.choice(m, int(rng.integers(0, m + 1)), replace=False).tolist())
        got = _assign(costs, costs.tolist(), rows, cols, tol)
        sub = costs[np.ix_(rows, cols)]
        want = {(rows[r], cols[c]) for r, c in _assign_reference(sub, tol)}
        assert {(i, j) for i, j, _ in got} == want
        assert all(e == costs[i, j] for i, j, e in got)
        hits = sub <= tol
        direct += bool((hits.sum(axis=0) <= 1).all() and (hits.sum(axis=1) <= 1).all())
    assert direct > 1000  # the case without the solver was exercised


def _costs_reference(d, d_has, lab, lab_has) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Reference cost matrix as array formulas (for the compiled choice in ``_pair_costs``)."""
    lab_has = lab_has.copy()
    lab_has[~lab_has.any(axis=1)] = True
    diff = d[:, None, :, None] - lab[None, :, None, :]
    err = np.abs(np.arctan2(np.sin(diff), np.cos(diff)))
    shared = d_has[:, None, :, None] & lab_has[None, :, None, :]
    one = np.where(shared, err, np.inf).min(axis=(2, 3))
    paired = np.minimum(
        np.maximum(err[..., 0, 0], err[..., 1, 1]), np.maximum(err[..., 0, 1], err[..., 1, 0])
    )
    two = np.logical_and.outer(d_has.all(axis=1), lab_has.all(axis=1))
    return np.where(two, paired, one)


def test_costs_are_bit_for_bit_the_array_formula() -> None:
    rng = np.random.default_rng(3)
    for _ in range(300):
        n, m = int(rng.integers(1, 6)), int(rng.integers(1, 8))
        d = rng.uniform(-np.pi, np.pi, (n, 2))
        lab = rng.uniform(-np.pi, np.pi, (m, 2))
        d[rng.random((n, 2)) < 0.1] = np.nan
        d_has, lab_has = rng.random((n, 2)) < 0.7, rng.random((m, 2)) < 0.7
        dets = [det(*b, present=tuple(h)) for b, h in zip(d.tolist(), d_has.tolist(), strict=True)]
        doors = [
            door(str(j), *b, visible=tuple(h))
            for j, (b, h) in enumerate(zip(lab.tolist(), lab_has.tolist(), strict=True))
        ]
        got = FrameDoors.of(doors, P).costs(dets)
        want = _costs_reference(d, d_has, lab, lab_has)
        assert np.array_equal(got.view(np.uint64), want.view(np.uint64)) or np.array_equal(
            got, want, equal_nan=True
        )


def test_a_pair_exactly_at_the_tolerance_counts_and_one_ulp_beyond_does_not() -> None:
    tol = math.radians(P.bearing_tolerance_deg)
    lab = door("A", 0.0, 0.5)
    at = det(tol, 0.5)
    assert pair_cost(at, lab) == tol  # the error is exactly the tolerance
    m = match_frame([at], [lab], P)
    assert [p.det for p in m.true_positives] == [0] and not m.false_positives
    beyond = det(math.nextafter(tol, 1.0), 0.5)
    assert pair_cost(beyond, lab) > tol
    m = match_frame([beyond], [lab], P)
    assert m.true_positives == () and m.false_positives == (0,) and m.false_negatives == (0,)


def test_a_door_exactly_at_the_range_is_counted_and_one_just_beyond_is_not() -> None:
    at = DoorLabel("A", (0.0, 0.5), pattern="d", distance=P.max_distance_m)
    beyond = DoorLabel("B", (0.0, 0.5), pattern="d", distance=math.nextafter(P.max_distance_m, 9))
    hit = match_frame([det(0.0, 0.5)], [at], P)
    assert len(hit.true_positives) == 1 and not hit.false_negatives
    assert match_frame([], [at], P).false_negatives == (0,)  # missed: a miss
    ignored = match_frame([det(0.0, 0.5)], [beyond], P)
    assert not ignored.true_positives and not ignored.false_positives
    assert [p.det for p in ignored.ignored] == [0]
    unseen = match_frame([], [beyond], P)
    assert unseen.false_negatives == () and unseen.unseen == (0,)  # not a miss


def test_a_nan_bearing_matches_nothing_and_takes_no_door_from_a_good_detection() -> None:
    lab = door("A", 1.0, 1.5)
    nan = det(math.nan, 1.5)
    m = match_frame([nan], [lab], P)
    assert m.true_positives == () and m.false_positives == (0,) and m.false_negatives == (0,)
    # with two good detections of the door the solver runs, NaN costs in its matrix
    good = det(1.0 + DEG, 1.5)
    m = match_frame([nan, good, det(1.0 - 2 * DEG, 1.5)], [lab], P)
    assert [(p.det, p.door) for p in m.true_positives] == [(1, 0)]
    assert m.false_positives == (0, 2) and m.false_negatives == ()
    one_post = det(math.nan, 1.5 + DEG, present=(False, True))  # the absent post's NaN: unused
    assert len(match_frame([one_post], [lab], P).true_positives) == 1


def test_a_one_post_detection_across_plus_minus_pi() -> None:
    """Door posts at 170 deg and -179 deg (the doorway spans the rear, through pi); a
    detection of post 1 only, at 179.5 deg: 1.5 deg from -179 deg across pi, 9.5 deg from
    170 deg."""
    lab = door("A", math.radians(170.0), math.radians(-179.0))
    one = det(0.0, math.radians(179.5), present=(False, True))
    assert pair_cost(one, lab) == pytest.approx(math.radians(1.5))
    m = match_frame([one], [lab], P)
    assert len(m.true_positives) == 1 and m.true_positives[0].error == pytest.approx(1.5 * DEG)
    other_side = det(math.radians(-174.0), 0.0, present=(True, False))  # 5 deg past -179
    assert pair_cost(other_side, lab) == pytest.approx(math.radians(5.0))
    assert match_frame([other_side], [lab], P).false_positives == (0,)
