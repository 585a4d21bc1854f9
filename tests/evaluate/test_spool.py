"""Frame results streamed to disk (benchmark issue, item 4): the spool gives back what was put
in, and an evaluation whose frames and tables go part by part gives the figures of one built
at once, which in turn count what the test recording holds."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import pandas as pd
import pytest
from eval_recording import write_recording
from test_multiframe import drive

from doorbench.config import Params
from doorbench.data.spec import RecordingSpec
from doorbench.errors import DoorbenchError
from doorbench.evaluate import tables
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.spool import FrameSpool
from doorbench.evaluate.summary import summarise
from doorbench.report.outputs import jsonable


def test_the_spool_gives_back_every_frame_in_order_from_files() -> None:
    frames = drive(n=11)
    spool = FrameSpool(chunk=3)
    spool.extend(frames)
    assert len(spool) == 11 and list(spool) == frames
    assert len(list(spool.folder.iterdir())) == 3  # 3 + 3 + 3 on disk, 2 still pending
    assert [spool[i] for i in (0, 4, 8, 9, -1)] == [frames[i] for i in (0, 4, 8, 9, -1)]
    view = spool[2:10]
    assert list(view) == frames[2:10] and len(view) == 8
    assert list(view[3:]) == frames[5:10] and view[-1] == frames[9]
    with pytest.raises(IndexError):
        spool[11]
    back = pickle.loads(pickle.dumps(spool))  # to a worker and back: a new folder
    assert back.folder != spool.folder and list(back) == frames
    back.append(drive(n=12)[11])
    assert len(back) == 12


def test_a_frame_out_of_order_is_refused() -> None:
    frames = drive(n=3)
    spool = FrameSpool(chunk=2)
    spool.extend(frames[1:])
    with pytest.raises(DoorbenchError, match="frame 0 after frame 2"):
        spool.append(frames[0])


def _metrics_text(ev: object) -> str:
    return json.dumps(jsonable(ev.metrics), sort_keys=True)  # type: ignore[attr-defined]


def test_streamed_figures_equal_one_built_at_once_and_the_recording(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    n = 11
    rec = write_recording(tmp_path / "drive.mcap", frames=n)
    monkeypatch.setattr(tables, "CHUNK", 4)  # frames in three files, tables in three parts
    monkeypatch.setattr(tables, "ROWS", 5)  # tables of a stream of rows: 5 rows a part
    result = run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False)
    assert isinstance(result.frames, FrameSpool)
    assert len(list(result.frames.folder.iterdir())) == 2  # 4 + 4 on disk, 3 pending
    streamed = summarise(result)
    monkeypatch.setattr(tables, "CHUNK", 10**6)  # as before: every frame in memory, one part
    monkeypatch.setattr(tables, "ROWS", 10**6)
    whole = summarise(
        type(result)(**{**vars(result), "frames": list(result.frames)})  # a plain list
    )
    assert _metrics_text(streamed) == _metrics_text(whole)
    for name in ("frames", "labels", "detections", "matches"):
        pd.testing.assert_frame_equal(getattr(streamed, name), getattr(whole, name))
    assert streamed.multiframe is not None and whole.multiframe is not None
    pd.testing.assert_frame_equal(streamed.multiframe.estimates, whole.multiframe.estimates)
    assert streamed.mot is not None and whole.mot is not None
    pd.testing.assert_frame_equal(streamed.mot, whole.mot)
    # and they count what the recording holds: n frames, one labelled door in each, and in
    # every extractor's configured run exactly one outcome (hit or miss) for each view
    assert list(streamed.frames.frame) == list(range(n))
    assert len(streamed.labels) == n and streamed.metrics["detectable_doors"] == n
    conf = streamed.matches[streamed.matches.run == "configured"]
    for e in ("split", "lsd", "hough"):
        assert conf[(conf.extractor == e) & conf.outcome.isin(["tp", "fn"])].frame.tolist() == list(
            range(n)
        )
    assert streamed.metrics["frame_by_frame"]["split"]["recall"]["n"] == n
    assert streamed.metrics["frame_by_frame"]["split"]["recall"]["k"] > 0
