"""Camera and rig files: each format read into the model the test writes down by hand."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from doorbench.camera import DoubleSphereCamera, EucmCamera, OmniCamera, Rig, ScaramuzzaCamera
from doorbench.camera.files import (
    assumed_warning,
    camera_yaml,
    load_camera,
    load_rig,
    ocamcalib_text,
)
from doorbench.camera.scaramuzza import fitted_to
from doorbench.errors import DoorbenchError

FIXTURES = Path(__file__).parent.parent / "fixtures"
OCAM = FIXTURES / "ocamcalib_calib_results.txt"
RIG_YAML = """rig:
  mount_height_m: 1.2
  centre_up: true
  yaw_deg: 0.0
  radius: 186.0
  blind_radius: 22.0
"""


def _omni_camchain(path: Path, distortion: str = "none", coeffs: str = "[]") -> Path:
    cam = OmniCamera()
    path.write_text(
        "cam0:\n  camera_model: omni\n"
        f"  intrinsics: [{cam.xi}, {cam.fx}, {cam.fy}, {cam.cx}, {cam.cy}]\n"
        f"  distortion_model: {distortion}\n  distortion_coeffs: {coeffs}\n"
        "  resolution: [388, 388]\n  rostopic: /omni/image_raw\n"
    )
    return path


def test_kalibr_omni_without_distortion_and_a_rig_file_gives_doorbenchs_rays(
    tmp_path: Path,
) -> None:
    (tmp_path / "rig.yaml").write_text(RIG_YAML)
    chain = _omni_camchain(tmp_path / "camchain.yaml")
    cam, assumed = load_camera(chain, load_rig(tmp_path / "rig.yaml"))
    assert assumed == []
    grid = OmniCamera().pixel_grid()
    np.testing.assert_array_equal(cam.pixel_to_ray(grid), OmniCamera().pixel_to_ray(grid))
    assert cam == OmniCamera()


def test_kalibr_radtan_coefficients_land_in_their_slots(tmp_path: Path) -> None:
    chain = _omni_camchain(tmp_path / "c.yaml", "radtan", "[-0.1, 0.02, 0.001, -0.002]")
    cam, _ = load_camera(chain)
    assert isinstance(cam, OmniCamera)
    assert cam.distortion == (-0.1, 0.02, 0.001, -0.002)  # k1 k2 r1 r2 = k1 k2 p1 p2


def test_kalibr_ds_eucm_and_the_choice_of_camera(tmp_path: Path) -> None:
    chain = tmp_path / "chain.yaml"
    chain.write_text(
        "cam0:\n  camera_model: ds\n  intrinsics: [-0.2, 0.55, 300.0, 301.0, 320.0, 240.0]\n"
        "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n"
        "cam1:\n  camera_model: eucm\n  intrinsics: [0.6, 1.1, 280.0, 281.0, 321.0, 239.0]\n"
        "  distortion_model: none\n  distortion_coeffs: []\n  resolution: [640, 480]\n"
    )
    with pytest.raises(DoorbenchError, match="2 cameras"):
        load_camera(chain)
    ds, _ = load_camera(f"{chain}#cam0")
    eucm, _ = load_camera(f"{chain}#cam1")
    assert isinstance(ds, DoubleSphereCamera) and (ds.xi, ds.alpha, ds.fx) == (-0.2, 0.55, 300.0)
    assert isinstance(eucm, EucmCamera) and (eucm.alpha, eucm.beta, eucm.cy) == (0.6, 1.1, 239.0)
    chain.write_text(chain.read_text().replace("camera_model: ds", "camera_model: pinhole"))
    with pytest.raises(DoorbenchError, match="not an omni model"):
        load_camera(f"{chain}#cam0")


def _cam2world_by_hand(uv: np.ndarray) -> np.ndarray:
    """OCamCalib's C cam2world (ocam_functions.c) with the fixture's numbers, on (row, col)."""
    pol = [-1.534670e02, 0.0, 1.034692e-03, 5.138226e-06, -5.694855e-09]
    xc, yc, c, d, e = 382.828814, 456.345673, 1.000651, -0.000625, 0.000431
    row, col = uv[:, 1], uv[:, 0]
    inv_det = 1 / (c - d * e)
    xp = inv_det * ((row - xc) - d * (col - yc))
    yp = inv_det * (-e * (row - xc) + c * (col - yc))
    r = np.hypot(xp, yp)
    zp = sum(a * r**i for i, a in enumerate(pol))
    v = np.stack([xp, yp, zp], axis=1)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _world2cam_by_hand(cam: ScaramuzzaCamera, v: np.ndarray) -> np.ndarray:
    """OCamCalib's C world2cam (rho from invpol alone) on (row, col, z) points -> (u, v)."""
    norm = np.hypot(v[:, 0], v[:, 1])
    theta = np.arctan(v[:, 2] / norm)
    rho = sum(a * theta**i for i, a in enumerate(cam.invpol))
    x, y = v[:, 0] / norm * rho, v[:, 1] / norm * rho
    return np.stack([x * cam.e + y + cam.yc, x * cam.c + y * cam.d + cam.xc], axis=1)


