"""``doorbench detect`` end to end on a small recording the test writes."""

import argparse
from pathlib import Path

import cv2
import numpy as np
import pytest
from detect_scenes import Door, render

from doorbench.camera import OmniCamera
from doorbench.commands import detect as command
from doorbench.data.reader import open_recording
from doorbench.data.writer import RecordingWriter
from doorbench.detect.pipeline import DetectorParams, detect
from doorbench.errors import DoorbenchError

CAM = OmniCamera()
DOORS = [Door(30.0, 1.6, frame_m=0.15), Door(-60.0, 2.5, frame_m=0.15), Door(120.0, 2.0)]


def _run(*argv: str) -> int:
    parser = argparse.ArgumentParser()
    command.add_arguments(parser)
    return command.run(parser.parse_args([str(a) for a in argv]))


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "doors.mcap"
    with RecordingWriter(path, CAM, {"what": "detect command test"}, image_format="png") as w:
        for i, door in enumerate(DOORS):
            w.write_image(i * 100_000_000, render(CAM, [door]))
    return path


def _image_angles(uv: np.ndarray, centre: np.ndarray) -> np.ndarray:
    return np.arctan2(uv[..., 1] - centre[1], uv[..., 0] - centre[0])


def test_stages_figure_draws_the_door_where_the_geometry_puts_it(
    recording: Path, tmp_path: Path
) -> None:
    """Fig. 2 of frame 1 (the framed door at -60 deg): nine panels in a 3x3 grid; the doors
    panel (bottom right) shows the frame with the door drawn in green over its posts, at the
    image angle the test's geometry gives; the original (top left) has no green."""
    out = tmp_path / "fig2.png"
    assert _run(recording, "--frame", "1", "--stages", out) == 0
    png = cv2.imdecode(np.frombuffer(out.read_bytes(), np.uint8), cv2.IMREAD_COLOR)
    assert png is not None and png.shape[0] > 800 and png.shape[1] > 800
    h, w = png.shape[:2]
    b, g, r = (png[..., k].astype(int) for k in range(3))
    green = (g > 150) & (r < 100) & (b < 100)  # detect_stages.DOOR, as drawn
    assert not green[: h // 3, : w // 3].any()  # a) the original
    cell, in_cell = png[2 * h // 3 :, 2 * w // 3 :], green[2 * h // 3 :, 2 * w // 3 :]
    assert in_cell.sum() > 100 and in_cell.sum() == green.sum()
    # the image in the cell: its black blind disc (the centre) and its black corners
    dark = (cell.max(axis=2) < 20).astype(np.uint8)
    n, _, stats, centres = cv2.connectedComponentsWithStats(dark)
    corners = max(range(1, n), key=lambda k: stats[k, cv2.CC_STAT_AREA])
    scale = stats[corners, cv2.CC_STAT_WIDTH] / CAM.width  # figure px per image px
    side = 2 * CAM.blind_radius * scale
    (disc,) = [k for k in range(1, n) if k != corners and
               abs(stats[k, cv2.CC_STAT_WIDTH] - side) < 3 and
               abs(stats[k, cv2.CC_STAT_HEIGHT] - side) < 3]  # fmt: skip
    ys, xs = np.nonzero(in_cell)
    seen = _image_angles(np.stack([xs, ys], -1), centres[disc])
    door = DOORS[1]
    posts = CAM.point_to_pixel(door.corners(door.frame_m))  # the frame's outer corners
    expect = _image_angles(posts, np.array([CAM.cx, CAM.cy]))
    lo, hi = expect.min(), expect.max()  # the door spans less than pi about the centre
    margin = np.radians(4.0)
    assert lo - margin <= seen.min() and seen.max() <= hi + margin, (lo, hi, seen.min(), seen.max())
    assert np.ptp(seen) > 0.7 * (hi - lo)  # both posts drawn, not one
    radius = np.hypot(xs - centres[disc][0], ys - centres[disc][1]) / scale
    r_door = np.hypot(posts[:, 0] - CAM.cx, posts[:, 1] - CAM.cy)
    assert r_door.min() - 8 <= radius.min() and radius.max() <= r_door.max() + 8


def test_out_writes_detections_and_annotations_stamped_like_the_images(
    recording: Path, tmp_path: Path
) -> None:
    out = tmp_path / "results.mcap"
    assert _run(recording, "--out", out) == 0
    result = open_recording(out)
    counts = result.topic_counts()
    assert counts["/doors/detections"] == counts["/doors/annotations"] == len(DOORS)
    stamps = [s for s, _ in result.messages("/doors/detections")]
    assert stamps == [i * 100_000_000 for i in range(len(DOORS))]
    assert len(result) == len(DOORS)
    # what was written is what the detector finds on the same frames, record for record
    written = list(result.detections())
    frames = list(open_recording(recording).frames())
    assert [(t, name) for t, name, _ in written] == [(f.stamp_ns, "posada-split") for f in frames]
    for (_, _, dets), f in zip(written, frames, strict=True):
        assert dets == detect(f.image, CAM, DetectorParams())
    assert sum(len(d) for _, _, d in written) >= 2  # not a run that found nothing
    # the images copied along are the input's (JPEG-encoded: close, not bit for bit)
    for a, b in zip(result.frames(), frames, strict=True):
        assert a.image.shape[:2] == b.image.shape[:2]
        assert np.abs(a.image.astype(float) - b.image).mean() < 2.0


def test_bad_frame_index_is_a_clear_error(recording: Path) -> None:
    with pytest.raises(DoorbenchError, match="out of range"):
        _run(recording, "--frame", "7")
