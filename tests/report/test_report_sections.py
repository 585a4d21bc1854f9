"""Two report sections against the test's own geometry: the EKF against the labels' robot
pose (Posada Fig. 5B) and the example frames, worst first."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import cv2
import numpy as np
import pytest
from eval_recording import POST0_X, POST1_X, WALL_Y, labels, stamp, write_recording

from doorbench.config import Params
from doorbench.data.jsonl import write_labels
from doorbench.data.reader import open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.summary import summarise
from doorbench.records import DoorLabel, FrameLabels
from doorbench.report.evaluation import ReportInput, ekf_section, example_frames


def _png(data: bytes) -> np.ndarray:
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    assert img is not None
    return img


def test_ekf_section_errors_are_against_the_robots_true_pose(tmp_path: Path) -> None:
    """The robot drives along x at 0.12 m per frame, 1.2 m from the wall: in the door frame
    it is at (x - door centre, -1.2, 0). The section's mean errors are those of the
    estimates against that pose, worked out here."""
    rec = write_recording(tmp_path / "ekf.mcap", frames=10)
    ev = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    section = ekf_section(ev)
    assert not section.skipped
    est = ev.multiframe.estimates if ev.multiframe is not None else None
    assert est is not None and len(est) >= 2
    robot_x = 0.2 + 0.12 * est.frame.to_numpy()
    true = np.stack([robot_x - (POST0_X + POST1_X) / 2, np.full(len(est), -WALL_Y)], -1)
    position = np.hypot(*(est[["x", "y"]].to_numpy() - true).T)
    heading = np.degrees(np.abs(est.theta.to_numpy()))
    assert est.position_error_m.to_numpy() == pytest.approx(position)
    text = " ".join(section.paragraphs)
    assert f"mean position error {position.mean():.3f} m" in text
    assert f"mean heading error {heading.mean():.2f}°" in text
    assert f"over {len(est)} estimates" in text
    assert position.mean() < 0.5  # a sane filter on clean data, not a broken one
    (table,) = section.tables
    assert table.frame.estimates.sum() == len(est)
    assert len(section.figures) == 2  # Fig. 5B over time, and error against distance
    for f in section.figures:
        assert _png(f.png).shape[0] > 100


def test_ekf_section_says_why_when_skipped(tmp_path: Path) -> None:
    rec = write_recording(tmp_path / "short.mcap", frames=3)
    ev = summarise(run_dataset(RecordingSpec(rec), Params(), workers=1, progress=False))
    section = ekf_section(ev)  # three frames: no baseline wide enough to triangulate from
    assert section.skipped == "no confirmed track of a labelled door got an EKF estimate"
    no_odom = dataclasses.replace(ev, skipped={**ev.skipped, "ekf": "no odometry"})
    assert ekf_section(no_odom).skipped == "no odometry"


def _ghost(k: int) -> DoorLabel:
    """A labelled door where the image shows none: behind the robot, on the right."""
    b = -2.2 + 0.5 * k
    return DoorLabel(id=f"ghost{k}", post_bearing=(b, b + 0.3), pattern="d", distance=2.0)


def test_example_frames_worst_first_with_the_misses_drawn(tmp_path: Path) -> None:
    """External labels add doors that are not in the images: two in frame 1, one in frame
    0, none in frame 2. Frame 1 comes first, then frame 0; frame 2 (no error) is left out;
    each missed door is drawn (orange) on the side of the image its bearing gives."""
    rec = write_recording(tmp_path / "images.mcap", frames=3, labelled=False)
    ghosts = {0: 1, 1: 2, 2: 0}
    jsonl = tmp_path / "labels.jsonl"
    rows = []
    for i in range(3):
        real = labels(i)
        doors = real.doors + tuple(_ghost(k) for k in range(ghosts[i]))
        rows.append((stamp(i), FrameLabels(doors, sequence=real.sequence)))
    write_labels(jsonl, rows)
    spec = RecordingSpec(rec, labels=jsonl)
    ev = summarise(run_dataset(spec, Params(), workers=1, progress=False))
    conf = ev.matches[(ev.matches.extractor == "split") & (ev.matches.run == "configured")]
    fp = {i: int(((conf.frame == i) & (conf.outcome == "fp")).sum()) for i in range(3)}
    assert fp == {0: 0, 1: 0, 2: 0}  # the real door is found cleanly in these frames

    recording = open_recording(rec, labels=jsonl)
    inp = ReportInput(ev, spec, lambda idx: {f.index: f.image for f in recording.frames(idx)})
    section = example_frames(inp)
    captions = [f.caption for f in section.figures]
    assert [re.match(r"frame (\d+): ", c).group(1) for c in captions] == ["1", "0"]  # type: ignore[union-attr]
    assert captions[0].startswith("frame 1: 0 false, 2 missed")
    assert captions[1].startswith("frame 0: 0 false, 1 missed")
    for fig, n in zip(section.figures, (2, 1), strict=True):
        img = _png(fig.png)
        b, g, r = (img[..., k].astype(int) for k in range(3))
        orange = (abs(r - 0xFD) < 40) & (abs(g - 0xAE) < 40) & (b < 0x61 + 50)
        ys, xs = np.nonzero(orange)
        assert len(xs) > 20 * n
        # the lines lie off the image centre towards the ghosts' posts
        cam = ev.dataset.camera
        h, w = img.shape[:2]
        posts = np.array([_ghost(k).post_bearing for k in range(n)]).ravel()
        uv = cam.pixel_of(posts, np.zeros_like(posts)) - [cam.cx, cam.cy]
        want = math.atan2(uv[:, 1].mean(), uv[:, 0].mean())
        seen = math.atan2(ys.mean() - h / 2, xs.mean() - w / 2)
        assert abs(math.remainder(seen - want, math.tau)) < math.radians(35)

    unavailable = example_frames(dataclasses.replace(inp, images=None))
    assert unavailable.skipped == "the images are not available to the report"
