"""Rendered frames agree with their labels: posts and lintel ends lie on strong image
gradients, and what the labels call occluded is hidden in the image."""

import dataclasses

import cv2
import numpy as np
import pytest
from sim_worlds import corridor_world

from doorbench.camera import OmniCamera
from doorbench.records import Pose2D
from doorbench.sim.labels import Labeller
from doorbench.sim.render import Renderer, RenderParams, _lamp_light
from doorbench.sim.world import Distractor, Door, default_world

CAM = OmniCamera()


def _gradients(img: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    g = cv2.GaussianBlur(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY).astype(np.float32), (0, 0), 1.0)
    return cv2.Sobel(g, cv2.CV_32F, 1, 0) / 8, cv2.Sobel(g, cv2.CV_32F, 0, 1) / 8


def _across(gx: np.ndarray, gy: np.ndarray, p: np.ndarray, tangential: bool, r: float = 4) -> float:
    """Largest gradient component across (tangential) or along (radial) the radial line at p,
    within r px of p: a vertical world edge images as a radial line (design notes)."""
    phi = np.arctan2(p[1] - CAM.cy, p[0] - CAM.cx)
    t = (
        np.array([-np.sin(phi), np.cos(phi)])
        if tangential
        else np.array([np.cos(phi), np.sin(phi)])
    )
    best = 0.0
    for s in np.arange(-r, r + 0.5, 0.5):
        u, v = np.round(p + s * t).astype(int)
        best = max(best, abs(float(gx[v, u] * t[0] + gy[v, u] * t[1])))
    return best


@pytest.fixture(scope="module")
def office() -> tuple[Renderer, Labeller]:
    world = default_world()
    r = Renderer(world, CAM)
    return r, Labeller(world, r.scene, CAM)


POSES = [
    Pose2D(2.5, 0.0, np.pi / 2),
    Pose2D(1.0, 0.0, 0.0),
    Pose2D(13.0, 0.0, -np.pi / 2),
    Pose2D(10.5, 0.0, np.pi / 2),
    Pose2D(22.0, 0.0, -np.pi / 2),
]


@pytest.mark.parametrize("pose", POSES)
def test_posts_and_lintel_ends_lie_on_strong_gradients(office, pose: Pose2D) -> None:  # type: ignore[no-untyped-def]
    renderer, labeller = office
    gx, gy = _gradients(renderer.render(pose, np.random.default_rng(3)))
    checked = 0
    for door in labeller.frame_labels(pose, "t").doors:
        # ``contrast`` is the case's (or leaf's) against the wall: it describes the edges of a
        # closed door; an open one's posts stand against whatever its room shows behind them
        if door.distance > 3.5 or door.contrast < 0.2 or door.state != "closed":
            continue
        mid = float(np.angle(np.exp(1j * door.post_bearing[0]) + np.exp(1j * door.post_bearing[1])))
        for k in (0, 1):
            if not door.post_visible[k]:
                continue
            seg = door.post_segment[k].as_array()
            pts = [seg[0] + (seg[1] - seg[0]) * f for f in np.linspace(0.15, 0.85, 8)]
            on = np.median([_across(gx, gy, p, True) for p in pts])
            assert on > 6.0, (door.id, k, on)
            # the top end point is the corner of post and lintel: strong either way
            top = seg[0]
            assert max(_across(gx, gy, top, True, 3), _across(gx, gy, top, False, 3)) > 6.0
            # control: the middle of a closed leaf, well away from the posts, is flat
            far = [CAM.pixel_of(mid, CAM.elevation(p)) for p in pts]
            if (
                door.state == "closed"
                and min(np.hypot(*(f - p)) for f, p in zip(far, pts, strict=True)) > 15
            ):
                off = np.median([_across(gx, gy, f, True) for f in far])
                assert on > 4 * off, (door.id, k, on, off)
            checked += 1
        if door.lintel_visible:
            for end in door.lintel_segment.as_array():
                assert max(_across(gx, gy, end, True, 3), _across(gx, gy, end, False, 3)) > 6.0
    assert checked >= 2


