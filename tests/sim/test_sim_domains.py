"""Domains (office, home, lab): seeded generators of valid worlds, the confusers they place
labelled with their class where the tests' geometry says they are, and recordings that do not
depend on the number of workers."""

from pathlib import Path

import cv2
import numpy as np
import pytest
from sim_worlds import corridor_world

from doorbench.camera import OmniCamera
from doorbench.errors import DoorbenchError
from doorbench.records import PLACED_CONFUSERS, Pose2D
from doorbench.sim.domains import DOMAINS, domain_world, example_world
from doorbench.sim.labels import Labeller, LabelParams
from doorbench.sim.render import Renderer
from doorbench.sim.scene import Corner, compile_scene
from doorbench.sim.simulate import simulate
from doorbench.sim.textures import surface
from doorbench.sim.world import (
    Corridor,
    Distractor,
    Door,
    Lighting,
    Surfaces,
    World,
    bgr,
    world_from_mapping,
    world_to_mapping,
)

CAM = OmniCamera()
SMALL = OmniCamera.fitted(128)


def _labels(world: World, pose: Pose2D):  # type: ignore[no-untyped-def]
    return Labeller(world, compile_scene(world), CAM).frame_labels(pose, "t")


def _bearing(pose: Pose2D, xy: tuple[float, float]) -> float:
    b = np.arctan2(xy[1] - pose.y, xy[0] - pose.x) - pose.theta
    return float((b + np.pi) % (2 * np.pi) - np.pi)


def _within(b: float, span: tuple[float, float], tol: float = 1e-6) -> bool:
    width, offset = (span[1] - span[0]) % (2 * np.pi), (b - span[0]) % (2 * np.pi)
    return offset <= width + tol or offset >= 2 * np.pi - tol


@pytest.mark.parametrize("domain", DOMAINS)
def test_each_generator_is_deterministic_and_its_worlds_valid(domain: str) -> None:
    worlds = [domain_world(domain, s) for s in range(6)]
    assert worlds == [domain_world(domain, s) for s in range(6)]
    assert len({w.name for w in worlds}) == 6 and worlds[0] != worlds[1]
    for w in worlds:  # validated on the way back in (ids, doors in the corridor, no overlap)
        assert world_from_mapping(world_to_mapping(w)) == w
        spans = sorted(d.span() + (d.side,) for d in w.doors)
        for side in ("left", "right"):
            s = [x[:2] for x in spans if x[2] == side]
            assert all(a[1] <= b[0] for a, b in zip(s, s[1:], strict=False))
        compile_scene(w)
    assert example_world(domain) == domain_world(domain, 0)


def test_the_domains_have_the_buildings_features() -> None:
    for s in range(5):
        home, lab = domain_world("home", s), domain_world("lab", s)
        assert 2.25 <= home.corridor.height <= 2.6 and home.corridor.width <= 1.4
        assert {x.cls for x in home.distractors} >= {"rug", "furniture"}
        assert any(x.cls == "window" for x in home.distractors)
        assert any(d.leaves == 2 and d.width >= 1.6 for d in lab.doors)
        assert {x.cls for x in lab.distractors} >= {"handrail", "sign", "equipment"}
        assert lab.corridor.width >= 2.4
    assert any(d.glazing > 0 for s in range(5) for d in domain_world("office", s).doors)
    with pytest.raises(DoorbenchError, match="domain 'castle'"):
        domain_world("castle", 0)


def test_windows_near_doors_in_homes() -> None:
    """A home's windows stand 0.15-0.5 m beyond a door's case (issue #15)."""
    for s in range(5):
        w = domain_world("home", s)
        for win in (x for x in w.distractors if x.cls == "window"):
            gaps = [
                min(
                    abs(win.x - win.width / 2 - d.span()[1]),
                    abs(d.span()[0] - win.x - win.width / 2),
                )
                for d in w.doors
                if d.side == win.side
            ]
            assert min(gaps) <= 0.5 + 1e-6


def test_glazing_mullions_are_labelled_where_they_stand() -> None:
    door = Door(id="G", side="left", x=5.0, width=0.9, glazing=1.5, hinge="start")
    world = corridor_world((door,))
    pose = Pose2D(2.5, 0.0, 0.0)
    mullions = {d.id: d for d in _labels(world, pose).distractors if d.cls == "glass-mullion"}
    # the glazing runs from the hinge-side case (x 5 - 0.45 - 0.05) 1.5 m towards the start:
    # two panes, mullions at its far end and in the middle, 5 cm wide
    far = 5.0 - 0.45 - 0.05 - 1.5
    for ident, s in (("G-M1", far), ("G-M2", far + 0.75)):
        assert _within(_bearing(pose, (s + 0.025, 1.0)), mullions[ident].bearing)
    assert "G-rails" in mullions
    # nothing behind the glass below its head: a ray at 1 m height sees into the room
    scene = compile_scene(world)
    wall = scene.owner_index("wall", "left")
    below = (
        (scene.owner == wall)
        & (np.minimum(scene.p0[:, 0], scene.p1[:, 0]) < far + 1.0)
        & (np.maximum(scene.p0[:, 0], scene.p1[:, 0]) > far + 0.2)
    )
    assert below.any() and np.all(scene.z0[below] >= door.height + door.case_width - 1e-9)


