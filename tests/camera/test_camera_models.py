"""Every camera model behind the interface, against geometry and formulas written here."""

import cv2
import numpy as np
import pytest

from doorbench.camera import (
    Camera,
    DoubleSphereCamera,
    EucmCamera,
    OmniCamera,
    Rig,
    ScaramuzzaCamera,
    radtan,
)
from doorbench.camera.scaramuzza import fitted_to
from doorbench.errors import DoorbenchError

RIG = dict(width=388, height=388, radius=186.0, blind_radius=22.0)
MODELS: list[Camera] = [
    OmniCamera(distortion=(-0.05, 0.01, 0.002, -0.001), skew=0.4, yaw=0.3),
    fitted_to(OmniCamera()),
    fitted_to(OmniCamera(centre_up=False, yaw=1.1)),
    ScaramuzzaCamera(
        (-80.0, 0.0, 2.5e-3, -1.0e-6), (), 190.2, 195.6, c=1.001, d=-6e-4, e=4e-4, **RIG
    ),
    DoubleSphereCamera(40.0, 41.0, 193.5, 193.0, xi=-0.2, alpha=0.52, **RIG),
    EucmCamera(65.0, 65.5, 194.0, 193.5, alpha=0.55, beta=1.1, yaw=-0.4, **RIG),
]


def _ring(cam: Camera) -> np.ndarray:
    uv = cam.pixel_grid()
    return uv[cam.usable_mask()]


@pytest.mark.parametrize("cam", MODELS, ids=lambda c: c.model)
def test_pixel_ray_pixel_round_trip_over_the_usable_ring(cam: Camera) -> None:
    uv = _ring(cam)
    rays = cam.pixel_to_ray(uv)
    assert np.allclose(np.linalg.norm(rays, axis=-1), 1.0)
    assert np.abs(cam.ray_to_pixel(rays) - uv).max() < 1e-6


@pytest.mark.parametrize("cam", MODELS, ids=lambda c: c.model)
def test_bearing_elevation_and_pixel_of_agree(cam: Camera) -> None:
    uv = _ring(cam)[::97]
    back = cam.pixel_of(cam.bearing(uv), cam.elevation(uv))
    assert np.abs(back - uv).max() < 1e-6


@pytest.mark.parametrize("cam", MODELS, ids=lambda c: c.model)
def test_a_vertical_world_line_images_on_one_bearing(cam: Camera) -> None:
    z = np.linspace(0.1, 2.0, 40)
    pts = np.stack([np.full_like(z, 1.9), np.full_like(z, 0.8), z], axis=-1)
    b = cam.bearing(cam.point_to_pixel(pts))
    assert np.ptp(b) < 1e-9
    assert b[0] == pytest.approx(np.arctan2(0.8, 1.9), abs=1e-9)


@pytest.mark.parametrize("cam", MODELS, ids=lambda c: c.model)
def test_radius_of_elevation_inverts_elevation_of_radius(cam: Camera) -> None:
    # exact for a radially symmetric image; tangential distortion, skew or an affine stretch
    # move the ray of bearing yaw off the +u axis by a little
    asymmetric = cam is MODELS[0] or cam is MODELS[3]
    r = np.linspace(cam.blind_radius + 1, cam.radius, 25)
    err = np.abs(cam.radius_of_elevation(cam.elevation_of_radius(r)) - r).max()
    assert err < (0.05 if asymmetric else 1e-6)
    lo, hi = cam.elevation_range()
    assert lo < hi


@pytest.mark.parametrize("cam", MODELS, ids=lambda c: c.model)
def test_metadata_round_trip_gives_the_same_camera(cam: Camera) -> None:
    assert Camera.from_metadata(cam.to_metadata()) == cam


def test_double_sphere_with_alpha_zero_is_the_unified_model() -> None:
    # Usenko et al. 2018: alpha = 0 leaves the first sphere's projection, i.e. Mei's.
    mei = OmniCamera(xi=0.8, fx=70.0, fy=71.0, cx=190.0, cy=196.0)
    ds = DoubleSphereCamera(70.0, 71.0, 190.0, 196.0, xi=0.8, alpha=0.0, **RIG)
    uv = _ring(mei)
    assert np.allclose(ds.pixel_to_ray(uv), mei.pixel_to_ray(uv), atol=1e-12)


