"""The eval's Bayes section from the areas its workers observed beside the detector is the
same experiment as ``doorbench bayes`` reading and detecting every frame on its own
(``evaluate_recording``), on the simulator's two-pass scenario."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from doorbench.bayes.experiment import evaluate_recording, run_observed
from doorbench.config import Params
from doorbench.data.reader import open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.evaluate.dataset import run_dataset

sim = pytest.importorskip("doorbench.sim.simulate")


def test_observed_in_the_workers_equals_the_standalone_experiment(tmp_path: Path) -> None:
    rec = tmp_path / "two-pass.mcap"
    sim.simulate(rec, scenarios=["two-pass"], frames=40, progress=False)
    params = Params()
    result = run_dataset(RecordingSpec(rec), params, workers=2, progress=False)
    assert result.wall_areas
    observed = [f.bayes for f in result.frames if f.bayes is not None]
    assert len(observed) == len(result.frames)
    mine = run_observed(observed, result.wall_areas, params.bayes, "detector")
    alone = evaluate_recording(open_recording(rec), params.bayes, params.detector, progress=False)
    assert not alone.areas.empty and alone.frames_used > 0
    assert (mine.frames_used, mine.frames_skipped) == (alone.frames_used, alone.frames_skipped)
    pd.testing.assert_frame_equal(mine.areas, alone.areas)
    pd.testing.assert_frame_equal(mine.comparison, alone.comparison)
