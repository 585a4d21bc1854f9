"""Labels and range scans against geometry the tests construct, and against the camera model."""

import dataclasses

import numpy as np
import pytest
from sim_worlds import corridor_world

from doorbench.camera import OmniCamera
from doorbench.records import Pose2D
from doorbench.sim.labels import Labeller, expected_pattern
from doorbench.sim.rangefinder import RangeFinderParams, scan
from doorbench.sim.scene import ROOM, compile_scene
from doorbench.sim.world import Distractor, Door, default_world, random_world

CAM = OmniCamera()


def _labels(world, pose):  # type: ignore[no-untyped-def]
    return Labeller(world, compile_scene(world), CAM).frame_labels(pose, "t")


@pytest.mark.parametrize(
    "pose", [Pose2D(2.5, 0.1, 0.3), Pose2D(4.2, -0.2, 2.0), Pose2D(6.0, 0.3, -2.8)]
)
def test_post_bearings_and_segments_agree_with_the_camera_model(
    flush_door: Door, pose: Pose2D
) -> None:
    world = corridor_world((flush_door,))
    (lab,) = _labels(world, pose).doors
    edges = np.array([[3.55, 1.0], [4.45, 1.0]])  # the opening's edges, by construction
    rel = edges - [pose.x, pose.y]
    want = np.arctan2(rel[:, 1], rel[:, 0]) - pose.theta
    want = (want + np.pi) % (2 * np.pi) - np.pi
    order = np.argsort([want[0], want[1]]) if abs(want[0] - want[1]) < np.pi else [1, 0]
    # post 0 -> post 1 counter-clockwise
    assert np.sin(lab.post_bearing[1] - lab.post_bearing[0]) > 0
    got = sorted(lab.post_bearing)
    assert np.allclose(got, sorted(want), atol=1e-9), (got, want, order)
    for b, seg in zip(lab.post_bearing, lab.post_segment, strict=True):
        ends = seg.as_array()
        assert np.allclose(CAM.bearing(ends), b, atol=1e-9)
        k = int(np.argmin(np.abs(((want - b) + np.pi) % (2 * np.pi) - np.pi)))
        d = np.hypot(*rel[k])
        top_elev = min(np.arctan2(2.05 - 1.2, d), float(CAM.elevation_of_radius(CAM.blind_radius)))
        assert CAM.elevation(ends[0]) == pytest.approx(top_elev, abs=1e-9)
        assert CAM.elevation(ends[1]) == pytest.approx(
            max(np.arctan2(-1.2, d), float(CAM.elevation_of_radius(CAM.radius))), abs=1e-9
        )
    assert lab.distance == pytest.approx(np.hypot(4.0 - pose.x, 1.0 - pose.y))


def test_robot_pose_in_the_door_frame_is_posada_eq_7(flush_door: Door) -> None:
    world = corridor_world((flush_door,))
    pose = Pose2D(3.1, -0.35, 0.4)
    (lab,) = _labels(world, pose).doors
    c, s = np.cos(pose.theta), np.sin(pose.theta)
    edges = {}
    for x in (3.55, 4.45):
        dx, dy = x - pose.x, 1.0 - pose.y
        edges[x] = np.array([c * dx + s * dy, -s * dx + c * dy])  # robot frame
    b = {x: np.arctan2(v[1], v[0]) for x, v in edges.items()}
    l1, l2 = (
        (edges[3.55], edges[4.45])
        if np.isclose(b[3.55], lab.post_bearing[0])
        else (edges[4.45], edges[3.55])
    )
    k1, b1, k2, b2 = (
        np.hypot(*l1),
        np.arctan2(l1[1], l1[0]),
        np.hypot(*l2),
        np.arctan2(l2[1], l2[0]),
    )
    xd = (k1 * np.cos(b1) + k2 * np.cos(b2)) / 2  # eq. (6), L1 = post 0, L2 = post 1
    yd = (k1 * np.sin(b1) + k2 * np.sin(b2)) / 2
    td = np.arctan2(k1 * np.sin(b1) - k2 * np.sin(b2), k1 * np.cos(b1) - k2 * np.cos(b2))
    z = (-xd * np.cos(td) - yd * np.sin(td), xd * np.sin(td) - yd * np.cos(td), -td)  # eq. (7)
    got = lab.robot_in_door
    assert (got.x, got.y) == pytest.approx(z[:2], abs=1e-9)
    assert np.cos(got.theta - z[2]) == pytest.approx(1.0)
    assert got.y < 0  # documented: y_D points away from the robot's side


