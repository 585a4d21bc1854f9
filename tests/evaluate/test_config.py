"""The composite parameters: YAML round trip, partial files, unknown keys named."""

from pathlib import Path

import pytest

from doorbench import config
from doorbench.errors import DoorbenchError


def test_defaults_round_trip_through_yaml(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    config.save(config.Params(), path)
    assert config.load(path) == config.Params()


def test_a_partial_file_changes_only_its_keys(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text("match:\n  bearing_tolerance_deg: 5\ndetector:\n  extractor: lsd\n")
    p = config.load(path)
    assert p.match.bearing_tolerance_deg == 5.0
    assert p.detector.extractor == "lsd"
    assert p.tracker == config.Params().tracker
    assert p.detector.edges == config.Params().detector.edges


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("match:\n  bearing_tolerance: 5\n", "match.bearing_tolerance"),
        ("matching:\n  bearing_tolerance_deg: 5\n", "matching"),
        ("detector:\n  extractor: canny\n", "detector.extractor"),
        ("match:\n  bearing_tolerance_deg: -2\n", "bearing_tolerance_deg"),
    ],
)
def test_bad_keys_and_values_are_named_with_the_file(tmp_path: Path, text: str, named: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(DoorbenchError, match=named) as err:
        config.load(path)
    assert str(path) in str(err.value)