def test_eucm_with_beta_one_is_the_unified_model() -> None:
    # alpha d + (1 - alpha) z = (1 - alpha)(z + xi |X|) with xi = alpha / (1 - alpha)
    a, f = 0.45, 40.0
    mei = OmniCamera(xi=a / (1 - a), fx=f / (1 - a), fy=f / (1 - a))
    eucm = EucmCamera(f, f, mei.cx, mei.cy, alpha=a, beta=1.0, **RIG)
    uv = _ring(mei)
    assert np.allclose(eucm.pixel_to_ray(uv), mei.pixel_to_ray(uv), atol=1e-12)


def test_mei_projection_with_distortion_and_skew_is_the_formula() -> None:
    k = (-0.08, 0.02, 0.003, -0.002)
    cam = OmniCamera(xi=0.9, fx=65.0, fy=66.0, cx=192.0, cy=195.0, skew=0.7, distortion=k)
    rays = np.random.default_rng(1).normal(size=(50, 3))
    rays[:, 2] = np.abs(rays[:, 2])  # the half the centre sees
    # Mei & Rives eq. 1-4, written out: sphere, shift by xi, radtan, K with skew
    s = rays / np.linalg.norm(rays, axis=1, keepdims=True)
    x, y = s[:, 0] / (s[:, 2] + 0.9), s[:, 1] / (s[:, 2] + 0.9)
    r2 = x * x + y * y
    rad = 1 + k[0] * r2 + k[1] * r2 * r2
    xd = x * rad + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x)
    yd = y * rad + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y
    want = np.stack([65.0 * xd + 0.7 * yd + 192.0, 66.0 * yd + 195.0], axis=1)
    np.testing.assert_allclose(cam.project(rays), want, rtol=0, atol=1e-9)


def test_radtan_inverse_round_trips_and_matches_opencv() -> None:
    k = (-0.28, 0.07, 0.001, -0.0005)
    m = np.random.default_rng(2).uniform(-0.9, 0.9, size=(400, 2))
    md = radtan.distort(m, k)
    np.testing.assert_allclose(radtan.undistort(md, k), m, atol=1e-12)
    # OpenCV's plumb-bob distortion of the same points (pinhole, K = I)
    pts = np.column_stack([m, np.ones(len(m))])
    cv_md, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), np.eye(3), np.array(k))
    np.testing.assert_allclose(md, cv_md[:, 0, :], atol=1e-12)


def test_radtan_points_beyond_where_it_can_be_inverted_are_nan() -> None:
    k = (-0.6, 0.0, 0.0, 0.0)  # xd = x (1 - 0.6 x^2) peaks at x = 0.745, xd = 0.497
    out = radtan.undistort(np.array([[0.3, 0.0], [0.6, 0.0]]), k)
    assert np.isfinite(out[0]).all() and np.isnan(out[1]).all()


def test_scaramuzza_fitted_to_mei_sees_as_it_does() -> None:
    mei = OmniCamera()
    poly = fitted_to(mei)
    assert poly.pol[1] == 0.0 and poly.pol[0] < 0  # OCamCalib's form
    uv = _ring(mei)
    assert np.abs(poly.ray_to_pixel(mei.pixel_to_ray(uv)) - uv).max() < 0.25


def test_with_rig_replaces_only_given_values() -> None:
    cam = OmniCamera().with_rig(Rig(mount_height_m=0.6, centre_up=False))
    assert (cam.mount_height_m, cam.centre_up, cam.radius) == (0.6, False, 186.0)


def test_bad_metadata_is_a_clear_error() -> None:
    with pytest.raises(DoorbenchError, match="not supported"):
        Camera.from_metadata({"model": "pinhole", "params": "{}"})
    meta = fitted_to(OmniCamera()).to_metadata()
    meta["params"] = meta["params"].replace('"xc"', '"xcc"')
    with pytest.raises(DoorbenchError, match="unknown camera parameter"):
        Camera.from_metadata(meta, "x.mcap")
