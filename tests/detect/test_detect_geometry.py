"""The geometric check of door candidates (posada+geometry) on objects the tests place at
door-like bearings: what no door can be is rejected for the right reason."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from detect_scenes import Door, render

from doorbench.camera import OmniCamera, Rig
from doorbench.detect.geometry import REASONS, measure, ring_elevations, verdict, verify
from doorbench.detect.pipeline import DetectorParams
from doorbench.detect.registry import DETECTORS, detector_names
from doorbench.detect.rig import DoorGeometry
from doorbench.records import Detection, Frame, Segment

CAM = OmniCamera()
GEO = DoorGeometry()


def candidate(
    bearing_deg: float,
    distance: float,
    width: float,
    bottom: float,
    top: float,
    camera: OmniCamera = CAM,
) -> Detection:
    """A pattern-a candidate: two vertical edges from ``bottom`` to ``top`` metres above the
    floor and the horizontal edge between their tops, on a wall facing the robot."""
    c = Door(bearing_deg, distance, width_m=width, height_m=top).corners()
    c[[0, 3], 2] = bottom
    px = camera.point_to_pixel(c)
    bearings = tuple(float(np.arctan2(c[k, 1], c[k, 0])) for k in (1, 2))
    posts = (Segment(*px[1], *px[0]), Segment(*px[2], *px[3]))
    return Detection("a", (True, True), bearings, posts, has_lintel=True,
                     lintel_segment=Segment(*px[1], *px[2]))  # fmt: skip


def reason(d: Detection, camera: OmniCamera = CAM) -> str | None:
    return verdict(measure(d, camera, GEO, 2.05), GEO)


def test_a_door_passes() -> None:
    assert reason(candidate(40.0, 2.0, 0.9, 0.0, 2.05)) is None
    assert reason(candidate(-60.0, 2.5, 1.6, 0.0, 2.1)) is None  # a double door


def test_wall_ceiling_edge_is_not_at_door_height() -> None:
    """Room corners (floor to a 2.7 m ceiling) as posts and the ceiling edge as the lintel."""
    assert reason(candidate(40.0, 2.0, 1.0, 0.0, 2.7)) == "lintel height"


def test_furniture_top_is_not_at_door_height() -> None:
    assert reason(candidate(40.0, 2.0, 0.9, 0.0, 1.4)) == "lintel height"  # a cupboard


@pytest.mark.parametrize(("bottom", "top", "what"), [(0.9, 2.0, "window"), (1.0, 1.6, "shelf"),
                                                     (1.3, 1.9, "picture")])  # fmt: skip
def test_posts_that_do_not_reach_the_floor(bottom: float, top: float, what: str) -> None:
    assert reason(candidate(40.0, 2.0, 0.9, bottom, top)) == "posts off the floor", what


def test_too_narrow_or_too_wide() -> None:
    assert reason(candidate(40.0, 2.0, 0.4, 0.0, 2.05)) == "width"
    assert reason(candidate(40.0, 2.0, 2.4, 0.0, 2.05)) == "width"


def test_on_a_low_rig_too() -> None:
    cam = CAM.with_rig(Rig(mount_height_m=0.6))
    assert reason(candidate(40.0, 2.0, 0.9, 0.0, 2.05, cam), cam) is None
    assert reason(candidate(40.0, 2.0, 1.0, 0.0, 2.7, cam), cam) == "lintel height"
    assert reason(candidate(40.0, 2.0, 0.9, 0.9, 2.0, cam), cam) == "posts off the floor"


def posts_only(camera: OmniCamera, distance: float, width: float, top: float) -> Detection:
    """A pattern-e candidate: the two posts of a door facing the robot at bearing 40 deg,
    from the floor up to ``top`` metres (where their lines end), no lintel."""
    c = Door(40.0, distance, width_m=width, height_m=top).corners()
    px = camera.point_to_pixel(c)
    bearings = tuple(float(np.arctan2(c[k, 1], c[k, 0])) for k in (1, 2))
    posts = (Segment(*px[1], *px[0]), Segment(*px[2], *px[3]))
    return Detection("e", (True, True), bearings, posts)


def test_post_tops_cut_by_the_blind_disc_bound_the_height_from_below() -> None:
    """On a 0.6 m mount a door 1 m away has its top (2.05 m, 55 deg up) inside the blind
    disc: its posts end where the detector's ring ends. Their tops are then a lower bound of
    the door's height, not a lintel too low; the width is still measured from the feet."""
    cam = CAM.with_rig(Rig(mount_height_m=0.6))
    margin = 5.0  # edges.mask_margin
    top = ring_elevations(cam, margin)[1]
    assert top < np.arctan2(2.05 - 0.6, 1.0)  # the door's top is beyond the ring
    seen = 0.6 + 1.0 * np.tan(top - np.radians(0.5))  # where the post lines end, metres
    d = posts_only(cam, 1.0, 0.8, seen)
    mm = measure(d, cam, GEO, 2.05, ring_elevations(cam, margin))
    assert mm.top_cut and mm.feet == (True, True)
    assert mm.lintel_height_m == pytest.approx(seen, abs=0.05) and mm.lintel_height_m < 1.9
    assert abs(mm.width_m - 0.8) < 0.02
    assert verdict(mm, GEO) is None
    assert verdict(measure(d, cam, GEO, 2.05), GEO) == "lintel height"  # judged on the whole ring
    shelf = posts_only(cam, 2.5, 0.8, 1.8)  # fully seen, its top well inside the ring
    mm = measure(shelf, cam, GEO, 2.05, ring_elevations(cam, margin))
    assert not mm.top_cut and verdict(mm, GEO) == "lintel height"


