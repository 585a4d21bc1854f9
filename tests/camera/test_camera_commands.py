"""The camera options end to end: simulate through a polynomial camera, export, check."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from doorbench.camera import OmniCamera, Rig, ScaramuzzaCamera
from doorbench.camera.files import camera_yaml, load_camera
from doorbench.cli import build_parser, main
from doorbench.data.arguments import spec_from_args
from doorbench.data.reader import open_recording
from doorbench.report.camera_check import SCALE

SIZE = 96
MEI = OmniCamera.fitted(SIZE)


@pytest.fixture(scope="module")
def pair(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    """The same world and seed through the Mei rig and a polynomial camera fitted to it."""
    d = tmp_path_factory.mktemp("rigs")
    (d / "mei.yaml").write_text(camera_yaml(MEI))
    assert main(["camera", "fit-scaramuzza", "--camera", str(d / "mei.yaml"),
                 "--out", str(d / "poly.txt")]) == 0  # fmt: skip
    common = ["--scenario", "corridor", "--frames", "6", "--seed", "3", "--no-progress"]
    assert (
        main(["simulate", "--camera", str(d / "mei.yaml"), "--out", str(d / "m.mcap"), *common])
        == 0
    )
    assert main(["simulate", "--camera", str(d / "poly.txt"), "--rig", str(d / "mei.yaml"),
                 "--out", str(d / "p.mcap"), *common]) == 0  # fmt: skip
    return d / "m.mcap", d / "p.mcap", d / "poly.txt"


def test_simulate_renders_and_labels_the_same_world_through_a_polynomial_camera(
    pair: tuple[Path, Path, Path],
) -> None:
    mei, poly = open_recording(pair[0]), open_recording(pair[1])
    assert mei.camera == MEI and isinstance(poly.camera, ScaramuzzaCamera)
    posts = 0
    for a, b in zip(mei.frames(), poly.frames(), strict=True):
        assert np.abs(a.image.astype(float) - b.image.astype(float)).mean() < 3.0
        assert a.labels is not None and b.labels is not None
        for da, db in zip(a.labels.doors, b.labels.doors, strict=True):
            assert da.post_bearing == db.post_bearing  # geometry: no camera in it
            for sa, sb, seen in zip(da.post_segment, db.post_segment, da.post_visible, strict=True):
                if seen:
                    posts += 1
                    ends_a = np.array([[sa.u0, sa.v0], [sa.u1, sa.v1]])
                    ends_b = np.array([[sb.u0, sb.v0], [sb.u1, sb.v1]])
                    assert np.abs(ends_a - ends_b).max() < 0.3  # the fit's own error
    assert posts > 0


def test_export_camera_writes_what_load_camera_reads_back(
    pair: tuple[Path, Path, Path], tmp_path: Path
) -> None:
    out = tmp_path / "cam.yaml"
    assert main(["inspect", str(pair[1]), "--no-decode", "--export-camera", str(out)]) == 0
    cam, assumed = load_camera(out)
    assert cam == open_recording(pair[1]).camera and assumed == []


def test_camera_check_draws_on_a_frame(pair: tuple[Path, Path, Path], tmp_path: Path) -> None:
    out = tmp_path / "check.png"
    assert main(["camera", "check", str(pair[0]), "--frame", "2", "--out", str(out)]) == 0
    img = cv2.imread(str(out))
    assert img.shape[1] == SIZE * SCALE and img.shape[0] > SIZE * SCALE  # the legend below
    # the usable ring is drawn at its radius: its colour on the +u axis there
    cx, cy = MEI.centre
    ring = img[round(cy * SCALE), round((cx + MEI.radius) * SCALE)]
    assert ring[2] > 200 and ring[0] < 60  # RING is orange-yellow (BGR 0, 200, 255)


def test_detect_takes_the_camera_from_a_file(pair: tuple[Path, Path, Path], capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["detect", str(pair[0]), "--camera", str(pair[2])]) == 0
    err = capsys.readouterr().err
    assert err.count("warning:") == 1 and "mount height" in err


def test_a_centre_down_rig_is_simulated_and_labelled_within_its_view(tmp_path: Path) -> None:
    rig = tmp_path / "down.yaml"
    rig.write_text("rig:\n  centre_up: false\n  mount_height_m: 0.9\n")
    out = tmp_path / "down.mcap"
    args = ["simulate", "--size", str(SIZE), "--rig", str(rig), "--out", str(out)]
    assert main([*args, "--scenario", "corridor", "--frames", "5", "--no-progress"]) == 0
    rec = open_recording(out)
    cam = rec.camera
    assert (cam.centre_up, cam.mount_height_m) == (False, 0.9)
    lo, hi = cam.elevation_range()
    seen = 0
    for frame in rec.frames():
        for door in frame.labels.doors if frame.labels else ():
            for s, visible in zip(door.post_segment, door.post_visible, strict=True):
                if visible:
                    seen += 1
                    e = cam.elevation(np.array([[s.u0, s.v0], [s.u1, s.v1]]))
                    assert (e >= lo - 1e-9).all() and (e <= hi + 1e-9).all()
                    # the centre sees down: the post's top (first end) is the farther out
                    assert cam.radius_of(np.array([s.u0, s.v0])) > cam.radius_of(
                        np.array([s.u1, s.v1])
                    )
    assert seen > 0


def test_a_rig_file_alone_changes_the_recordings_camera(pair: tuple[Path, Path, Path]) -> None:
    rig = pair[0].parent / "low.yaml"
    rig.write_text("rig:\n  mount_height_m: 0.6\n")
    args = build_parser().parse_args(["detect", str(pair[0]), "--rig", str(rig)])
    cam = spec_from_args(args).open().camera
    assert cam == MEI.with_rig(Rig(mount_height_m=0.6))
