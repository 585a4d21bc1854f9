"""Parameter objects: YAML round trip, unknown keys and bad values named."""

from dataclasses import dataclass, field
from typing import Literal

import pytest

from doorbench.errors import DoorbenchError
from doorbench.params import from_mapping, load_yaml, replace_path, save_yaml, to_mapping


@dataclass(frozen=True)
class Inner:
    sigma: float = 1.85
    thresholds: tuple[float, float] = (15.0, 30.0)
    mode: Literal["split", "lsd"] = "split"


@dataclass(frozen=True)
class Outer:
    inner: Inner = field(default_factory=Inner)
    frames: int = 3
    enabled: str = "abcdefgh"


def test_round_trip_through_yaml(tmp_path) -> None:
    p = Outer(inner=Inner(sigma=2.0, thresholds=(10.0, 20.0), mode="lsd"), frames=5)
    save_yaml(p, tmp_path / "p.yaml")
    assert load_yaml(Outer, tmp_path / "p.yaml") == p


def test_partial_mapping_keeps_defaults() -> None:
    assert from_mapping(Outer, {"inner": {"sigma": 1}}) == Outer(inner=Inner(sigma=1.0))


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"inner": {"sigmaa": 1.0}}, "unknown parameter inner.sigmaa"),
        ({"frames": 2.5}, "frames: expected an integer"),
        ({"frames": True}, "frames: expected an integer"),
        ({"inner": {"sigma": "big"}}, "inner.sigma: expected a number"),
        ({"inner": {"thresholds": [1.0]}}, r"inner.thresholds: expected 2 values"),
        ({"inner": {"mode": "hough"}}, "inner.mode: 'hough' is not one of"),
        ({"inner": 3}, "inner: expected a mapping"),
    ],
)
def test_bad_values_name_the_key(data, message) -> None:
    with pytest.raises(DoorbenchError, match=message):
        from_mapping(Outer, data)


def test_file_errors_name_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("frames: [unclosed\n")
    with pytest.raises(DoorbenchError, match="bad.yaml: not valid YAML"):
        load_yaml(Outer, bad)
    bad.write_text("inner:\n  nope: 1\n")
    with pytest.raises(DoorbenchError, match="bad.yaml: unknown parameter inner.nope"):
        load_yaml(Outer, bad)


def test_replace_path_validates_like_yaml() -> None:
    p = replace_path(Outer(), "inner.sigma", 2)
    assert p.inner.sigma == 2.0 and p.frames == 3
    assert to_mapping(replace_path(p, "enabled", "abcdefghij"))["enabled"] == "abcdefghij"
    with pytest.raises(DoorbenchError, match="unknown parameter inner.nope"):
        replace_path(Outer(), "inner.nope", 1)