def test_a_person_in_front_of_a_post_hides_it(flush_door: Door) -> None:
    person = Distractor(id="P", cls="person", x=3.775, y=0.5, height=1.8, width=0.45)
    world = corridor_world((flush_door,), (person,))
    lab = _labels(world, Pose2D(4.0, 0.0, np.pi / 2))
    (door,) = lab.doors
    hidden = int(np.argmax(door.post_bearing))  # the post at x = 3.55 is to the robot's left
    assert not door.post_visible[hidden] and door.post_visible[1 - hidden]
    assert door.occluded_by == "P" and 0.2 < door.occlusion < 0.8
    assert door.pattern in ("j", "h")  # one post and the lintel
    assert "person" in {d.cls for d in lab.distractors}


def test_expected_pattern_follows_the_design_table() -> None:
    assert expected_pattern(["D", "D"], "D") == "a"
    assert expected_pattern(["D", "D"], "S") == "b"
    assert expected_pattern(["D", "S"], "D") == "c"  # a double line fills a single slot
    assert expected_pattern(["S", "S"], "S") == "d"
    assert expected_pattern(["D", "D"], None) == "e"
    assert expected_pattern(["D"], "D") == "f"
    assert expected_pattern(["D"], "S") == "g"
    assert expected_pattern(["S"], "D") == "h"
    assert expected_pattern(["S", "D"], None) == "i"
    assert expected_pattern(["S"], "S") == "j"
    assert expected_pattern(["D"], None) == "" and expected_pattern([], "D") == ""


def _expected_ranges(pose: Pose2D, angles: np.ndarray, length: float) -> np.ndarray:
    """Distances to the walls of the 2 m x ``length`` corridor box, by hand."""
    phi = pose.theta + angles
    c, s = np.cos(phi), np.sin(phi)
    with np.errstate(divide="ignore"):
        ty = np.where(s > 0, (1.0 - pose.y) / s, (-1.0 - pose.y) / s)
        tx = np.where(c > 0, (length - pose.x) / c, (0.0 - pose.x) / c)
    return np.minimum(np.where(ty > 0, ty, np.inf), np.where(tx > 0, tx, np.inf))


def test_laser_hits_the_constructed_walls_exactly() -> None:
    world = corridor_world(length=10.0)
    pose = Pose2D(3.0, 0.2, 0.35)
    exact = RangeFinderParams(sigma_m=0.0, sigma_rel=0.0, dropout=0.0, range_max=30.0)
    s = scan(compile_scene(world), pose, 0, exact, np.random.default_rng(0))
    want = _expected_ranges(pose, s.angles(), 10.0)
    assert np.allclose(s.ranges, want, atol=1e-5)
    noisy = scan(
        compile_scene(world),
        pose,
        0,
        RangeFinderParams(dropout=0.0, range_max=30.0),
        np.random.default_rng(1),
    )
    err = noisy.ranges - want
    assert 0.005 < np.std(err) < 0.05 and abs(np.mean(err)) < 0.005


def test_scan_sees_cabinets_closed_leaves_and_into_open_rooms_but_not_pictures_above_it() -> None:
    cab = Distractor(id="C", cls="cabinet", side="right", x=5.0, width=1.0, depth=0.5, height=1.0)
    pic = Distractor(id="P", cls="picture", side="left", x=6.0, width=1.0, height=0.5, z0=1.3)
    door = Door(id="D", side="left", x=3.0, width=0.9, recess=0.1, state="open", room_depth=3.0)
    exact = RangeFinderParams(sigma_m=0.0, sigma_rel=0.0, dropout=0.0, range_max=30.0)

    def beam(world, x: float, side: int) -> float:  # type: ignore[no-untyped-def]
        s = scan(compile_scene(world), Pose2D(x, 0.0, 0.0), 0, exact, np.random.default_rng(0))
        return float(s.ranges[int(np.argmin(np.abs(s.angles() - side * np.pi / 2)))])

    world = corridor_world((door,), (cab, pic))
    assert beam(world, 5.0, -1) == pytest.approx(0.5, abs=1e-4)  # cabinet front, 1 m - 0.5 m
    assert beam(world, 6.0, 1) == pytest.approx(1.0, abs=1e-4)  # the wall behind the picture
    assert beam(world.with_door_states({"D": "closed"}), 3.0, 1) == pytest.approx(1.1, abs=1e-4)
    assert 1.6 < beam(world, 3.0, 1) <= 4.1 + 1e-4  # through the open door into the room


def test_sonar_ring_returns_the_nearest_echo_in_its_cone() -> None:
    world = corridor_world(length=10.0)
    pose = Pose2D(5.0, 0.0, 0.0)
    p = RangeFinderParams.sonar_ring()
    s = scan(
        compile_scene(world),
        pose,
        0,
        RangeFinderParams(**{**p.__dict__, "sigma_m": 0.0, "sigma_rel": 0.0, "dropout": 0.0}),
        np.random.default_rng(0),
    )
    assert len(s.ranges) == 16
    k = int(np.argmin(np.abs(s.angles() - np.pi / 2)))
    assert s.ranges[k] == pytest.approx(1.0, abs=1e-6)  # the perpendicular ray is in the cone


