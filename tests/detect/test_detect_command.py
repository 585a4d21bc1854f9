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


def test_stages_figure_is_a_png_of_nine_panels(recording: Path, tmp_path: Path) -> None:
    out = tmp_path / "fig2.png"
    assert _run(recording, "--frame", "1", "--stages", out) == 0
    png = cv2.imdecode(np.frombuffer(out.read_bytes(), np.uint8), cv2.IMREAD_COLOR)
    assert png is not None and png.shape[0] > 800 and png.shape[1] > 800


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


def test_bad_frame_index_is_a_clear_error(recording: Path) -> None:
    with pytest.raises(DoorbenchError, match="out of range"):
        _run(recording, "--frame", "7")
