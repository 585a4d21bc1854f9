"""The unified camera model against geometry built here (issue 2, Camera tests)."""

import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.errors import DoorbenchError

CAMERAS = [
    OmniCamera(),
    OmniCamera(xi=0.8, fx=70.0, fy=72.0, cx=190.2, cy=195.7, yaw=0.7),
    OmniCamera(centre_up=False, yaw=-2.0),
    OmniCamera.fitted(640, xi=1.0),
]


@pytest.mark.parametrize("cam", CAMERAS)
def test_pixel_ray_pixel_round_trip_over_the_whole_image(cam: OmniCamera) -> None:
    uv = cam.pixel_grid()
    back = cam.ray_to_pixel(cam.pixel_to_ray(uv))
    assert np.abs(back - uv).max() < 1e-6


def _lift_by_hand(cam: OmniCamera, uv: np.ndarray) -> np.ndarray:
    """Mei & Rives eq. 6 in numpy, then the rig's flip and yaw."""
    mx, my = (uv[..., 0] - cam.cx) / cam.fx, (uv[..., 1] - cam.cy) / cam.fy
    r2 = mx * mx + my * my
    eta = (cam.xi + np.sqrt(1.0 + (1.0 - cam.xi**2) * r2)) / (1.0 + r2)
    x, y, z = eta * mx, eta * my, eta - cam.xi
    if not cam.centre_up:
        y, z = -y, -z
    c, s = np.cos(cam.yaw), np.sin(cam.yaw)
    return np.stack([c * x - s * y, s * x + c * y, z], axis=-1)


@pytest.mark.parametrize("cam", CAMERAS)
def test_compiled_lift_is_the_formula_bit_for_bit_in_any_shape(cam: OmniCamera) -> None:
    uv = np.random.default_rng(3).uniform(-50, cam.width + 50, size=(7, 11, 2))
    uv[0, 0] = np.nan
    want = _lift_by_hand(cam, uv)
    np.testing.assert_array_equal(cam.pixel_to_ray(uv), want)  # NaN where NaN
    np.testing.assert_array_equal(cam.pixel_to_ray(uv[3, 4]), want[3, 4])
    assert cam.pixel_to_ray(np.zeros((0, 2))).shape == (0, 3)


@pytest.mark.parametrize("cam", CAMERAS)
def test_rays_are_unit_length(cam: OmniCamera) -> None:
    rays = cam.pixel_to_ray(cam.pixel_grid())
    assert np.allclose(np.linalg.norm(rays, axis=-1), 1.0)


@pytest.mark.parametrize("cam", CAMERAS)
def test_vertical_world_line_images_as_radial_line(cam: OmniCamera) -> None:
    # A door post: a vertical line at (2.1, -0.7) from the floor to 2 m.
    z = np.linspace(0.0, 2.0, 50)
    pts = np.stack([np.full_like(z, 2.1), np.full_like(z, -0.7), z], axis=-1)
    uv = cam.point_to_pixel(pts)
    d = uv - np.array([cam.cx, cam.cy])
    # every image point lies on one ray from the principal point: constant angle
    ang = np.arctan2(d[:, 1] / cam.fy, d[:, 0] / cam.fx)
    assert np.ptp(np.unwrap(ang)) < 1e-9
    # and the angle is the post's bearing (up to the rig's yaw/flip)
    assert np.allclose(cam.bearing(uv), np.arctan2(-0.7, 2.1))


def _project_by_hand(cam: OmniCamera, bearing: np.ndarray, elevation: np.ndarray) -> np.ndarray:
    """Pixels of robot-frame rays at (bearing, elevation): the rig's yaw and flip undone, then
    Mei & Rives' projection (unit sphere, then from xi above its centre, then intrinsics)."""
    x, y, z = (
        np.cos(elevation) * np.cos(bearing),
        np.cos(elevation) * np.sin(bearing),
        np.sin(elevation),
    )
    c, s = np.cos(cam.yaw), np.sin(cam.yaw)
    x, y = c * x + s * y, -s * x + c * y
    if not cam.centre_up:
        y, z = -y, -z
    return np.stack([cam.fx * x / (z + cam.xi) + cam.cx, cam.fy * y / (z + cam.xi) + cam.cy], -1)


