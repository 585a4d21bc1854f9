"""detector.geometry: rig (doorbench.detect.rig) against geometry the tests build: a door at
a known metric position, its corners projected through six rigs, measured back in metres;
and the paper mode unchanged."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from detect_scenes import Door, render

from doorbench.camera import Camera, OmniCamera, Rig
from doorbench.camera.scaramuzza import fitted_to
from doorbench.detect.geometry import measure
from doorbench.detect.pipeline import DetectorParams, detect, downstream, run_stages, upstream
from doorbench.detect.rig import (
    DoorGeometry,
    RigWarning,
    band_warnings,
    effective_params,
    for_camera,
)
from doorbench.records import Detection, Segment

DEFAULT = OmniCamera()
RIGS: dict[str, Camera] = {
    "default": DEFAULT,
    "mount 0.6 m": DEFAULT.with_rig(Rig(mount_height_m=0.6)),
    "mount 1.5 m": DEFAULT.with_rig(Rig(mount_height_m=1.5)),
    "centre down": DEFAULT.with_rig(Rig(centre_up=False)),
    "1024x1024": OmniCamera.fitted(1024),
    "Scaramuzza": fitted_to(DEFAULT),
}


def door_detection(door: Door, camera: Camera) -> Detection:
    """The detection a perfect detector would give: posts from their tops down to their feet,
    the lintel between the tops, post bearings from the 3-D corners."""
    c = door.corners()
    px = camera.point_to_pixel(c)  # bottom-0, top-0, top-1, bottom-1
    return Detection(
        pattern="a",
        post_present=(True, True),
        post_bearing=door.post_bearings(),
        post_segment=(Segment(*px[1], *px[0]), Segment(*px[2], *px[3])),
        has_lintel=True,
        lintel_segment=Segment(*px[1], *px[2]),
    )


@pytest.mark.parametrize("name", list(RIGS))
@pytest.mark.parametrize(("bearing", "distance", "width"), [(30.0, 2.0, 0.9), (-120.0, 2.6, 1.6)])
def test_door_measured_in_metres_through_every_rig(
    name: str, bearing: float, distance: float, width: float
) -> None:
    camera = RIGS[name]
    door = Door(bearing, distance, width_m=width, height_m=2.1)
    mm = measure(door_detection(door, camera), camera, DoorGeometry(), 2.05)
    assert mm.feet == (True, True)
    assert abs(mm.width_m - width) < 0.02
    assert abs(mm.lintel_height_m - 2.1) < 0.05


def lintel_band_elevations(params: DetectorParams, camera: Camera) -> np.ndarray:
    lo, hi = params.lines.lintel_radius
    return np.degrees(camera.elevation_of_radius(np.array([lo, hi]) * camera.radius))


@pytest.mark.parametrize("name", list(RIGS))
def test_rig_band_holds_the_vicinity_lintels(name: str) -> None:
    """The derived lintel band is where a 2.05 m lintel 1 m and 3 m away lands (§3.2)."""
    camera = RIGS[name]
    p = effective_params(DetectorParams(geometry="rig"), camera)
    rise = 2.05 - camera.mount_height_m
    want = sorted(math.degrees(math.atan2(rise, d)) for d in (1.0, 3.0))
    assert sorted(lintel_band_elevations(p, camera)) == pytest.approx(want, abs=0.05)
    assert p.geometry == "paper"
    assert effective_params(p, camera) is p  # concrete parameters are used as they are


def test_rig_on_the_default_rig_is_the_paper() -> None:
    p = effective_params(DetectorParams(geometry="rig"), DEFAULT)
    paper = DetectorParams()
    assert p.lines.lintel_radius == pytest.approx(paper.lines.lintel_radius, abs=0.01)
    assert p.patterns.post_top_radius == pytest.approx(paper.patterns.post_top_radius, abs=0.01)
    for name in ("split_tolerance", "min_length", "double_distance", "lintel_length"):
        assert getattr(p.lines, name) == getattr(paper.lines, name)
    assert p.edges == paper.edges


def test_pixel_sizes_follow_the_angular_resolution() -> None:
    """At 1024 px the default rig scaled: 1024/388 times the pixels, the same fractions."""
    p = effective_params(DetectorParams(geometry="rig"), RIGS["1024x1024"])
    k = OmniCamera.fitted(1024).radius / DEFAULT.radius
    assert p.lines.split_tolerance == pytest.approx(2.0 * k, rel=0.02)
    assert p.lines.double_distance[1] == pytest.approx(12.0 * k, rel=0.02)
    assert p.edges.gaussian_size == 2 * round((9 * k - 1) / 2) + 1
    assert (p.edges.mask_margin, p.edges.prune_length) == (round(5 * k), round(5 * k))
    assert p.lines.lintel_length == pytest.approx((0.05, 0.20), rel=0.02)


def test_paper_band_on_a_centre_down_rig_is_warned_about() -> None:
    camera = RIGS["centre down"]
    (message,) = band_warnings(DetectorParams(), camera)
    assert "lintel band" in message and "-40.2..-15.7 deg" in message
    assert band_warnings(effective_params(DetectorParams(geometry="rig"), camera), camera) == []
    image = np.zeros((camera.height, camera.width), np.uint8)
    for_camera.cache_clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for _ in range(3):  # once per parameters and camera, not per frame
            run_stages(image, camera, DetectorParams())
    assert [str(w.message).endswith(message) for w in caught if w.category is RigWarning] == [True]


def test_paper_mode_detections_unchanged() -> None:
    """geometry: paper is the detector as it was: the stages called directly (no rig step)
    give the same doors, and rig mode on the default rig finds the same doors."""
    image = render(DEFAULT, [Door(20.0, 1.8, frame_m=0.05), Door(-100.0, 2.4)])
    paper = detect(image, DEFAULT, DetectorParams())
    assert paper
    p = DetectorParams()
    assert downstream(upstream(image, DEFAULT, p)[1], DEFAULT, p)[1] == paper
    rig = detect(image, DEFAULT, DetectorParams(geometry="rig"))
    assert [d.pattern for d in rig] == [d.pattern for d in paper]