def test_a_real_ocamcalib_file_loads_and_round_trips_over_the_usable_ring() -> None:
    cam, assumed = load_camera(OCAM)
    assert isinstance(cam, ScaramuzzaCamera)
    assert (cam.width, cam.height, len(cam.pol), len(cam.invpol)) == (1024, 768, 5, 33)
    assert cam.centre == (456.345673, 382.828814)  # (u, v) = (column, row)
    assert any("mount height" in a for a in assumed)
    uv = cam.pixel_grid()[cam.usable_mask()][::7]
    # the lift is OCamCalib's cam2world, in doorbench's frame (x = col, y = row, z = -z)
    want = _cam2world_by_hand(uv)
    lifted = cam.lift(uv)
    lifted /= np.linalg.norm(lifted, axis=1, keepdims=True)
    np.testing.assert_allclose(lifted, np.stack([want[:, 1], want[:, 0], -want[:, 2]], 1))
    back = cam.ray_to_pixel(cam.pixel_to_ray(uv))
    assert np.abs(back - uv).max() < 0.01
    # and the file's own inverse polynomial agrees: our reading of its conventions is its
    assert np.abs(_world2cam_by_hand(cam, want) - uv).max() < 0.5


def test_ocamcalib_text_round_trips(tmp_path: Path) -> None:
    poly = fitted_to(OmniCamera(yaw=0.4))
    (tmp_path / "calib_results.txt").write_text(ocamcalib_text(poly))
    back, _ = load_camera(tmp_path / "calib_results.txt", poly.rig)
    assert back == poly


def test_opencv_omnidir_yaml_agrees_with_the_formula_by_hand(tmp_path: Path) -> None:
    K = np.array([[250.0, 0.6, 512.3], [0.0, 251.0, 383.9], [0.0, 0.0, 1.0]])
    D = np.array([[-0.21, 0.05, 0.0012, -0.0007]])
    xi = 1.1
    path = tmp_path / "out_camera_params.yaml"
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("camera_matrix", K)
    fs.write("distortion_coefficients", D)
    fs.write("xi", xi)
    fs.release()
    cam, assumed = load_camera(path, Rig(width=1024, height=768))
    assert not any("image size" in a for a in assumed)
    rays = np.random.default_rng(4).normal(size=(200, 3))
    rays[:, 2] = np.abs(rays[:, 2]) + 0.2
    # cv::omnidir::projectPoints (Mei & Rives): sphere, xi, radtan, K with skew
    s = rays / np.linalg.norm(rays, axis=1, keepdims=True)
    x, y = s[:, 0] / (s[:, 2] + xi), s[:, 1] / (s[:, 2] + xi)
    k1, k2, p1, p2 = D[0]
    r2 = x * x + y * y
    xd = x * (1 + k1 * r2 + k2 * r2 * r2) + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * (1 + k1 * r2 + k2 * r2 * r2) + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    want = np.stack([K[0, 0] * xd + K[0, 1] * yd + K[0, 2], K[1, 1] * yd + K[1, 2]], axis=1)
    np.testing.assert_allclose(cam.ray_to_pixel(rays), want, rtol=0, atol=1e-9)
    back = cam.pixel_to_ray(want)
    np.testing.assert_allclose(back, s, atol=1e-9)
    _, assumed = load_camera(path)
    assert any("image size 1026x769" in a for a in assumed)