@pytest.mark.parametrize("cam", CAMERAS)
def test_bearing_of_pixel_is_the_azimuth_it_was_projected_from(cam: OmniCamera) -> None:
    rng = np.random.default_rng(0)
    bearing = rng.uniform(-np.pi, np.pi, 500)
    elevation = rng.uniform(-0.6, 0.6, 500)
    uv = _project_by_hand(cam, bearing, elevation)
    err = np.angle(np.exp(1j * (cam.bearing(uv) - bearing)))
    assert np.abs(err).max() < 1e-9
    assert np.abs(cam.elevation(uv) - elevation).max() < 1e-9


@pytest.mark.parametrize("cam", CAMERAS)
def test_point_at_known_elevation_lands_at_predicted_radius(cam: OmniCamera) -> None:
    # Hand form of the model: r = f cos(e) / (+-sin(e) + xi) for a ray of elevation e.
    for e_deg in (-40.0, -10.0, 0.0, 15.0, 45.0):
        e = np.radians(e_deg)
        sign = 1.0 if cam.centre_up else -1.0
        expected = cam.fx * np.cos(e) / (sign * np.sin(e) + cam.xi)
        # a point in front of the robot along +x of the *camera* (bearing = yaw), so the
        # radius is measured along u where fx applies
        b = cam.yaw if cam.centre_up else -cam.yaw
        p = np.array([np.cos(e) * np.cos(b), np.cos(e) * np.sin(b), np.sin(e)]) * 3.0
        u, v = cam.ray_to_pixel(p)
        assert np.hypot(u - cam.cx, v - cam.cy) == pytest.approx(expected, rel=1e-9)
        assert cam.elevation(np.array([u, v])) == pytest.approx(e, abs=1e-9)


def test_default_rig_puts_lintels_of_doors_1_to_3_m_at_17_to_28_percent() -> None:
    cam = OmniCamera()
    for d, lo, hi in ((1.0, 0.16, 0.18), (3.0, 0.27, 0.29)):
        uv = cam.point_to_pixel(np.array([d, 0.0, 2.05]))
        r = np.hypot(uv[0] - cam.cx, uv[1] - cam.cy) / cam.radius
        assert lo < r < hi
    # centre sees up: the lintel lies nearer the centre than the post's foot
    top = cam.point_to_pixel(np.array([2.0, 0.0, 2.05]))
    foot = cam.point_to_pixel(np.array([2.0, 0.0, 0.0]))
    assert np.hypot(*(top - [cam.cx, cam.cy])) < np.hypot(*(foot - [cam.cx, cam.cy]))


def test_elevation_radius_inverse() -> None:
    cam = OmniCamera()
    e = np.radians(np.linspace(-44, 50, 20))
    assert np.allclose(cam.elevation_of_radius(cam.radius_of_elevation(e)), e)


def test_pixel_of_bearing_elevation() -> None:
    cam = OmniCamera(yaw=0.3)
    uv = cam.pixel_of(np.array([0.5, -2.0]), np.array([0.1, -0.3]))
    assert np.allclose(cam.bearing(uv), [0.5, -2.0])
    assert np.allclose(cam.elevation(uv), [0.1, -0.3])


def test_metadata_round_trip_and_errors() -> None:
    cam = CAMERAS[1]
    assert OmniCamera.from_metadata(cam.to_metadata()) == cam
    with pytest.raises(DoorbenchError, match="not supported"):
        OmniCamera.from_metadata({"model": "pinhole", "params": "{}"})
    meta = cam.to_metadata()
    meta["params"] = meta["params"].replace('"xi"', '"chi"')
    with pytest.raises(DoorbenchError, match="unknown camera parameter"):
        OmniCamera.from_metadata(meta, where="rec.mcap: metadata 'camera'")
