"""Label fields left unknown are counted and left out of the figures that need them; parts the
recording cannot support are skipped with the reason; verdicts on few frames are marked."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import pandas as pd
import pytest
from eval_recording import labels, stamp, write_recording

from doorbench.argtypes import non_negative_float, positive_int
from doorbench.commands.eval import summary_lines
from doorbench.config import Params
from doorbench.data.jsonl import write_labels
from doorbench.data.spec import RecordingSpec
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.matching import MatchParams, counted
from doorbench.evaluate.metrics import distance_bins, fn_cause
from doorbench.evaluate.multiframe import state_metrics
from doorbench.evaluate.summary import summarise
from doorbench.records import DoorLabel, FrameLabels
from doorbench.report.evaluation import ReportInput, baselines, frame_by_frame, papers_choices


def test_state_accuracy_counts_only_known_states() -> None:
    rows = pd.DataFrame(
        {
            "outcome": ["tp", "tp", "tp", "tp", "fn"],
            "label_state": ["closed", "ajar", "unknown", "open", "closed"],
            "det_state": ["closed", "open", "open", "closed", ""],
        }
    )
    st = state_metrics(rows, MatchParams())
    assert (st["accuracy"]["k"], st["accuracy"]["n"]) == (2, 3)  # ajar counts as open
    assert st["unknown_state"] == 1


def test_unknown_distances_fall_in_no_bin() -> None:
    bins = distance_bins(pd.Series([None, 0.5, None], dtype=object), (0.0, 1.0))
    assert bins.isna().tolist() == [True, False, True]


def test_rules_needing_an_unknown_field_do_not_apply() -> None:
    door = DoorLabel("d", (0.1, 0.5), pattern="a", distance=None, contrast=None)
    p = MatchParams()
    assert counted(door, p)  # unknown distance: nothing says it is beyond the range
    assert fn_cause(door, "abcdefgh", p) == "detector"
    assert fn_cause(dataclasses.replace(door, distance=9.0), "abcdefgh", p) == "distance"


def _unknowing(i: int) -> FrameLabels:
    """The recording's labels with frame i's state unknown for odd i, distance for i % 3 == 0."""
    lab = labels(i)
    door = lab.doors[0]
    door = dataclasses.replace(
        door,
        state=None if i % 2 else "closed",
        distance=None if i % 3 == 0 else door.distance,
    )
    return dataclasses.replace(lab, doors=(door,))


@pytest.fixture(scope="module")
def unlabelled(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("u") / "u.mcap", frames=6, labelled=False)


def test_unknown_fields_are_counted_in_the_metrics(unlabelled: Path, tmp_path: Path) -> None:
    jsonl = tmp_path / "l.jsonl"
    write_labels(jsonl, [(stamp(i) + 20_000_000, _unknowing(i)) for i in range(6)])  # 20 ms late
    spec = RecordingSpec(unlabelled, labels=jsonl)
    ev = summarise(run_dataset(spec, Params(), workers=1, progress=False))
    m = ev.metrics
    assert m["labelled_frames"] == 6
    assert m["unknown"] == {"door_views": 6, "state": 3, "open_angle": 0, "contrast": 0,
                            "double": 0, "distance": 2}  # fmt: skip
    split = m["frame_by_frame"]["split"]
    known = sum(b["recall"]["n"] for b in split["by_distance"])
    assert known + split["by_distance_unknown"] == split["recall"]["n"]
    assert split["by_distance_unknown"] == int(
        ((ev.matches.extractor == "split") & (ev.matches.run == "configured")
         & ev.matches.outcome.isin(["tp", "fn"]) & ev.matches.distance_m.isna()).sum()
    )  # fmt: skip
    assert m["external_labels"]["matched"] == 6 and m["external_labels"]["unmatched"] == 0
    assert m["verdicts"].startswith("too few frames (6)")
    console = "\n".join(summary_lines(ev, tmp_path, 1.0))
    assert "verdicts: too few frames (6)" in console
    assert "unknown in the labels: state 3, distance 2 (of 6 door views" in console


def test_no_labels_gives_a_detections_only_report(unlabelled: Path) -> None:
    ev = summarise(run_dataset(RecordingSpec(unlabelled), Params(), workers=1, progress=False))
    assert ev.skipped["frame-by-frame"].startswith("no labels")
    assert "frame_by_frame" not in ev.metrics and "verdicts" not in ev.metrics
    only = ev.metrics["detections_only"]
    for e in ("split", "lsd", "hough"):
        d = ev.detections[(ev.detections.extractor == e) & ev.detections.enabled]
        assert only[e]["detections"] == len(d)
        assert sum(only[e]["per_pattern"].values()) == len(d)
    inp = ReportInput(ev, unlabelled)
    (section,) = frame_by_frame(inp)
    assert section.id == "detections" and "no labels" in section.paragraphs[0]
    assert not section.skipped and section.tables
    (study,) = papers_choices(inp)
    assert study.skipped.startswith("no labels")
    split = only["split"]
    console = "\n".join(summary_lines(ev, unlabelled, 1.0))
    assert f"no labels, detections only: split {split['detections']} in " in console


def test_no_odometry_no_tracking_and_verdicts_marked(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "n.mcap", frames=4, odometry=False)
    ev = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    assert "odometry" in ev.skipped["multiframe"] and ev.multiframe is None
    assert "multiframe" not in ev.metrics
    (section,) = baselines(ReportInput(ev, rec))
    assert section.paragraphs[1].startswith("[too few frames (4)] ")


@pytest.mark.parametrize(
    ("parse", "text", "ok"),
    [(positive_int, "3", 3), (positive_int, "0", None), (positive_int, "-5", None),
     (positive_int, "2.5", None), (non_negative_float, "0", 0.0), (non_negative_float, "nan", None),
     (non_negative_float, "-0.1", None), (non_negative_float, "inf", None)],
)  # fmt: skip
def test_cli_number_types(parse, text, ok) -> None:  # type: ignore[no-untyped-def]
    if ok is None:
        with pytest.raises(argparse.ArgumentTypeError, match=repr(text)):
            parse(text)
    else:
        assert parse(text) == ok
