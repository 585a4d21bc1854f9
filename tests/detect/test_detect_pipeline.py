"""The whole detector and its baselines on drawn omni frames (test geometry: detect_scenes)."""

import dataclasses

import numpy as np
import pytest
from detect_scenes import Door, render

from doorbench.camera import OmniCamera
from doorbench.detect.pipeline import (
    DetectorParams,
    detect,
    downstream,
    run_stages,
    upstream,
    vertical_bearings,
)

CAM = OmniCamera()
DOOR = Door(bearing_deg=-60.0, distance_m=2.5, frame_m=0.15)


def _err(det, door: Door) -> float:  # type: ignore[no-untyped-def]
    # a framed post's double line lies at the centre of the frame band
    truth = Door(door.bearing_deg, door.distance_m, door.width_m + door.frame_m).post_bearings()
    d = np.angle(np.exp(1j * (np.array(det.post_bearing) - np.array(truth))))
    return float(np.rad2deg(np.abs(d)).max())


@pytest.mark.parametrize("extractor", ["split", "lsd", "hough"])
def test_every_extractor_finds_a_framed_door(extractor: str) -> None:
    params = DetectorParams(extractor=extractor)
    dets = detect(render(CAM, [DOOR]), CAM, params)
    assert any(_err(d, DOOR) < 2.0 for d in dets), [(d.pattern, _err(d, DOOR)) for d in dets]


def test_baseline_segments_stay_in_the_usable_ring_and_pass_through_split_unchanged() -> None:
    image = render(CAM, [DOOR])
    for extractor in ("lsd", "hough"):
        _, contours = upstream(image, CAM, DetectorParams(extractor=extractor))
        assert len(contours) > 0 and all(len(c) == 2 for c in contours)
        r = np.hypot(contours.points[:, 0] - CAM.cx, contours.points[:, 1] - CAM.cy)
        assert r.min() >= CAM.blind_radius and r.max() <= CAM.radius
        lines, _ = downstream(contours, CAM, DetectorParams(extractor=extractor))
        assert len(lines.segments) == len(contours)


def test_stages_are_consistent_and_downstream_is_reusable() -> None:
    image = render(CAM, [DOOR])
    p = DetectorParams()
    stages = run_stages(image, CAM, p)
    _, contours = upstream(image, CAM, p)
    q = dataclasses.replace(p, patterns=dataclasses.replace(p.patterns, patterns_enabled="e"))
    _, only_e = downstream(contours, CAM, q)
    assert stages.detections == detect(image, CAM, p)
    assert all(d.pattern == "e" for d in only_e)
    # every line a door used is a frame line of the stage
    for m in stages.matches:
        assert all(0 <= i < len(stages.lines.doubles) for i in m.lines)


def test_vertical_bearings_include_the_door_posts() -> None:
    bearings = vertical_bearings(render(CAM, [DOOR]), CAM)
    truth = Door(DOOR.bearing_deg, DOOR.distance_m, DOOR.width_m + DOOR.frame_m).post_bearings()
    for t in truth:
        assert np.min(np.abs(np.rad2deg(np.angle(np.exp(1j * (bearings - t)))))) < 2.0
    assert np.all(np.diff(bearings) >= 0)
