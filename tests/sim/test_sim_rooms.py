"""Rooms as parts of the plan: a robot inside a room of known size sees its door from the room
side (bearings, distance, door frame by hand), the inside flag, the range finder's walls, the
renderer's hits, the YAML schema of rooms, determinism of the room scenarios, and recordings
written before the inside flag existed."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from sim_worlds import corridor_world, flush_door

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.inspect import label_stats
from doorbench.data.reader import open_recording
from doorbench.data.writer import RecordingWriter
from doorbench.errors import DoorbenchError
from doorbench.records import DoorLabel, FrameLabels, Pose2D
from doorbench.sim.labels import Labeller
from doorbench.sim.rangefinder import RangeFinderParams, scan
from doorbench.sim.render import Renderer, ceiling_hit
from doorbench.sim.scenarios import scenario_runs
from doorbench.sim.scene import compile_scene
from doorbench.sim.simulate import simulate
from doorbench.sim.world import (
    Door,
    Room,
    World,
    default_world,
    world_from_mapping,
    world_to_mapping,
)

CAM = OmniCamera()
SMALL = OmniCamera.fitted(128)
# The test's room: behind the left wall (y = 1), x 2..6, 4 m deep from the wall plane
# (back wall at y = 5), a 0.1 m thick wall to the corridor (room face at y = 1.1), empty.
ROOM = Room(id="R", side="left", x0=2.0, x1=6.0, depth=4.0, wall=0.1, windows=0, furnished=False)
INSIDE = Pose2D(4.0, 3.0, -np.pi / 2)  # 1.9 m from the room face, looking at the door


def _world(**door_change: object):  # type: ignore[no-untyped-def]
    """The flush door F (x = 4, 0.9 m, no recess) in ROOM, and a door G with a room of its own."""
    f = dataclasses.replace(flush_door(), **door_change)  # type: ignore[arg-type]
    g = dataclasses.replace(flush_door(), id="G", x=8.0)
    return dataclasses.replace(corridor_world((f, g)), rooms=(ROOM,))


def _labels(world, pose: Pose2D) -> dict[str, DoorLabel]:  # type: ignore[no-untyped-def]
    lab = Labeller(world, compile_scene(world), CAM).frame_labels(pose, "t")
    return {d.id: d for d in lab.doors}


def test_the_plan_holds_the_listed_room_and_a_derived_one() -> None:
    world = _world()
    plan = world.plan_rooms()
    assert [(r.id, [d.id for d in doors]) for r, doors in plan] == [("R", ["F"]), ("G", ["G"])]
    derived = plan[1][0]
    assert derived.x0 == pytest.approx(6.005)  # stops at the listed room's side wall
    assert world.room_at(4.0, 3.0) == ROOM
    assert world.room_at(4.0, 0.9) is None  # the corridor
    assert world.room_at(4.0, 5.01) is None  # beyond the back wall
    assert world.room_at(8.0, 2.0) == derived


def test_a_door_seen_from_inside_its_room_by_hand() -> None:
    """Robot at (4, 3) heading -y; the flush door's opening is x 3.55..4.45 in the room face
    y = 1.1 and the closed leaf at y = 1. Robot frame: x_r = 3 - y, y_r = x - 4. The post
    lines are the jambs' far corners (the leaf's edges, more inward seen from here), so the
    bearings are atan2(-+0.45, 2); the centre is (4, 1.1), 1.9 m away; the door frame's x_D
    runs from post 1 (x = 4.45) to post 0 (x = 3.55), i.e. along -x, and y_D along -y."""
    d = _labels(_world(), INSIDE)["F"]
    assert d.robot_inside is True
    b = np.arctan2(0.45, 2.0)
    assert d.post_bearing == pytest.approx((-b, b), abs=1e-9)
    assert d.distance == pytest.approx(1.9, abs=1e-9)
    assert d.lintel_bearing == pytest.approx(0.0, abs=1e-9)
    assert (d.robot_in_door.x, d.robot_in_door.y) == pytest.approx((0.0, -1.9), abs=1e-9)
    assert d.robot_in_door.theta == pytest.approx(np.pi / 2, abs=1e-9)
    assert d.post_visible == (True, True) and d.lintel_visible and d.pattern == "d"


def test_the_inside_flag_follows_the_doors_room() -> None:
    world = _world()
    corridor = _labels(world, Pose2D(4.0, 0.0, np.pi / 2))
    assert corridor["F"].robot_inside is False and corridor["G"].robot_inside is False
    assert corridor["F"].distance == pytest.approx(1.0, abs=1e-9)  # the corridor's wall plane
    inside = _labels(world, INSIDE)
    assert inside["F"].robot_inside is True
    assert inside["G"].robot_inside is False  # G's room is another room
    assert not any(inside["G"].post_visible)  # behind this room's walls
    other = _labels(world, Pose2D(8.0, 2.5, -np.pi / 2))
    assert other["G"].robot_inside is True and other["F"].robot_inside is False


def test_a_leaf_swung_into_the_room_hides_the_latch_post_seen_from_inside() -> None:
    """The leaf hinged on post x = 3.55, swung 45 deg into the room, runs from (3.55, 1) to
    (4.19, 1.64). From (3, 2.6) heading -y (bearing atan2(dx, -dy)) the latch post x = 4.45 is
    behind it; the hinge post is seen at its room-face corner (3.55, 1.1), the more inward of
    its two corners (atan2(0.55, 1.5) vs atan2(0.55, 1.6), the centre at atan2(1, 1.5))."""
    world = _world(state="ajar", open_angle=45.0, hinge="start")
    d = _labels(world, Pose2D(3.0, 2.6, -np.pi / 2))["F"]
    assert d.robot_inside is True
    assert d.post_bearing[0] == pytest.approx(np.arctan2(0.55, 1.5), abs=1e-9)
    assert d.post_bearing[1] == pytest.approx(np.arctan2(1.45, 1.6), abs=1e-9)
    assert d.post_visible == (True, False)
    closed = _labels(_world(), Pose2D(3.0, 2.6, -np.pi / 2))["F"]
    assert closed.post_visible == (True, True)


def test_the_range_finder_sees_the_rooms_walls_from_inside() -> None:
    world = _world()
    exact = RangeFinderParams(sigma_m=0.0, sigma_rel=0.0, dropout=0.0, range_max=30.0)
    s = scan(compile_scene(world), INSIDE, 0, exact, np.random.default_rng(0))

    def beam(angle: float) -> tuple[float, float]:  # the beam nearest a robot-frame angle
        k = int(np.argmin(np.abs(np.angle(np.exp(1j * (s.angles() - angle))))))
        return float(s.ranges[k]), float(s.angles()[k])

    assert beam(np.pi)[0] == pytest.approx(2.0, abs=1e-4)  # back wall, y = 5
    assert beam(0.0)[0] == pytest.approx(2.0, abs=1e-4)  # the closed leaf, y = 1
    assert beam(np.pi / 2)[0] == pytest.approx(2.0, abs=1e-4)  # side wall x = 6 (left of -y)
    assert beam(-np.pi / 2)[0] == pytest.approx(2.0, abs=1e-4)  # side wall x = 2
    # off the door's axis, the wall to the corridor is seen at its room face, y = 1.1
    got, angle = beam(np.arctan2(1.5, 1.9))
    assert got == pytest.approx(1.9 / np.cos(angle), abs=1e-4)


def test_the_renderer_casts_the_room_from_inside() -> None:
    """Every column of a camera inside the room ends on one of the room's walls at the
    distance of the room's rectangle (x 2..6, room face y = 1.1, back wall y = 5), except
    those through the doorway, which meet the closed leaf at y = 1 first."""
    world = _world()
    r = Renderer(world, SMALL)
    hd, hs, _hu, _hb, hn, ang = r.cast(INSIDE)
    cols = np.arange(len(hn))
    dx, dy = np.cos(ang), np.sin(ang)
    with np.errstate(divide="ignore"):
        tx = np.abs(np.where(dx > 0, 2.0 / dx, -2.0 / dx))
        ty = np.abs(np.where(dy > 0, 2.0 / dy, -1.9 / dy))
    want = np.minimum(tx, ty)
    face_x = 4.0 + 1.9 / np.abs(dy) * dx  # where the ray crosses the room face, y = 1.1
    leaf_x = 4.0 + 2.0 / np.abs(dy) * dx  # and the leaf plane, y = 1
    doorway = (dy < 0) & (np.abs(leaf_x - 4.0) < 0.449) & (np.abs(face_x - 4.0) < 0.449)
    wall = (dy > 0) | (np.abs(face_x - 4.0) > 0.451)
    assert np.allclose(hd[cols, hn - 1][wall], want[wall], atol=1e-9)
    owner = np.array([r.scene.owners[o].id for o in r.scene.owner])
    assert set(owner[hs[cols, hn - 1][wall]]) == {"R"}
    leaf = [owner[hs[c, : hn[c]]].tolist().index("F") for c in np.flatnonzero(doorway)]
    got = [hd[c, k] for c, k in zip(np.flatnonzero(doorway), leaf, strict=True)]
    assert np.allclose(got, 2.0 / np.abs(dy[doorway]), atol=1e-9)


def test_rooms_in_yaml_round_trip_and_bad_rooms_name_the_field() -> None:
    world = _world()
    data = world_to_mapping(world)
    assert world_from_mapping(data) == world
    assert "rooms" not in world_to_mapping(corridor_world())  # old worlds read as they were

    def bad(message: str, **change: object) -> None:
        rooms = [{**world_to_mapping(world)["rooms"][0], **change}]
        with pytest.raises(DoorbenchError, match=message):
            world_from_mapping({**data, "rooms": rooms}, "w.yaml")

    bad(r"w.yaml: rooms\[0\]: room R has no door", x0=5.0, x1=7.5)
    bad(r"rooms\[0\].x0: door F is cut", x0=3.8)
    bad(r"rooms\[0\].depth: expected a number > 1", depth=0.5)
    bad(r"rooms\[0\].furnished: expected true or false", furnished="yes")
    bad(r"rooms\[0\].windows: expected an integer", windows=1.5)
    deep = {**data, "doors": [{**data["doors"][0], "recess": 0.2}, data["doors"][1]]}
    with pytest.raises(DoorbenchError, match=r"rooms\[0\].wall: 0.1 m is not thicker than door F"):
        world_from_mapping(deep)
    tall = {**data, "doors": [{**data["doors"][0], "height": 2.1}, data["doors"][1]]}
    tall["rooms"] = [{**data["rooms"][0], "height": 2.12}]
    with pytest.raises(DoorbenchError, match=r"rooms\[0\].height: the ceiling \(2.12 m\) is not"):
        world_from_mapping(tall)


def _two_door_office() -> World:
    """One 8 m office behind the right wall with two open doors, at x = 3 and x = 7."""
    a = Door(id="A", side="right", x=3.0, state="open")
    b = Door(id="B", side="right", x=7.0, state="open", hinge="end")
    room = Room(id="O", side="right", x0=1.0, x1=9.0, depth=4.0)
    return dataclasses.replace(corridor_world((a, b)), name="two-doors", rooms=(room,))


@pytest.mark.parametrize("world", [default_world(), _two_door_office()], ids=["office", "two"])
def test_room_scenarios_stay_clear_and_inside_views_are_inside(world: World) -> None:
    """Inside runs stay in their room, cross runs start and end in the corridor and enter a
    room (through one door and out through the other where a room has two), and no pose is
    within 0.2 m of a face at the camera's height (furniture, walls, leaves, jambs)."""
    scene = compile_scene(world)
    runs = scenario_runs(world, ["inside", "cross"], 200, 3)
    assert {r.sequence.split("-")[0] for r in runs} == {"inside", "cross"}
    if world.name == "two-doors":
        (cross,) = [r for r in runs if r.sequence.startswith("cross")]
        assert cross.sequence == "cross-A-B"
        first, last = cross.poses[0], cross.poses[-1]
        assert (first.x, first.y, last.x, last.y) == pytest.approx((3.0, 0.0, 7.0, 0.0))
    z = CAM.mount_height_m
    at = (scene.z0 <= z) & (scene.z1 >= z)
    a, e = scene.p0[at], scene.p1[at] - scene.p0[at]
    for run in runs:
        inside = [scene.room_at(p.x, p.y) >= 0 for p in run.poses]
        if run.sequence.startswith("inside"):
            assert all(inside)
        else:  # from the corridor into the room and back out
            assert not inside[0] and not inside[-1] and any(inside)
        for p in run.poses:
            q = np.array([p.x, p.y])
            u = np.clip(np.sum((q - a) * e, 1) / np.maximum(np.sum(e * e, 1), 1e-12), 0, 1)
            gap = np.hypot(*(a + u[:, None] * e - q).T)
            assert gap.min() > 0.2, (run.sequence, p, gap.min())


