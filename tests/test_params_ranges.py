"""Parameter values are checked against the range declared beside each field: a value outside
it, or any non-finite float, is a DoorbenchError naming the dotted key and the range; any value
inside it loads. Property tests (Hypothesis) over every ranged field of the composite."""

from __future__ import annotations

import dataclasses
import math
import re
import typing
from typing import Annotated, Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from doorbench.config import Params, load
from doorbench.errors import DoorbenchError
from doorbench.params import Range, from_mapping, replace_path, to_mapping


def _leaves(cls: type, prefix: str = "") -> list[tuple[str, Any]]:
    """(dotted key, type) of every scalar parameter, tuples entry by entry."""
    out = []
    hints = typing.get_type_hints(cls, include_extras=True)
    for f in dataclasses.fields(cls):
        tp, key = hints[f.name], prefix + f.name
        if dataclasses.is_dataclass(tp) and f.name != "table":
            out += _leaves(tp, key + ".")
        else:
            out.append((key, tp))
    return out


def _range(tp: Any) -> Range | None:
    if typing.get_origin(tp) is Annotated:
        return next((e for e in typing.get_args(tp)[1:] if isinstance(e, Range)), None)
    return None


def _ranged() -> list[tuple[str, int | None, Any, Range]]:
    """(key, tuple index or None, base type, range) of every field with a declared range."""
    out = []
    for key, tp in _leaves(Params):
        args = typing.get_args(tp) if typing.get_origin(tp) is tuple else ()
        if args and args[-1] is not Ellipsis:
            out += [
                (key, i, typing.get_args(a)[0], r) for i, a in enumerate(args) if (r := _range(a))
            ]
        elif args:
            if r := _range(args[0]):
                out.append((key, 0, typing.get_args(args[0])[0], r))
        elif r := _range(tp):
            out.append((key, None, typing.get_args(tp)[0], r))
    return out


RANGED = _ranged()


def test_the_reported_cases_are_refused_with_key_and_range(tmp_path) -> None:  # type: ignore[no-untyped-def]
    cases = {
        "detector:\n  edges:\n    canny_sigma: -1.85\n": r"detector\.edges\.canny_sigma: -1\.85 "
        r"is outside \(0, inf\)",
        "detector:\n  lines:\n    split_tolerance: .nan\n": r"detector\.lines\.split_tolerance: "
        "expected a finite number",
        "match:\n  confidence: 1.0\n": r"match\.confidence: 1\.0 is outside \(0, 1\)",
    }
    for text, message in cases.items():
        path = tmp_path / "p.yaml"
        path.write_text(text)
        with pytest.raises(DoorbenchError, match=message):
            load(path)
    assert len(RANGED) > 80  # nearly every number of every stage declares its range


def _value(key: str, index: int | None, value: Any) -> Params:
    if index is None:
        return replace_path(Params(), key, value)
    current = Params()
    for name in key.split("."):
        current = getattr(current, name)
    seq = list(current)  # type: ignore[call-overload]
    seq[index] = value
    return replace_path(Params(), key, seq)


def _outside(r: Range, kind: type) -> st.SearchStrategy[Any]:
    parts = []
    if r.lo is not None:
        below = st.floats(max_value=r.lo, exclude_max=not r.lo_open, allow_nan=False,
                          allow_infinity=False, min_value=r.lo - 1e6)  # fmt: skip
        parts.append(below.map(math.floor) if kind is int else below)
    if r.hi is not None:
        above = st.floats(min_value=r.hi, exclude_min=not r.hi_open, allow_nan=False,
                          allow_infinity=False, max_value=r.hi + 1e6)  # fmt: skip
        parts.append(above.map(math.ceil) if kind is int else above)
    return st.one_of(*parts)


ONE_SIDED = [c for c in RANGED if c[3].lo is not None or c[3].hi is not None]


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(ONE_SIDED), st.data())
def test_a_value_outside_its_range_names_the_key(case, data) -> None:  # type: ignore[no-untyped-def]
    key, index, kind, r = case
    value = data.draw(_outside(r, kind))
    if kind is int and r.contains(value):  # rounding an open float bound can land inside
        return
    where = key if index is None else f"{key}[{index}]"
    with pytest.raises(DoorbenchError, match=rf"parameter {re.escape(where)}: .* is outside"):
        _value(key, index, value)


@settings(max_examples=100, deadline=None)
@given(
    st.sampled_from([c for c in RANGED if c[2] is float]),
    st.sampled_from([math.nan, math.inf, -math.inf]),
)
def test_non_finite_floats_are_refused(case, value) -> None:  # type: ignore[no-untyped-def]
    key, index, _kind, _r = case
    if (key, index, value) == ("detector.patterns.door_width_m", 1, math.inf):
        assert _value(key, index, value).detector.patterns.door_width_m[1] == math.inf
        return  # the one upper bound that .inf switches off (the gate, Posada §2.3 readings)
    with pytest.raises(DoorbenchError, match=rf"parameter {re.escape(key)}.*: expected a finite"):
        _value(key, index, value)


def test_every_default_is_inside_its_range_and_round_trips_through_yaml() -> None:
    params = Params()
    assert from_mapping(Params, yaml.safe_load(yaml.safe_dump(to_mapping(params)))) == params