def test_a_door_labelled_occluded_is_hidden_in_the_render() -> None:
    door = Door(
        id="F",
        side="left",
        x=4.0,
        width=0.9,
        recess=0.0,
        case_colour="#303030",
        leaf_colour="#8a6a4a",
    )
    person = Distractor(
        id="P", cls="person", x=3.775, y=0.5, height=1.8, width=0.45, colour="#2050a0"
    )
    pose = Pose2D(4.0, 0.0, np.pi / 2)
    with_person = corridor_world((door,), (person,))
    without = corridor_world((door,))
    r1, r0 = Renderer(with_person, CAM), Renderer(without, CAM)
    (lab,) = Labeller(with_person, r1.scene, CAM).frame_labels(pose, "t").doors
    img1 = r1.render(pose, np.random.default_rng(5)).astype(float)
    img0 = r0.render(pose, np.random.default_rng(5)).astype(float)
    for k in (0, 1):
        d = np.hypot(0.45, 1.0)  # both posts: 0.45 m to the side, 1 m ahead
        elev = np.arctan2(np.linspace(0.3, 1.4, 12) - 1.2, d)  # along the post, below the head
        pix = np.round(CAM.pixel_of(lab.post_bearing[k], elev)).astype(int)
        diff = np.abs(img1[pix[:, 1], pix[:, 0]] - img0[pix[:, 1], pix[:, 0]]).mean()
        if lab.post_visible[k]:
            assert diff < 6.0
        else:
            assert diff > 25.0
    assert lab.occluded_by == "P" and not all(lab.post_visible)


def _wall_region(pose: Pose2D, s: tuple[float, float], z: tuple[float, float]) -> np.ndarray:
    """Pixels whose ray meets the left wall plane (y = 1) at s[0] < x < s[1], z[0] < h < z[1]."""
    ray = CAM.pixel_to_ray(CAM.pixel_grid())
    c, sn = np.cos(pose.theta), np.sin(pose.theta)
    wx, wy = c * ray[..., 0] - sn * ray[..., 1], sn * ray[..., 0] + c * ray[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (1.0 - pose.y) / wy  # along the ray, per unit of its direction
        x, h = pose.x + t * wx, CAM.mount_height_m + t * ray[..., 2]
        return (t > 0) & (x > s[0]) & (x < s[1]) & (h > z[0]) & (h < z[1]) & CAM.usable_mask()


@pytest.mark.parametrize("name", ["office-a", "office-b", "office-c", "office-d"])
def test_an_open_doorway_is_more_textured_than_the_closed_leaf(name: str) -> None:
    """Posada §3.2's premise: between the posts a closed door shows a homogeneous leaf, an open
    one the random texture of the room behind it (furniture, shelves, windows). The region is
    the opening from the geometry the test builds (x 3.55..4.45 m on the wall 1.3 m ahead,
    floor to lintel), less 0.1 m at each side; texture is the mean gradient magnitude."""
    door = Door(id="F", side="left", x=4.0, width=0.9, recess=0.0, leaf_colour="#a47a52")
    pose = Pose2D(4.0, -0.3, np.pi / 2)
    region = _wall_region(pose, (3.65, 4.35), (0.1, 1.95))
    assert region.sum() > 2000
    texture = {}
    for state in ("closed", "open"):
        world = dataclasses.replace(corridor_world((door.with_state(state),)), name=name)
        r = Renderer(world, CAM)
        img = r.render(pose, np.random.default_rng(1))
        assert np.array_equal(img, Renderer(world, CAM).render(pose, np.random.default_rng(1)))
        gx, gy = _gradients(img)
        texture[state] = float(np.hypot(gx, gy)[region].mean())
    assert texture["open"] > 2.5 * texture["closed"], texture


@pytest.mark.parametrize("pose", [*POSES, Pose2D(6.0, 0.4, 1.2), Pose2D(17.5, -0.5, -1.9)])
def test_casting_rooms_only_through_their_doorways_changes_no_hit(office, pose: Pose2D) -> None:  # type: ignore[no-untyped-def]
    """The renderer casts a room's faces only in the columns that look through its doorway;
    casting every face in every column must give exactly the same hits."""
    renderer, _ = office
    culled = renderer.cast(pose)
    everything = Renderer(default_world(), CAM)
    everything._seen = lambda pose, ang: np.ones((len(everything.scene.rooms), ang.size), bool)  # type: ignore[method-assign]
    full = everything.cast(pose)
    for a, b in zip(culled, full, strict=True):
        assert np.array_equal(a, b)
    assert np.any(renderer._seen(pose, culled[-1]).sum(axis=1) < culled[-1].size)


def _cast_reference(renderer: Renderer, pose: Pose2D) -> list[tuple[list[float], ...]]:
    """Per column, in numpy over all segments (base ones, then the rooms' rows): the nearest
    floor-to-ceiling face (the first of equals), and the nearer other faces sorted stably
    by distance, at most ``max_hits - 1`` of them, then that face."""
    s = renderer.scene
    order = np.concatenate([renderer._base, *[np.arange(a, b) for a, b in renderer._rows]])
    p0, e, full = s.p0[order], (s.p1 - s.p0)[order], s.full[order]
    ang = pose.theta + renderer._col_bearing
    out = []
    for dx, dy in zip(np.cos(ang), np.sin(ang), strict=True):
        denom = dx * e[:, 1] - dy * e[:, 0]
        qx, qy = p0[:, 0] - pose.x, p0[:, 1] - pose.y
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qx * e[:, 1] - qy * e[:, 0]) / denom
            u = (qx * dy - qy * dx) / denom
        hit = (np.abs(denom) >= 1e-12) & (t > 1e-6) & (t < 1e30) & (u >= 0.0) & (u <= 1.0)
        walls = np.flatnonzero(hit & full)
        wall = walls[np.argmin(t[walls])] if walls.size else -1
        near = np.flatnonzero(hit & ~full & (t < (t[wall] if wall >= 0 else 1e30)))
        near = near[np.argsort(t[near], kind="stable")][: renderer.params.max_hits - 1]
        kept = [*near, wall] if wall >= 0 else list(near)
        out.append(
            (t[kept].tolist(), order[kept].tolist(), u[kept].tolist(), (denom[kept] < 0).tolist())
        )
    return out