@pytest.mark.parametrize("cls", PLACED_CONFUSERS)
def test_each_placed_confuser_is_labelled_with_its_class(cls: str) -> None:
    item = {
        "furniture": Distractor(
            id="F", cls="furniture", side="left", x=4.0, width=1.0, depth=0.5, height=2.0
        ),
        "rug": Distractor(id="R", cls="rug", x=4.0, y=0.0, width=2.0, depth=0.8, height=0.012),
        "sign": Distractor(
            id="S", cls="sign", side="left", x=4.0, width=0.3, height=0.2, z0=1.5, depth=0.0
        ),
        "handrail": Distractor(
            id="H", cls="handrail", side="left", x=4.0, width=3.0, depth=0.08, height=0.05, z0=0.9
        ),
        "equipment": Distractor(
            id="E", cls="equipment", x=4.0, y=0.5, width=0.6, depth=0.4, height=1.2
        ),
    }[cls]
    world = corridor_world(distractors=(item,))
    pose = Pose2D(2.0, -0.3, 0.2)
    found = [d for d in _labels(world, pose).distractors if d.id == item.id]
    assert len(found) == 1 and found[0].cls == cls
    on_wall = item.cls in ("furniture", "sign", "handrail")
    centre = (item.x, 1.0 - item.depth / 2) if on_wall else (item.x, item.y)
    assert _within(_bearing(pose, centre), found[0].bearing)
    assert found[0].distance == pytest.approx(
        np.hypot(centre[0] - pose.x, centre[1] - pose.y), abs=0.5
    )


def test_corridor_corners_are_labelled_unless_hidden() -> None:
    pose = Pose2D(2.0, 0.0, 0.0)
    corners = {
        d.id: d for d in _labels(corridor_world(), pose).distractors if d.cls == "room-corner"
    }
    ends = {"start": 0.0, "end": 10.0}
    sides = {"left": 1.0, "right": -1.0}
    for ident, xy in (
        (f"corner-{e}-{s}", (x, y)) for e, x in ends.items() for s, y in sides.items()
    ):
        b = _bearing(pose, xy)
        assert corners[ident].bearing == pytest.approx((b, b))
        assert corners[ident].distance == pytest.approx(np.hypot(xy[0] - 2.0, xy[1]))
    # a pillar against the left wall at x 1 stands between the robot and the start-left corner
    pillar = Distractor(id="P", cls="pillar", side="left", x=0.9, width=0.6, depth=0.5)
    ids = {d.id for d in _labels(corridor_world(distractors=(pillar,)), pose).distractors}
    assert "corner-start-left" not in ids and "corner-start-right" in ids