def test_ambiguous_patterns_are_doors_only_when_measured() -> None:
    """Two single posts (pattern i) with their feet on the floor measure as a door; with
    their feet beyond the rim nothing says they are one."""
    door = posts_only(CAM, 2.0, 0.9, 2.05)
    i = Detection("i", door.post_present, door.post_bearing, door.post_segment)
    assert reason(i) is None
    lowest = CAM.elevation_range()[0]
    cut = [s.as_array().copy() for s in i.post_segment]
    for s, b in zip(cut, i.post_bearing, strict=True):  # lower ends out to the rim: no foot
        far = np.array([[np.cos(b) * np.cos(lowest), np.sin(b) * np.cos(lowest), np.sin(lowest)]])
        s[1] = CAM.point_to_pixel(far)[0]
    posts = (Segment(*cut[0].ravel()), Segment(*cut[1].ravel()))
    footless = dataclasses.replace(i, post_segment=posts)
    assert measure(footless, CAM, GEO, 2.05).feet == (False, False)
    assert verdict(measure(footless, CAM, GEO, 2.05), GEO, "i") == "ambiguous, unmeasured"
    assert verdict(measure(footless, CAM, GEO, 2.05), GEO, "d") is None


def test_verify_counts_every_rejection_by_reason_and_scores_the_rest() -> None:
    found = (
        candidate(40.0, 2.0, 0.9, 0.0, 2.05),  # a door
        candidate(100.0, 2.0, 1.0, 0.0, 2.7),  # a wall-ceiling edge
        candidate(-40.0, 2.0, 0.9, 0.9, 2.0),  # a window
        candidate(-140.0, 2.0, 0.9, 0.0, 2.25),  # a tall door
    )
    kept, rejected = verify(found, CAM, DetectorParams())
    assert tuple(r.reason for r in rejected) == ("lintel height", "posts off the floor")
    assert [r.detection for r in rejected] == [found[1], found[2]]
    assert set(r.reason for r in rejected) <= set(REASONS)
    assert [d.post_bearing for d in kept] == [found[0].post_bearing, found[3].post_bearing]
    assert kept[0].score == pytest.approx(1.0, abs=0.02)  # at the nominal height
    assert kept[1].score == pytest.approx(0.6, abs=0.03)  # 0.2 m of 0.25 m towards the end


def test_the_registered_variant_keeps_a_drawn_door() -> None:
    assert "posada+geometry" in detector_names()
    door = Door(30.0, 1.8)
    image = render(CAM, [door])
    frame = Frame(index=0, stamp_ns=0, image=image)
    out = DETECTORS["posada+geometry"].detect(frame, CAM, DetectorParams(), {})
    assert len(out.detections) == 1
    assert np.allclose(out.detections[0].post_bearing, door.post_bearings(), atol=np.radians(2))