def test_one_and_two_workers_write_identical_room_recordings(tmp_path: Path) -> None:
    kw = dict(scenarios=("inside", "cross"), frames=12, seed=5, camera=SMALL, progress=False)
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    simulate(a, workers=1, **kw)  # type: ignore[arg-type]
    simulate(b, workers=2, **kw)  # type: ignore[arg-type]
    assert a.read_bytes() == b.read_bytes()
    frames = list(open_recording(a).frames())
    views = [d for f in frames if f.labels for d in f.labels.doors]
    assert any(d.robot_inside for d in views) and any(d.robot_inside is False for d in views)
    stats = label_stats(open_recording(a))  # what ``doorbench inspect`` counts
    inside = sum(bool(d.robot_inside) for d in views)
    assert (stats.sides["inside"], stats.sides["outside"]) == (inside, len(views) - inside)
    rooms = compile_scene(default_world())
    in_room = sum(rooms.room_at(f.ground_truth.x, f.ground_truth.y) >= 0 for f in frames)  # type: ignore[union-attr]
    assert stats.frames_inside == in_room > 0


def test_a_recording_written_before_the_inside_flag_reads_it_as_unknown(tmp_path: Path) -> None:
    """Labels written by the DoorLabel definition without robot_side (what recordings before
    it hold) decode by the definition the file carries; the flag is then unknown."""
    old = m.recorded_typestore(
        m.schema_text("doorbench_msgs/msg/DoorLabels").replace("string robot_side\n", ""),
        "doorbench_msgs/msg/DoorLabels",
    )
    door = DoorLabel("D", (0.1, 0.5), distance=2.0, robot_inside=True)
    new = m.labels_msg(5, FrameLabels(doors=(door,), sequence="s"))
    old_door = old.types["doorbench_msgs/msg/DoorLabel"]
    fields = [f for f in old_door.__dataclass_fields__ if f != "__msgtype__"]
    msg = old.types["doorbench_msgs/msg/DoorLabels"](
        header=new.header,
        sequence="s",
        pass_index=0,
        doors=[old_door(**{f: getattr(d, f) for f in fields}) for d in new.doors],
        distractors=[],
    )
    out = tmp_path / "old.mcap"
    typename = "doorbench_msgs/msg/DoorLabels"
    with RecordingWriter(out, SMALL, {"simulator": "test"}) as w:
        w.write_image(5, np.zeros((128, 128, 3), np.uint8))
        w._schemas[typename] = w._writer.register_schema(  # type: ignore[union-attr]
            name=typename, encoding="ros2msg", data=old.generate_msgdef(typename)[0].encode()
        )
        w._writer.add_message(  # type: ignore[union-attr]
            channel_id=w._channel(w.topics.labels, typename),
            log_time=5,
            publish_time=5,
            data=bytes(old.serialize_cdr(msg, typename)),
        )
    (frame,) = open_recording(out).frames()
    assert frame.labels is not None
    (got,) = frame.labels.doors
    assert got.robot_inside is None and got.distance == 2.0 and got.post_bearing == (0.1, 0.5)


