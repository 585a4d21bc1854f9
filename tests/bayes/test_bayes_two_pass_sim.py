"""Lee §4.3 end to end on the simulator's two-pass scenario (all doors closed, then some
opened), through an MCAP recording: every door the world opens for the second pass shows
the open/close change (OC) there, its p(door) rises and its entropy falls; doors that stay
closed show no change; walls stay walls. Vertical lines from the truth areas' ends, so the
test measures the classifier and not the line detector."""

from __future__ import annotations

from pathlib import Path

import pytest

from doorbench.bayes.experiment import evaluate_recording
from doorbench.bayes.params import BayesParams
from doorbench.data.reader import open_recording

sim = pytest.importorskip("doorbench.sim.simulate")
sim_world = pytest.importorskip("doorbench.sim.world")


def test_doors_opened_between_passes(tmp_path: Path) -> None:
    rec = tmp_path / "two-pass.mcap"
    sim.simulate(rec, scenarios=["two-pass"], frames=80, progress=False)
    opened = set(sim_world.default_world().two_pass_open)
    result = evaluate_recording(
        open_recording(rec), BayesParams(vertical_lines="truth"), progress=False
    )
    c = result.comparison
    assert not c.empty
    doors_opened = c[c["group"] == "door opened"]
    assert len(doors_opened) >= 1
    ids = set(result.areas[result.areas["truth"] == "door"]["truth_id"])
    assert ids & opened
    assert (doors_opened["OC_2"] == True).all()  # noqa: E712
    assert (doors_opened["p_door_2"] > doors_opened["p_door_1"]).all()
    assert (doors_opened["entropy_2"] < doors_opened["entropy_1"]).all()
    closed = c[c["group"] == "door stayed closed"]
    assert len(closed) >= 1
    assert (closed["OC_2"] == False).all()  # noqa: E712
    walls = c[c["group"] == "wall"]
    assert len(walls) >= 1
    assert (walls[["decision_1", "decision_2"]] != "door").all().all()