@pytest.mark.parametrize("max_hits", [24, 3])
def test_column_hits_equal_the_numpy_reference(max_hits: int) -> None:
    renderer = Renderer(default_world(), CAM, RenderParams(max_hits=max_hits))
    for pose in (POSES[0], POSES[3], Pose2D(6.0, 0.4, 1.2)):
        hd, hs, hu, hb, hn, _ = renderer.cast(pose)
        got = [
            (hd[c, :n].tolist(), hs[c, :n].tolist(), hu[c, :n].tolist(), hb[c, :n].tolist())
            for c, n in enumerate(hn.tolist())
        ]
        assert got == _cast_reference(renderer, pose)
    assert max_hits > 3 or hn.max() == max_hits  # the truncation is exercised


def test_lamp_light_equals_the_sum_over_the_lamps() -> None:
    """``_lamp_light`` against the formula summed in plain Python, lamp by lamp."""
    rng = np.random.default_rng(4)
    lamps = np.column_stack([rng.uniform(0, 5, (9, 2)), rng.uniform(0.2, 1, (9, 2)),
                             rng.uniform(0, 1.5, 9), rng.uniform(2, 3, 9)])  # fmt: skip
    for _ in range(50):
        p, n = rng.uniform(0, 3, 3), rng.normal(size=3)
        lo, hi = sorted(rng.integers(0, 10, 2).tolist())
        want = 0.0
        for x, y, _, _, intensity, z in lamps[lo:hi].tolist():
            d = np.array([x, y, z]) - p
            r = float(np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) + 1e-6
            cos = max((n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / r, 0.0)
            want += intensity * (0.15 + 0.85 * cos) / (1.0 + (r / 3.0) ** 2)
        assert _lamp_light(*p, *n, lamps, lo, hi, 3.0) == want
