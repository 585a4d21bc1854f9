"""Detector parameters: paper defaults, YAML round trip, clear errors."""

import pytest

from doorbench.detect.pipeline import DetectorParams
from doorbench.errors import DoorbenchError
from doorbench.params import from_mapping, replace_path, to_mapping


def test_paper_defaults() -> None:
    p = DetectorParams()
    assert (p.edges.gaussian_size, p.edges.canny_sigma) == (9, 1.85)  # Posada §2.1
    assert (p.edges.canny_low, p.edges.canny_high) == (15.0, 30.0)
    assert p.lines.split_tolerance == 2.0  # §2.2
    assert (p.lines.vertical_max_deg, p.lines.horizontal_min_deg) == (15.0, 45.0)
    assert p.lines.lintel_length == (0.05, 0.20) and p.lines.lintel_radius == (0.17, 0.28)
    assert p.patterns.patterns_enabled == "abcdefgh"  # §2.3
    assert p.extractor == "split"


def test_round_trip_through_plain_mappings() -> None:
    p = replace_path(DetectorParams(), "patterns.patterns_enabled", "abcdefghij")
    p = replace_path(p, "extractor", "hough")
    assert from_mapping(DetectorParams, to_mapping(p)) == p


def test_bad_values_name_the_key() -> None:
    with pytest.raises(DoorbenchError, match="extractor"):
        replace_path(DetectorParams(), "extractor", "sobel")
    with pytest.raises(DoorbenchError, match="canny_sigmaa"):
        from_mapping(DetectorParams, {"edges": {"canny_sigmaa": 2.0}})