def test_each_zone_has_its_own_ceiling() -> None:
    """ROOM lowered to 2.4 m under the corridor's 2.7 m: a ray rising from inside the room
    meets the room's ceiling; one from the corridor through the doorway, that would reach
    2.7 m only past the room's back wall, meets the room's ceiling too; one from the room that
    is over the corridor when it reaches 2.4 m meets the corridor's ceiling."""
    world = dataclasses.replace(_world(), rooms=(dataclasses.replace(ROOM, height=2.4),))
    r = Renderer(world, SMALL)
    rooms, look, h = r.scene.rooms, r._look, SMALL.mount_height_m
    k = r.scene.room_at(4.0, 3.0)
    te = 0.3
    hc, dc, qx, qy, corridor, room = ceiling_hit(4.0, 3.0, h, te, 0.0, 1.0, look, rooms, k, k + 1)
    assert (hc, room, corridor) == (2.4, k, False)
    assert (dc, qx, qy) == pytest.approx(((2.4 - h) / te, 4.0, 3.0 + (2.4 - h) / te))
    te = (2.7 - h) / 6.0  # at 2.7 m 6 m away: y = 6 > the back wall's 5
    hc, dc, _qx, qy, corridor, room = ceiling_hit(4.0, 0.0, h, te, 0.0, 1.0, look, rooms, -1, k + 1)
    assert (hc, room, qy) == pytest.approx((2.4, k, (2.4 - h) / te))
    te = (2.4 - h) / 2.5  # from y = 3 down to y = 0.5 (the corridor) before 2.4 m
    hc, dc, _qx, qy, corridor, room = ceiling_hit(4.0, 3.0, h, te, 0.0, -1.0, look, rooms, k, 0)
    assert (hc, room, corridor) == (2.7, -1, True)
    assert qy == pytest.approx(3.0 - (2.7 - h) / te)


@pytest.mark.parametrize("frames", [1, 4, 5, 12])
def test_a_few_frames_are_a_few_frames_whatever_the_scenarios(frames: int) -> None:
    """``--frames N`` is N in all: fewer frames than scenarios must not fall back to each
    scenario's own default length (4 frames over five scenarios once gave 2241)."""
    from doorbench.sim.scenarios import SCENARIOS

    runs = scenario_runs(default_world(), list(SCENARIOS), frames, 0)
    n = sum(len(r.poses) for r in runs)
    # each run has a shortest length (an approach 6 poses, a crossing 15): a few dozen at most
    assert 1 <= n <= 40
