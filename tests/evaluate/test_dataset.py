"""Dataset runs on a small recording written by the test: determinism and skipped parts."""

import json
import math
from pathlib import Path

import pytest
from eval_recording import CAMERA, label_at, labels, stamp, write_recording

from doorbench.config import Params
from doorbench.data.jsonl import write_labels
from doorbench.data.reader import open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.detect.pipeline import detect
from doorbench.evaluate.dataset import CHUNK, run_dataset
from doorbench.evaluate.summary import summarise
from doorbench.report.outputs import jsonable


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("rec") / "small.mcap", frames=6)


def test_metrics_identical_with_one_and_two_workers(tmp_path: Path) -> None:
    """Frames go to the workers in blocks of CHUNK: three blocks over two workers, so the
    results of both are merged back into frame order."""
    n = 2 * CHUNK + 5
    rec = write_recording(tmp_path / "blocks.mcap", frames=n)
    one = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    two = summarise(run_dataset(RecordingSpec(rec), Params(), workers=2, progress=False))
    assert json.dumps(jsonable(one.metrics), sort_keys=True) == json.dumps(
        jsonable(two.metrics), sort_keys=True
    )
    assert list(two.frames.frame) == list(range(n))
    for table in ("frames", "labels", "detections", "matches"):
        assert getattr(one, table).equals(getattr(two, table)), table
    assert one.multiframe is not None and two.multiframe is not None
    assert one.multiframe.tracks.equals(two.multiframe.tracks)
    assert one.metrics["frame_by_frame"]["split"]["recall"]["k"] > 0  # not an empty run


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


def _by_hand(rec: Path) -> dict[str, tuple[int, int]]:
    """(k, n) of the headline rates, counted here: the detector (split extractor, configured
    patterns) on each image read back; a detection is a hit when the posts it has lie within
    the 3 degree tolerance of the door's true posts (paired either way round, design notes'
    Match). Every frame's one door is counted (2.2 m away, pattern a); one hit per door."""
    p = Params()
    tol = math.radians(p.match.bearing_tolerance_deg)
    tp = fp = missed = 0
    frames = list(open_recording(rec).frames())
    for f in frames:
        t0, t1 = label_at(0.2 + 0.12 * f.index).post_bearing
        dets = detect(f.image, CAMERA, p.detector)
        hit = False
        for d in dets:
            e = [[abs(math.remainder(b - t, math.tau)) for t in (t0, t1)]
                 for b, has in zip(d.post_bearing, d.post_present, strict=True) if has]  # fmt: skip
            cost = min(max(e[0][0], e[1][1]), max(e[0][1], e[1][0])) if len(e) == 2 else min(e[0])
            hit = hit or cost <= tol
        tp += hit
        fp += len(dets) - hit
        missed += not hit
    return {
        "precision": (tp, tp + fp),
        "recall": (tp, len(frames)),
        "images_with_missed_door": (missed, len(frames)),
    }


def _headline(fbf: dict) -> dict[str, tuple[int, int]]:
    rates = {"precision": fbf["precision"], "recall": fbf["recall"],
             "images_with_missed_door": fbf["paper_rates"]["images_with_missed_door"]}  # fmt: skip
    for r in rates.values():
        assert r["value"] == pytest.approx(r["k"] / r["n"])
    return {k: (r["k"], r["n"]) for k, r in rates.items()}


def test_recording_without_odometry_still_gets_frame_by_frame(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "noodom.mcap", frames=3, odometry=False)
    ev = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    assert "odometry" in ev.skipped["ekf"]
    assert ev.metrics["skipped"]["ekf"] == ev.skipped["ekf"]
    fbf = ev.metrics["frame_by_frame"]["split"]
    assert fbf["recall"]["n"] == 3 and fbf["recall"]["k"] >= 1
    assert _headline(fbf) == _by_hand(rec)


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
    assert _headline(ev.metrics["frame_by_frame"]["split"]) == _by_hand(rec)
    # the same images with the same labels in the file: the same figures, every one of them
    inline = write_recording(tmp_path / "inline.mcap", frames=3, odometry=False)
    same = summarise(run_dataset(RecordingSpec(inline), Params(), workers=1, progress=False))
    assert json.dumps(jsonable(ev.metrics["frame_by_frame"]), sort_keys=True) == json.dumps(
        jsonable(same.metrics["frame_by_frame"]), sort_keys=True
    )
