"""Typed, frozen parameter objects loaded from and saved to YAML, rejecting unknown keys.

Every stage has one frozen dataclass whose defaults are the paper's values, each with a
comment naming the section. :func:`from_mapping` builds (nested) dataclasses from plain
mappings with a message naming the offending key; :func:`to_mapping` is its inverse.

What a value may be is declared beside it, once, by its type: a field typed with one of the
range aliases below (``canny_sigma: Positive = 1.85``) or ``Annotated[float, Range(...)]``
is checked by :func:`from_mapping`, and every float must be finite, so ``canny_sigma: -1.85``
or ``split_tolerance: .nan`` is refused with the dotted key and the allowed range.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, TypeVar

import yaml

from doorbench.errors import DoorbenchError

T = TypeVar("T")


@dataclass(frozen=True)
class Range:
    """Closed (or, with ``*_open``, open) bounds of a number; ``None``: unbounded."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def contains(self, value: float) -> bool:
        lo_ok = self.lo is None or (value > self.lo if self.lo_open else value >= self.lo)
        hi_ok = self.hi is None or (value < self.hi if self.hi_open else value <= self.hi)
        return lo_ok and hi_ok

    def __str__(self) -> str:
        lo = "(-inf" if self.lo is None else f"{'(' if self.lo_open else '['}{self.lo:g}"
        hi = "inf)" if self.hi is None else f"{self.hi:g}{')' if self.hi_open else ']'}"
        return f"{lo}, {hi}"


Unbounded = "may be .inf"  # a marker: this upper bound may be given as .inf (a gate off)

# The ranges parameter fields are declared with (one mechanism for every parameter class).
Positive = Annotated[float, Range(0.0, None, lo_open=True)]
NonNegative = Annotated[float, Range(0.0, None)]
Fraction = Annotated[float, Range(0.0, 1.0)]  # shares, probabilities, fractions of a radius
OpenFraction = Annotated[float, Range(0.0, 1.0, lo_open=True, hi_open=True)]
Degrees90 = Annotated[float, Range(0.0, 90.0)]  # an angle between a line and an axis
ElevationDeg = Annotated[float, Range(-90.0, 90.0)]
Margin = Annotated[float, Range(0.0, 0.5, hi_open=True)]  # a share cut off at each side
LogBase = Annotated[float, Range(1.0, None, lo_open=True)]
PositiveOrInf = Annotated[float, Range(0.0, None, lo_open=True), Unbounded]
PositiveInt = Annotated[int, Range(1, None)]
NonNegativeInt = Annotated[int, Range(0, None)]


