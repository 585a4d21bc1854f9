"""The whole detector and its baselines on drawn omni frames (test geometry: detect_scenes)."""

import dataclasses

import cv2
import numpy as np
import pytest
from detect_scenes import Door, render

from doorbench.camera import OmniCamera
from doorbench.detect.pipeline import (
    DetectorParams,
    detect,
    downstream,
    line_bearings,
    run_stages,
    upstream,
    vertical_bearings,
)
from doorbench.errors import DoorbenchError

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
    assert only_e and all(d.pattern == "e" for d in only_e)  # the framed door's D D posts
    assert any(_err(d, DOOR) < 2.0 for d in only_e), [_err(d, DOOR) for d in only_e]
    # every line a door used is a frame line of the stage
    for m in stages.matches:
        assert all(0 <= i < len(stages.lines.doubles) for i in m.lines)


def _lintel_chord(door: Door) -> float:
    """Length of the imaged lintel's chord (top corner to top corner), over the radius."""
    top = CAM.point_to_pixel(door.corners()[[1, 2]])
    return float(np.hypot(*(top[0] - top[1])) / CAM.radius)


def test_lintel_length_minimum_of_5_percent_of_the_radius() -> None:
    """Posada §2.2: a lintel is 5-20 % of the radius long. Doors 2 m away, narrow ones let
    through the width check: a 0.3 m door's lintel images at 3.6 % (clearly short: only
    found when the minimum is lowered to 2 %), a 0.6 m door's at 7.3 % (clearly long)."""
    p = DetectorParams()
    p = dataclasses.replace(p, patterns=dataclasses.replace(p.patterns, door_width_m=(0.2, 2.0)))
    low = dataclasses.replace(p, lines=dataclasses.replace(p.lines, lintel_length=(0.02, 0.2)))
    narrow, wide = Door(-40.0, 2.0, width_m=0.3), Door(-40.0, 2.0, width_m=0.6)
    assert _lintel_chord(narrow) < 0.04 and _lintel_chord(wide) > 0.07  # the test's geometry
    image = render(CAM, [narrow])
    assert detect(image, CAM, p) == []
    assert [(d.pattern, _err(d, narrow) < 2.0) for d in detect(image, CAM, low)] == [("d", True)]
    found = detect(render(CAM, [wide]), CAM, p)
    assert [(d.pattern, _err(d, wide) < 2.0) for d in found] == [("d", True)]


def test_vertical_bearings_include_the_door_posts() -> None:
    bearings = vertical_bearings(render(CAM, [DOOR]), CAM)
    truth = Door(DOOR.bearing_deg, DOOR.distance_m, DOOR.width_m + DOOR.frame_m).post_bearings()
    for t in truth:
        assert np.min(np.abs(np.rad2deg(np.angle(np.exp(1j * (bearings - t)))))) < 2.0
    assert np.all(np.diff(bearings) >= 0)


def _near(bearings: np.ndarray, t: float, deg: float) -> bool:
    return bool(np.min(np.abs(np.rad2deg(np.angle(np.exp(1j * (bearings - t))))), initial=99) < deg)


def test_vertical_bearings_give_both_edges_of_a_double_line_on_request() -> None:
    """A framed door's posts are double lines: 'one' gives their centre lines, 'both' the
    leaf's edge and the frame's outer edge of each post (Lee's door-frame area lies between)."""
    image = render(CAM, [DOOR])
    one = vertical_bearings(image, CAM)
    both = vertical_bearings(image, CAM, double_lines="both")
    inner = Door(DOOR.bearing_deg, DOOR.distance_m, DOOR.width_m).post_bearings()
    outer = Door(DOOR.bearing_deg, DOOR.distance_m, DOOR.width_m + 2 * DOOR.frame_m)
    edges = (*inner, *outer.post_bearings())
    nearest = [int(np.argmin(np.abs(np.angle(np.exp(1j * (both - t)))))) for t in edges]
    assert len(set(nearest)) == 4  # four distinct lines, one at each edge
    assert all(_near(both, t, 1.5) for t in edges)
    assert len(both) >= len(one) + 2 and np.all(np.diff(both) >= 0)
    with pytest.raises(DoorbenchError, match="double_lines"):
        vertical_bearings(image, CAM, double_lines="two")  # type: ignore[arg-type]


def test_vertical_bearings_leave_out_lines_of_small_elevation_span() -> None:
    """A radial stroke (a picture's edge: 1.0-1.35 m high, 1.5 m away, 13 deg of elevation)
    is a vertical line but spans too little elevation to bound a wall area."""
    image = render(CAM, [DOOR])
    b = np.deg2rad(150.0)
    x, y = 1.5 * np.cos(b), 1.5 * np.sin(b)
    ends = [CAM.point_to_pixel(np.array([x, y, z])) for z in (1.0, 1.35)]
    cv2.line(image, *[(round(float(u)), round(float(v))) for u, v in ends], 0, 2)
    assert _near(vertical_bearings(image, CAM), b, 3.0)  # nothing else within 30 deg
    kept = vertical_bearings(image, CAM, min_span_deg=15.0)
    assert not _near(kept, b, 3.0)
    truth = Door(DOOR.bearing_deg, DOOR.distance_m, DOOR.width_m + DOOR.frame_m).post_bearings()
    assert all(_near(kept, t, 2.0) for t in truth)


def test_line_bearings_of_a_computed_stage_equal_vertical_bearings() -> None:
    image = render(CAM, [DOOR])
    lines = run_stages(image, CAM, DetectorParams()).lines
    for mode in ("one", "both"):
        kw = dict(double_lines=mode, min_span_deg=15.0)
        assert np.array_equal(line_bearings(lines, CAM, **kw), vertical_bearings(image, CAM, **kw))  # type: ignore[arg-type]