def test_a_corner_is_seen_only_from_inside_its_angle() -> None:
    c = Corner("c", np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    assert c.seen_from(np.array([1.0, 2.0]))
    assert not c.seen_from(np.array([-1.0, 2.0])) and not c.seen_from(np.array([1.0, -0.5]))
    # a room's front corners lie in the corridor's wall plane: never labelled from the corridor
    door = Door(id="D", side="left", x=5.0, width=0.9, state="open")
    ids = {d.id for d in _labels(corridor_world((door,)), Pose2D(5.0, 0.0, 0.0)).distractors}
    assert not any(i.startswith("corner-D-front") for i in ids)


def test_the_wall_ceiling_edge_is_labelled_where_lintels_fall() -> None:
    """A low (2.3 m) ceiling: the stretch of the left wall-ceiling edge ahead of the robot
    whose elevation lies between those of a 2.05 m lintel 3 m and 1 m away."""
    world = World(name="low", corridor=Corridor(length=12.0, width=2.0, height=2.3))
    pose = Pose2D(5.0, 0.0, 0.0)
    p = LabelParams()
    rise, m = p.lintel_height - CAM.mount_height_m, CAM.mount_height_m
    e_lo, e_hi = np.arctan2(rise, 3.0), np.arctan2(rise, 1.0)
    cam_lo, cam_hi = CAM.elevation_range()
    e_lo, e_hi = max(e_lo, cam_lo), min(e_hi, cam_hi)
    r_near, r_far = (2.3 - m) / np.tan(e_hi), (2.3 - m) / np.tan(e_lo)  # horizontal distances
    dx_near, dx_far = np.sqrt(r_near**2 - 1.0), np.sqrt(r_far**2 - 1.0)
    labels = [d for d in _labels(world, pose).distractors if d.cls == "wall-ceiling"]
    ahead = [d for d in labels if d.id.startswith("ceiling-left") and 0 < d.bearing[0] < np.pi / 2]
    assert len(ahead) == 1
    lo, hi = ahead[0].bearing
    step = np.radians(2.0)  # the edge is sampled every 5 cm
    assert lo == pytest.approx(np.arctan2(1.0, dx_far), abs=step)
    assert hi == pytest.approx(np.arctan2(1.0, dx_near), abs=step)
    assert ahead[0].distance == pytest.approx(r_near, abs=0.06)
    assert {d.id.split("-")[1] for d in labels} >= {"left", "right"}


@pytest.mark.parametrize("domain", DOMAINS)
def test_one_and_two_workers_write_identical_bytes_in_every_domain(
    domain: str, tmp_path: Path
) -> None:
    kw = dict(world=domain_world(domain, 3), scenarios=("corridor", "approach"), frames=6, seed=3,
              camera=SMALL, progress=False, domain=domain)  # fmt: skip
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    simulate(a, workers=1, **kw)  # type: ignore[arg-type]
    simulate(b, workers=2, **kw)  # type: ignore[arg-type]
    assert a.read_bytes() == b.read_bytes()


def test_floorboard_seams_are_labelled_along_the_boards() -> None:
    """Seams along the corridor image near radial ahead and behind, within 15 deg (Posada
    §2.2's vertical tolerance); boards across the corridor, towards the side walls."""
    pose = Pose2D(4.0, 0.2, 0.3)
    for pattern, ways in (("boards", (0.0, np.pi)), ("boards-across", (np.pi / 2, -np.pi / 2))):
        world = World(
            name="b",
            corridor=Corridor(length=10.0, width=2.0, height=2.7),
            surfaces=Surfaces(floor_pattern=pattern),
        )
        boards = [d for d in _labels(world, pose).distractors if d.cls == "floorboard"]
        assert len(boards) == 2
        tol = np.radians(15.0)
        for label, a in zip(boards, ways, strict=True):
            b = (a - pose.theta + np.pi) % (2 * np.pi) - np.pi
            assert _within(b, label.bearing) and _within(b + tol - 1e-3, label.bearing)
            assert not _within(b + tol + 0.02, label.bearing)
    assert not [d for d in _labels(corridor_world(), pose).distractors if d.cls == "floorboard"]


def test_daylight_through_a_window_lights_the_floor_before_it() -> None:
    window = Distractor(id="W", cls="window", side="left", x=5.0, width=1.2, height=1.2, z0=0.9)
    pose = Pose2D(5.0, -0.9, 0.0)
    dark = corridor_world(distractors=(window,))
    sunny = World(name="test", corridor=dark.corridor, distractors=(window,),
                  lighting=Lighting(daylight=1.5))  # fmt: skip
    assert len(compile_scene(sunny).lamps) == len(compile_scene(dark).lamps) + 1
    # the floor just in front of the window (0.3 m from the wall, 1.6 m from the robot)
    pix = CAM.pixel_of(_bearing(pose, (5.0, 0.7)), float(np.arctan2(-CAM.mount_height_m, 1.6)))
    u, v = (int(round(c)) for c in pix)
    lit = [
        Renderer(w, CAM).radiance(pose)[v - 2 : v + 3, u - 2 : u + 3].mean() for w in (dark, sunny)
    ]
    assert lit[1] > 1.2 * lit[0]


def test_pictures_show_the_photograph_they_name() -> None:
    pic = Distractor(id="P", cls="picture", side="left", x=5.0, width=0.6, height=0.45, z0=1.35,
                     photo="astronaut", colour="#202020")  # fmt: skip
    scene = compile_scene(corridor_world(distractors=(pic,)))
    (row,) = np.flatnonzero(scene.owner == scene.owner_index("distractor", "P"))
    decal = scene.decals[scene.decal[row]]
    rows, cols = decal.shape[:2]
    b = max(3, rows // 12)
    import skimage.data  # the photograph itself, cropped to the picture's aspect by hand

    img = skimage.data.astronaut()[:, :, ::-1].astype(np.float32) / 255
    h, w = rows - 2 * b, cols - 2 * b
    keep = int(round(img.shape[0] * w / h))
    crop = img[:, (img.shape[1] - keep) // 2 : (img.shape[1] - keep) // 2 + keep]
    want = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)
    assert np.abs(decal[b:-b, b:-b] - want).max() < 1e-5
    assert np.allclose(decal[:b], bgr("#202020"))


def test_wood_grain_runs_along_the_plank() -> None:
    wood = surface("wood")
    along = np.abs(np.diff(wood, axis=1)).mean()
    across = np.abs(np.diff(wood, axis=0)).mean()
    assert across > 3 * along and abs(float(wood.mean())) < 1e-3 and np.abs(wood).max() <= 0.5