@pytest.mark.parametrize("x", [4.0, 4.6, 5.2, 5.7, 6.2])
def test_lintel_ends_of_doors_1_to_3_m_away_lie_at_17_to_28_percent_of_the_radius(
    flush_door: Door, x: float
) -> None:
    """Posada §2.2 selects lintels 17-28 % of the radius from the centre: the default rig
    puts the lintel of a door 1-3 m away there (design notes, Camera model)."""
    (lab,) = _labels(corridor_world((flush_door,)), Pose2D(x, 0.0, 0.0)).doors
    seg = lab.lintel_segment.as_array()
    assert all(1.0 <= np.hypot(edge - x, 1.0) <= 3.0 for edge in (3.55, 4.45))
    fractions = np.hypot(seg[:, 0] - CAM.cx, seg[:, 1] - CAM.cy) / CAM.radius
    assert np.all((fractions > 0.169) & (fractions < 0.28)), fractions


@pytest.mark.parametrize("side", ["left", "right"])
def test_robot_in_the_corridor_has_negative_y_in_every_door_frame(side: str) -> None:
    door = Door(id="D", side=side, x=5.0, width=0.89)
    world = corridor_world((door,))
    for pose in (Pose2D(2.0, 0.3, 0.1), Pose2D(5.0, -0.2, 2.5), Pose2D(8.0, 0.0, -1.0)):
        (lab,) = _labels(world, pose).doors
        assert lab.robot_in_door.y < 0
        assert np.sin(lab.post_bearing[1] - lab.post_bearing[0]) > 0
        # |y| is the distance to the wall plane (1 m from the midline)
        wall_y = 1.0 if side == "left" else -1.0
        assert -lab.robot_in_door.y == pytest.approx(abs(wall_y - pose.y), abs=1e-9)


def test_leaving_room_faces_out_of_the_occlusion_tests_changes_no_label() -> None:
    """From inside the convex corridor nothing in a room can hide a corridor point, so the
    labeller's short cut must give the labels that testing every face gives."""
    world = default_world()
    scene = compile_scene(world)
    fast = Labeller(world, scene, CAM)
    slow = Labeller(world, scene, CAM)
    slow._corridor_faces = slow._faces
    assert len(fast._corridor_faces[0]) < len(fast._faces[0])
    for pose in (Pose2D(2.5, 0.1, 0.3), Pose2D(6.0, 0.5, 1.57), Pose2D(17.5, -0.5, -1.6)):
        assert fast.frame_labels(pose, "t") == slow.frame_labels(pose, "t")


@pytest.mark.parametrize("seed", range(6))
def test_furniture_stays_in_its_room_and_out_of_the_door_swing(seed: int) -> None:
    """Every face of a room lies on its floor rectangle, and no furniture is in the sector a
    leaf sweeps (up to 120 deg, the schema's largest angle; a neighbour's wall may be nearer)."""
    world = random_world(seed)
    world = dataclasses.replace(world, doors=tuple(d.with_state("open") for d in world.doors))
    scene = compile_scene(world)
    for g in scene.doors:
        x0, x1, y0, y1 = scene.rooms[g.room, :4]
        a, b = (int(v) for v in scene.rooms[g.room, 8:10])
        pts = np.concatenate([scene.p0[a:b], scene.p1[a:b]])
        assert np.all((pts[:, 0] >= x0 - 1e-9) & (pts[:, 0] <= x1 + 1e-9))
        assert np.all((pts[:, 1] >= y0 - 1e-9) & (pts[:, 1] <= y1 + 1e-9))
        door = g.door
        leaf = door.width / door.leaves
        hinges = [(g.lo, 1.0), (g.hi, -1.0)] if door.leaves == 2 else []
        if door.leaves == 1:
            hinges = [(g.lo, 1.0)] if door.hinge == "start" else [(g.hi, -1.0)]
        t = np.linspace(0.0, 1.0, 50)[:, None]
        rows = np.arange(a, b)[scene.kind[a:b] != ROOM]  # furniture, not the room's walls
        samples = scene.p0[rows][None] + t[..., None] * (scene.p1[rows] - scene.p0[rows])[None]
        rel = samples.reshape(-1, 2) - g.frame.origin
        s, w = rel @ g.frame.t, rel @ g.frame.out - door.recess
        for h, sign in hinges:
            angle = np.degrees(np.arctan2(w, sign * (s - h)))
            swept = (np.hypot(s - h, w) < leaf) & (angle > 1e-6) & (angle <= 120.0)
            assert not np.any(swept), (seed, door.id)
