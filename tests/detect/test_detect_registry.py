"""A line extractor declared in one file (this one) reaches the evaluation, its tables and the
command line without any edit to doorbench: the registry is the one place they list from."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from doorbench.camera import OmniCamera
from doorbench.cli import main
from doorbench.detect import registry
from doorbench.detect.edges import EdgeStage
from doorbench.detect.extractors import segments_as_contours
from doorbench.detect.linking import Contours, link_stage
from doorbench.detect.pipeline import DetectorParams, detect
from doorbench.errors import DoorbenchError

sys.path.insert(0, str(Path(__file__).parents[1] / "evaluate"))
from eval_recording import write_recording  # noqa: E402


def chords(edges: EdgeStage, camera: OmniCamera, params: object) -> Contours:
    """A toy extractor: each linked contour replaced by the chord between its ends."""
    ends = [np.r_[c[0], c[-1]] for c in link_stage(edges) if len(c) >= 2]
    return segments_as_contours(np.array(ends, float).reshape(-1, 4))


@pytest.fixture
def toy() -> Iterator[str]:
    registry.register_extractor(registry.LineExtractor("chords", "chords (toy)", chords))
    yield "chords"
    del registry.LINE_EXTRACTORS["chords"]


def test_a_registered_extractor_is_run_and_scored_by_eval(toy: str, tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "door.mcap", frames=6)
    out = tmp_path / "out"
    assert main(["eval", str(rec), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["frame_by_frame"]) == {"split", "lsd", "hough", "posada+geometry", toy}
    assert toy in set(pd.read_csv(out / "detections.csv").extractor)
    assert toy in (out / "report.html").read_text()
    # its figures are its own detections, matched like the others'
    n_labelled = metrics["frame_by_frame"]["split"]["recall"]["n"]
    assert metrics["frame_by_frame"][toy]["recall"]["n"] == n_labelled


def test_the_detector_runs_a_registered_extractor_by_name(toy: str) -> None:
    image = np.full((388, 388), 200, np.uint8)
    image[150:250, 60:64] = 20  # a dark radial-ish bar
    assert isinstance(detect(image, OmniCamera(), DetectorParams(extractor=toy)), list)


def test_an_unknown_extractor_is_refused_naming_the_known_ones() -> None:
    with pytest.raises(DoorbenchError, match=r"known: split, lsd, hough"):
        DetectorParams(extractor="sobel")


def test_a_name_is_registered_once(toy: str) -> None:
    with pytest.raises(DoorbenchError, match="already registered"):
        registry.register_extractor(registry.LineExtractor(toy, "again", chords))
