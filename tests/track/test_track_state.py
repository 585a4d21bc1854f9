"""Door state (Posada §3.2) on synthetic omni images and scans."""

import math

import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.records import Detection, Scan, Segment
from doorbench.track.state import DoorStateParams, door_state

CAM = OmniCamera()
B0, B1 = math.radians(60), math.radians(100)  # post 0 -> post 1 counter-clockwise
E_TOP, E_BOTTOM = math.radians(30), math.radians(-30)


def detection() -> Detection:
    segs = []
    for b in (B0, B1):
        (u0, v0), (u1, v1) = CAM.pixel_of([b, b], [E_TOP, E_BOTTOM])
        segs.append(Segment(u0, v0, u1, v1))
    return Detection("e", (True, True), (B0, B1), post_segment=(segs[0], segs[1]))


def image(open_door: bool, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    grid = CAM.pixel_grid()
    bearing, elev = CAM.bearing(grid), CAM.elevation(grid)
    img = 120 + rng.normal(0, 2.0, grid.shape[:2])  # plain wall, sensor noise
    wedge = (bearing > B0) & (bearing < B1) & (elev > E_BOTTOM) & (elev < E_TOP)
    if open_door:  # a cluttered room: random blocks of random grey
        blocks = rng.uniform(0, 255, (CAM.height // 4 + 1, CAM.width // 4 + 1))
        room = np.kron(blocks, np.ones((4, 4)))[: CAM.height, : CAM.width]
        img[wedge] = room[wedge]
    else:  # a door leaf: another plain grey
        img[wedge] = 90 + rng.normal(0, 2.0, int(wedge.sum()))
    near_post = (np.abs(bearing - B0) < 0.02) | (np.abs(bearing - B1) < 0.02)
    img[near_post & (elev > E_BOTTOM) & (elev < E_TOP)] = 20  # dark door case
    return np.clip(img, 0, 255).astype(np.uint8)


def scan(open_door: bool) -> Scan:
    angles = np.radians(np.arange(-180, 180, 1.0))
    ranges = np.full(angles.shape, 2.0)
    if open_door:
        ranges[(angles > math.radians(63)) & (angles < math.radians(97))] = np.inf
    return Scan(0, angles[0], math.radians(1.0), ranges, 0.1, 8.0)


@pytest.mark.parametrize("open_door", [False, True])
def test_texture_tells_open_from_closed(open_door):
    state, ev = door_state(image(open_door), CAM, detection(), None, DoorStateParams())
    assert state == ev["visual"] == ("open" if open_door else "closed")
    assert ev["pixels"] > 200


def test_texture_measures_separate_widely():
    p = DoorStateParams()
    _, closed = door_state(image(False), CAM, detection(), None, p)
    _, opened = door_state(image(True), CAM, detection(), None, p)
    for m in ("gradient", "std", "entropy"):
        assert opened[m] > 3 * closed[m]


def test_scan_failsafe_vetoes_an_open_view():
    state, ev = door_state(image(True), CAM, detection(), scan(False), DoorStateParams())
    assert (state, ev["visual"], ev["scan"]) == ("closed", "open", "closed")
    state, ev = door_state(image(True), CAM, detection(), scan(True), DoorStateParams())
    assert (state, ev["scan"]) == ("open", "open")
    assert ev["scan_span_m"] == 8.0 and ev["scan_post_m"] == 2.0  # no return reads range_max


def test_scan_decides_without_a_visual_region_and_one_post_gives_nothing():
    tiny = DoorStateParams(min_pixels=10**6)
    assert door_state(image(True), CAM, detection(), scan(True), tiny)[0] == "open"
    one = Detection("h", (True, False), (B0, 0.0))
    assert door_state(image(True), CAM, one, scan(True))[0] == ""