def _coerce(tp: Any, value: Any, key: str) -> Any:
    origin = typing.get_origin(tp)
    if origin is Annotated:
        base, *extras = typing.get_args(tp)
        if Unbounded in extras and value in (math.inf, float("inf")):
            return math.inf  # an upper bound given as .inf: the gate is off
        out = _coerce(base, value, key)
        for bound in (e for e in extras if isinstance(e, Range)):
            if not bound.contains(out):
                raise DoorbenchError(f"parameter {key}: {value!r} is outside {bound}")
        return out
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        if not isinstance(value, Mapping):
            raise DoorbenchError(f"parameter {key}: expected a mapping, got {value!r}")
        return from_mapping(tp, value, key)
    if origin in (typing.Union, types.UnionType):
        errors = []
        for arg in typing.get_args(tp):
            if arg is type(None):
                if value is None:
                    return None
                continue
            try:
                return _coerce(arg, value, key)
            except DoorbenchError as exc:
                errors.append(str(exc))
        raise DoorbenchError(errors[0] if errors else f"parameter {key}: bad value {value!r}")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list | tuple):
            raise DoorbenchError(f"parameter {key}: expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(args[0], v, f"{key}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise DoorbenchError(f"parameter {key}: expected {len(args)} values, got {value!r}")
        return tuple(
            _coerce(a, v, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=True))
        )
    if origin is typing.Literal:
        if value not in typing.get_args(tp):
            allowed = ", ".join(repr(a) for a in typing.get_args(tp))
            raise DoorbenchError(f"parameter {key}: {value!r} is not one of {allowed}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise DoorbenchError(f"parameter {key}: expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise DoorbenchError(f"parameter {key}: expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise DoorbenchError(f"parameter {key}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise DoorbenchError(f"parameter {key}: expected a finite number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise DoorbenchError(f"parameter {key}: expected a string, got {value!r}")
        return value
    return value


def from_mapping(cls: type[T], data: Mapping[str, Any], where: str = "") -> T:
    """Build dataclass ``cls`` from ``data``; unknown keys and bad values name the key."""
    hints = typing.get_type_hints(cls, include_extras=True)
    names = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - names)
    if unknown:
        prefix = f"{where}." if where else ""
        raise DoorbenchError(
            f"unknown parameter {prefix}{unknown[0]} (known: {', '.join(sorted(names))})"
        )
    kwargs = {}
    for name, value in data.items():
        key = f"{where}.{name}" if where else name
        kwargs[name] = _coerce(hints[name], value, key)
    try:
        obj = cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise DoorbenchError(f"parameters {where or cls.__name__}: {exc}") from exc
    return obj


def to_mapping(obj: Any) -> Any:
    """Plain YAML-ready mapping of a (nested) parameter dataclass."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_mapping(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple | list):
        return [to_mapping(v) for v in obj]
    return obj


def read_yaml(path: str | Path, what: str) -> Any:
    """The data of a YAML file (parameters, a world, a search space...); an unreadable or
    malformed file is one error naming the file and ``what`` was expected in it."""
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text())
    except OSError as exc:
        raise DoorbenchError(f"{path}: cannot read {what} ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise DoorbenchError(f"{path}: not valid YAML ({exc})") from exc


def _top_mapping(data: Any, where: str) -> dict[str, Any]:
    if not isinstance(data, Mapping):
        raise DoorbenchError(f"{where}: expected a mapping of parameters at the top level")
    return dict(data)


def parse_mapping(text: str, where: str) -> dict[str, Any]:
    """The top-level mapping of a YAML parameter text; errors name ``where`` it came from."""
    try:
        return _top_mapping(yaml.safe_load(text) or {}, where)
    except yaml.YAMLError as exc:
        raise DoorbenchError(f"{where}: not valid YAML ({exc})") from exc


def read_mapping(path: str | Path) -> dict[str, Any]:
    """The top-level mapping of a YAML parameter file; errors name the file."""
    return _top_mapping(read_yaml(path, "parameters") or {}, str(path))


def load_yaml(cls: type[T], path: str | Path) -> T:
    """Load parameters from a YAML file; errors name the file and the key."""
    data = read_mapping(path)
    try:
        return from_mapping(cls, data)
    except DoorbenchError as exc:
        raise DoorbenchError(f"{path}: {exc}") from exc


def save_yaml(obj: Any, path: str | Path) -> None:
    Path(path).write_text(yaml.safe_dump(to_mapping(obj), sort_keys=False))


def replace_path(obj: T, dotted: str, value: Any) -> T:
    """Copy of nested parameters with ``a.b.c`` set to ``value`` (validated like YAML)."""
    data = to_mapping(obj)
    node = data
    *parents, leaf = dotted.split(".")
    for name in parents:
        if not isinstance(node.get(name), dict):
            raise DoorbenchError(f"unknown parameter {dotted}")
        node = node[name]
    if leaf not in node:
        raise DoorbenchError(f"unknown parameter {dotted}")
    node[leaf] = to_mapping(value)
    return from_mapping(type(obj), data)


# ---- identity: what stage caches and sweep stores are keyed by ------------------------------
def canonical_json(obj: Any) -> str:
    """JSON of a (nested) parameter object with sorted keys and no whitespace: one text per
    set of values (floats keep their shortest round-trip repr, tuples become lists)."""
    return json.dumps(to_mapping(obj), sort_keys=True, separators=(",", ":"), allow_nan=True)


def digest(obj: Any) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of ``obj``."""
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()
