"""Dataset runs on a small recording written by the test: determinism and skipped parts."""

import json
import math
from pathlib import Path

import pytest
from eval_recording import label_at, labels, stamp, write_recording

from doorbench.config import Params
from doorbench.data.jsonl import write_labels
from doorbench.data.spec import RecordingSpec
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.summary import summarise
from doorbench.report.outputs import jsonable


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("rec") / "small.mcap", frames=6)


def test_metrics_identical_with_one_and_two_workers(recording: Path) -> None:
    one = summarise(run_dataset(RecordingSpec(recording), Params(), workers=1, progress=False))
    two = summarise(run_dataset(RecordingSpec(recording), Params(), workers=2, progress=False))
    assert json.dumps(jsonable(one.metrics), sort_keys=True) == json.dumps(
        jsonable(two.metrics), sort_keys=True
    )
    assert one.matches.equals(two.matches)
    assert list(one.frames.frame) == list(range(6))


def test_tables_carry_the_recorded_truth(recording: Path) -> None:
    ev = summarise(run_dataset(RecordingSpec(recording), Params(), workers=1, progress=False))
    assert len(ev.labels) == 6 and set(ev.labels.door_id) == {"door<1>"}
    expect = label_at(0.2 + 0.12 * 3).post_bearing[0]
    assert ev.labels.post_bearing_0[3] == pytest.approx(expect, abs=1e-9)
    assert ev.frames.has_odom.all() and not ev.frames.has_scan.any()
    # every detectable door view has exactly one outcome in every extractor's configured run
    conf = ev.matches[ev.matches.run == "configured"]
    for e in ("split", "lsd", "hough"):
        rows = conf[(conf.extractor == e) & conf.outcome.isin(["tp", "fn"])]
        assert len(rows) == 6
    assert "scan-failsafe" in ev.skipped and "ekf" not in ev.skipped
    fbf = ev.metrics["frame_by_frame"]["split"]
    assert fbf["recall"]["n"] == 6
    assert not math.isnan(fbf["paper_rates"]["images_with_missed_door"]["value"])


def test_recording_without_odometry_still_gets_frame_by_frame(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "noodom.mcap", frames=3, odometry=False)
    ev = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    assert "odometry" in ev.skipped["ekf"]
    assert (
        "frame_by_frame" in ev.metrics and ev.metrics["frame_by_frame"]["split"]["recall"]["n"] == 3
    )
    assert ev.metrics["skipped"]["ekf"] == ev.skipped["ekf"]


def test_images_only_recording_with_external_labels(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "images.mcap", frames=3, odometry=False, labelled=False)
    bare = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    assert "no door labels" in bare.skipped["frame-by-frame"]
    assert "frame_by_frame" not in bare.metrics
    jsonl = tmp_path / "labels.jsonl"
    write_labels(jsonl, [(stamp(i), labels(i)) for i in range(3)])
    spec = RecordingSpec(rec, labels=jsonl)
    ev = summarise(run_dataset(spec, Params(), workers=1, progress=False))
    assert "frame-by-frame" not in ev.skipped and "ekf" in ev.skipped
    assert ev.metrics["frame_by_frame"]["split"]["recall"]["n"] == 3
