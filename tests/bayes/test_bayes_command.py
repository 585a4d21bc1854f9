"""``doorbench bayes`` on a recording written with the data layer from the constructed
two-pass corridor (door A opens): files written, and the doors' p(door) in areas.csv are
the hand-computed values of Tables 2-6."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pandas as pd
import pytest
from test_bayes_experiment import _frames, _p, _truth

from doorbench.camera import OmniCamera
from doorbench.cli import main
from doorbench.data.writer import RecordingWriter
from doorbench.provenance import validate


def test_command_writes_the_report_with_hand_computed_doors(tmp_path: Path) -> None:
    rec = tmp_path / "two-pass.mcap"
    frames = _frames(0, set(), 0) + _frames(1, {"A"}, 100)
    with RecordingWriter(rec, OmniCamera(), {"scenario": "two-pass"}, image_format="png") as w:
        for i, f in enumerate(frames):
            stamp = (i + 1) * 100_000_000  # 0.1 s apart
            assert f.scan is not None and f.odom is not None
            w.write_frame(
                dataclasses.replace(
                    f,
                    stamp_ns=stamp,
                    scan=dataclasses.replace(f.scan, stamp_ns=stamp),
                    odom=dataclasses.replace(f.odom, stamp_ns=stamp),
                )
            )
        for t in (_truth(0, set()), _truth(1, {"A"})):
            w.write_areas(dataclasses.replace(t, stamp_ns=len(frames) * 100_000_000))
    out = tmp_path / "report"
    assert (
        main(["bayes", str(rec), "--out", str(out), "--vertical-lines", "truth", "--no-progress"])
        == 0
    )
    for name in (
        "metrics.json",
        "areas.csv",
        "comparison.csv",
        "threshold.csv",
        "report.html",
        "report.pdf",
        "bayes-passes-1.png",
        "bayes-threshold-1.png",
    ):
        assert (out / name).stat().st_size > 0, name
    areas = pd.read_csv(out / "areas.csv", keep_default_na=False)
    doors = areas[areas["truth"] == "door"].set_index(["truth_id", "pass"])["p_door"]
    closed = _p([1 / 1.8, 0.6, 0.91, 0.03, 0.5])
    opened = _p([1 / 1.8, 0.6, 0.91, 0.03, 0.94])
    assert doors[("A", 0)] == pytest.approx(closed, abs=2e-3)
    assert doors[("A", 1)] == pytest.approx(opened, abs=2e-3)
    assert doors[("B", 1)] == pytest.approx(closed, abs=2e-3)
    whole = json.loads((out / "metrics.json").read_text())
    validate(whole)  # the shipped schema, bayes-metrics-1
    metrics = whole["bayes"]
    assert metrics["accuracy"]["k"] == metrics["accuracy"]["n"]
    assert metrics["decision_changed"] == 1  # door A only
    assert not math.isnan(metrics["coverage"]["value"])