def test_doorbench_camera_yaml_round_trips(tmp_path: Path) -> None:
    for cam in (OmniCamera(yaw=0.5, centre_up=False, mount_height_m=0.6), fitted_to(OmniCamera())):
        (tmp_path / "cam.yaml").write_text(camera_yaml(cam))
        back, assumed = load_camera(tmp_path / "cam.yaml")
        assert assumed == []
        assert back.yaw == pytest.approx(cam.yaw, abs=1e-15)
        assert back.with_rig(Rig(yaw=cam.yaw)) == cam


def test_a_rig_file_overrides_and_each_assumed_value_is_named(tmp_path: Path) -> None:
    (tmp_path / "rig.yaml").write_text("rig:\n  mount_height_m: 0.6\n  centre_up: false\n")
    cam, assumed = load_camera(OCAM, load_rig(tmp_path / "rig.yaml"))
    assert (cam.mount_height_m, cam.centre_up) == (0.6, False)
    warning = assumed_warning(OCAM, assumed)
    assert warning is not None and "\n" not in warning
    for name in ("yaw 0 deg", "usable radius", "blind radius"):
        assert name in warning
    assert "mount height" not in warning and "looking up" not in warning


@pytest.mark.parametrize(
    "text, message",
    [
        ("rig:\n  mount_height: 1.0\n", "unknown rig key"),
        ("rig:\n  centre_up: 1\n", "expected bool"),
        ("rig:\n  width: 10.5\n", "expected int"),
        ("camera: {}\n", "needs a 'rig'"),
    ],
)
def test_bad_rig_files_are_clear_errors(tmp_path: Path, text: str, message: str) -> None:
    (tmp_path / "rig.yaml").write_text(text)
    with pytest.raises(DoorbenchError, match=message):
        load_rig(tmp_path / "rig.yaml")


def test_bad_camera_files_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(DoorbenchError, match="no such camera file"):
        load_camera(tmp_path / "missing.txt")
    (tmp_path / "x.yaml").write_text("a: 1\n")
    with pytest.raises(DoorbenchError, match="not a camera file"):
        load_camera(tmp_path / "x.yaml")
    (tmp_path / "short.txt").write_text(OCAM.read_text().split("#center")[0])
    with pytest.raises(DoorbenchError, match="expected 5 value lines"):
        load_camera(tmp_path / "short.txt")
    with pytest.raises(DoorbenchError, match="image width is 1024 px, the rig's 388"):
        load_camera(OCAM, Rig(width=388))
    (tmp_path / "r.yaml").write_text("rig:\n  radius: 10.0\n  blind_radius: 20.0\n")
    with pytest.raises(DoorbenchError, match="bad rig"):
        load_camera(OCAM, load_rig(tmp_path / "r.yaml"))


def test_a_usable_radius_beyond_the_models_view_is_a_clear_error(tmp_path: Path) -> None:
    chain = tmp_path / "ds.yaml"
    chain.write_text(
        "cam0:\n  camera_model: ds\n  intrinsics: [-0.2, 0.6, 60.0, 60.0, 193.5, 193.5]\n"
        "  distortion_model: none\n  resolution: [388, 388]\n"
    )  # alpha 0.6: rays only out to r^2 = 1 / (2 alpha - 1), 134 px
    with pytest.raises(DoorbenchError, match="beyond where the double-sphere model has rays"):
        load_camera(chain, Rig(radius=186.0))
    cam, _ = load_camera(chain, Rig(radius=120.0, blind_radius=10.0))
    assert cam.radius == 120.0
