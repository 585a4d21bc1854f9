"""Where the robot goes: the scenarios as planned frames (pose, time stamp, world variant).

1. ``corridor``: a run along the corridor midline (Lee §1: the GVG of a hallway is its set of
   midpoints), doors on both sides at every distance, remote and occluded ones included.
2. ``approach``: Posada §3.2 per door: drive along the corridor from where the door is first
   seen (2–3 m), stop level with the door centre, turn 90° towards it, then start the
   traversal (a short creep towards the door, Fig. 5 C).
3. ``two-pass``: Lee §4.3: the same corridor twice in the same world frame, first with every
   door closed, then with the world's ``two_pass_open`` doors opened.
4. ``inside``: views from inside offices (Posada §4's images "contain views taken from the
   corridor but also from the inside of offices"): per room, the robot stands in the aisle
   that runs from the door across the room, turns once on the spot, then drives towards the
   door, looking out at it.
5. ``cross``: per open door, from the corridor's midline into the room through the door,
   across the room along the aisle, a half turn, and back out into the corridor (the paths
   the closed-loop traversal needs).

Odometry is planned here, sequentially per run, so frames can then be rendered in any order
by any number of workers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from doorbench.errors import DoorbenchError
from doorbench.label_rules import wrap
from doorbench.records import Pose2D
from doorbench.sim.odometry import OdometryParams, drift
from doorbench.sim.scene import AISLE, AISLE_END, lane_depth
from doorbench.sim.world import Door, Room, World

SCENARIOS = ("corridor", "approach", "two-pass", "inside", "cross")
VARIANTS = ("world", "closed", "opened")


@dataclass(frozen=True)
class ScenarioParams:
    speed: float = 0.4  # m/s, a Pioneer 3DX cruising (Posada §2)
    turn_rate_deg: float = 30.0  # deg/s on the spot
    frame_period: float = 0.1  # s: shortest time between frames (10 Hz camera)
    margin: float = 0.7  # m kept from the corridor's end walls
    first_seen: float = 3.0  # m: approaches start where doors are first seen (Posada §3.2)
    creep: float = 0.55  # m driven towards the door after the turn (start of the traversal)
    wobble: float = 0.03  # m: lateral deviation from the midline (path following error)
    gap: float = 2.0  # s between runs
    leaf_clear: float = 0.25  # m kept from an open leaf's reach when standing inside a room
    aisle_offset: float = 0.3  # m: how far off the door's axis the robot stands inside
    cross_angle: float = 80.0  # deg: doors open at least this wide are crossed


@dataclass(frozen=True)
class Shot:
    """One planned frame."""

    index: int
    stamp_ns: int
    sequence: str
    pass_index: int
    pose: Pose2D  # ground truth, world frame
    odom: Pose2D  # as the wheels measured it (odometry frame = world frame at the run start)
    variant: str  # which doors' states: the world's, all closed, or closed + two_pass_open


@dataclass(frozen=True)
class Run:
    sequence: str
    pass_index: int
    variant: str
    poses: tuple[Pose2D, ...]


def variant_world(world: World, variant: str) -> World:
    if variant == "world":
        return world
    states = {d.id: "closed" for d in world.doors}
    if variant == "opened":
        states.update({i: "open" for i in world.two_pass_open})
    return world.with_door_states(states)


def _midline(
    world: World, n: int, reverse: bool, rng: np.random.Generator, p: ScenarioParams
) -> list[Pose2D]:
    x0, x1 = p.margin, world.corridor.length - p.margin
    xs = np.linspace(x1, x0, n) if reverse else np.linspace(x0, x1, n)
    phase = rng.uniform(0, 2 * np.pi)
    ys = p.wobble * np.sin(xs / 2.3 + phase)
    dydx = p.wobble / 2.3 * np.cos(xs / 2.3 + phase)
    th = (np.pi if reverse else 0.0) + np.arctan(dydx) * (-1 if reverse else 1)
    return [Pose2D(float(x), float(y), float(t)) for x, y, t in zip(xs, ys, th, strict=True)]


def corridor_runs(
    world: World, n: int, rng: np.random.Generator, p: ScenarioParams, both_ways: bool = False
) -> list[Run]:
    if not both_ways:
        return [Run("corridor", 0, "world", tuple(_midline(world, n, False, rng, p)))]
    return [
        Run("corridor-forward", 0, "world", tuple(_midline(world, n - n // 2, False, rng, p))),
        Run("corridor-back", 0, "world", tuple(_midline(world, n // 2, True, rng, p))),
    ]


def approach_runs(world: World, n: int, rng: np.random.Generator, p: ScenarioParams) -> list[Run]:
    """One approach per door (alternating the direction they are driven from), ~n frames in all."""
    if not world.doors:
        return []
    used = max(1, min(len(world.doors), n // 6))
    doors = [
        world.doors[int(i)] for i in np.unique(np.linspace(0, len(world.doors) - 1, used).round())
    ]
    per = max(6, n // len(doors))
    n_turn = max(2, round(per * 0.25))
    n_creep = max(1, round(per * 0.2))
    n_drive = max(2, per - n_turn - n_creep)
    creep = min(p.creep, world.corridor.width / 2 - 0.3)  # a narrow hallway: short of the wall
    runs = []
    for i, door in enumerate(doors):
        forward = (i % 2 == 0) if door.x > p.first_seen + p.margin else True
        if world.corridor.length - door.x < p.first_seen + p.margin:
            forward = True
        heading = 0.0 if forward else np.pi
        start = door.x - p.first_seen if forward else door.x + p.first_seen
        start = float(np.clip(start, p.margin, world.corridor.length - p.margin))
        xs = np.linspace(start, door.x, n_drive)
        poses = [Pose2D(float(x), 0.0, heading) for x in xs]
        towards = np.pi / 2 if door.side == "left" else -np.pi / 2
        turn = float((towards - heading + np.pi) % (2 * np.pi) - np.pi)
        for k in range(1, n_turn + 1):
            poses.append(Pose2D(float(door.x), 0.0, heading + turn * k / n_turn))
        sign = 1.0 if door.side == "left" else -1.0
        for k in range(1, n_creep + 1):
            poses.append(Pose2D(float(door.x), sign * creep * k / n_creep, towards))
        runs.append(Run(f"approach-{door.id}", 0, "world", tuple(poses)))
    return runs


def two_pass_runs(world: World, n: int, rng: np.random.Generator, p: ScenarioParams) -> list[Run]:
    """Both passes drive the same path (same world frame), so the areas line up (Lee §4.3)."""
    path = tuple(_midline(world, max(2, n // 2), False, rng, p))
    return [Run("two-pass", 0, "closed", path), Run("two-pass", 1, "opened", path)]


def _room_point(world: World, door: Door, s: float, w: float) -> tuple[float, float, float]:
    """(x, y) at ``s`` along the door's wall and ``w`` behind its plane, and the heading that
    looks out of the room through the wall."""
    half = world.corridor.width / 2
    if door.side == "left":
        return s, half + w, -np.pi / 2
    return s, -half - w, np.pi / 2


def _aisle(door: Door, room: Room, p: ScenarioParams) -> tuple[float, float]:
    """Depths (w) from where the robot standing in the door's aisle is clear of the leaves'
    reach, to where the aisle ends."""
    leaf = door.width / door.leaves
    return door.recess + leaf + p.leaf_clear, room.depth - AISLE_END - 0.15


def _spread(items: Sequence[Door], used: int) -> list[Door]:
    """``used`` of the items, evenly spread over the list."""
    return [items[i] for i in _picks(len(items), max(1, used))]


def inside_runs(world: World, n: int, rng: np.random.Generator, p: ScenarioParams) -> list[Run]:
    """Per room (through one of its doors), ~n frames in all: the robot stands in the aisle,
    looking out at the door, turns once on the spot, then drives towards the door (still
    inside), so the door is seen from inside at every bearing and several distances."""
    rooms = [(room, doors[len(doors) // 2]) for room, doors in world.plan_rooms() if doors]
    usable = [(r, d) for r, d in rooms if _aisle(d, r, p)[1] > _aisle(d, r, p)[0] + 0.2]
    chosen = _spread([d for _, d in usable], max(1, n // 30))
    per = max(8, n // max(1, len(chosen)))
    runs = []
    for door in chosen:
        room = world.room_of(door.id)
        near, far = _aisle(door, room, p)
        n_turn = max(4, round(per * 0.55))
        n_drive = max(2, per - n_turn)
        off = float(rng.uniform(-1.0, 1.0)) * min(p.aisle_offset, AISLE - 0.25)
        w0 = float(rng.uniform(near + 0.3 * (far - near), far))
        x, y, out = _room_point(world, door, door.x + off, w0)
        spin = 1.0 if rng.random() < 0.5 else -1.0
        poses = [
            Pose2D(x, y, wrap_angle(out + spin * 2 * np.pi * k / n_turn)) for k in range(n_turn)
        ]
        ws = np.linspace(w0, near, n_drive + 1)[1:]
        offs = np.linspace(off, 0.0, n_drive + 1)[1:]
        for w, o in zip(ws, offs, strict=True):
            x, y, _ = _room_point(world, door, door.x + float(o), float(w))
            poses.append(Pose2D(x, y, out))
        runs.append(Run(f"inside-{room.id}", 0, "world", tuple(poses)))
    return runs


def cross_runs(world: World, n: int, rng: np.random.Generator, p: ScenarioParams) -> list[Run]:
    """Per room with a door open at least ``cross_angle`` (up to ~n frames in all): from the
    corridor's midline level with the door, a quarter turn towards it, through it along its
    axis into the room; with one such door, across the room to the aisle's end, a half turn
    and back out the same way; with two or more, along the room's lane (kept clear, as the
    aisles) to the last of them and out through it; then back to the corridor's heading."""
    half = world.corridor.width / 2
    targets = []
    for room, doors in world.plan_rooms():
        wide = [d for d in doors if d.state != "closed" and d.angle >= p.cross_angle]
        if wide:
            targets.append((room, doors, wide[0], wide[-1]))
    chosen = [targets[int(i)] for i in _picks(len(targets), max(1, n // 30))]
    per = max(12, n // max(1, len(chosen)))
    runs = []
    for room, doors, a, b in chosen:
        start = 0.0 if rng.random() < 0.5 else wrap_angle(np.pi)
        if a is b:
            far = _aisle(a, room, p)[1]
            way = [(a.x, -half), (a.x, far), (a.x, -half)]
        else:
            lane = lane_depth(room, doors)
            way = [(a.x, -half), (a.x, lane), (b.x, lane), (b.x, -half)]
        points = [_room_point(world, a, s_, w)[:2] for s_, w in way]
        name = f"cross-{a.id}" if a is b else f"cross-{a.id}-{b.id}"
        runs.append(Run(name, 0, "world", tuple(_drive(points, start, per))))
    return runs


def _picks(count: int, used: int) -> list[int]:
    """``used`` indices of ``count`` items, evenly spread."""
    if count == 0:
        return []
    return [int(i) for i in np.unique(np.linspace(0, count - 1, min(count, used)).round())]


def _drive(points: list[tuple[float, float]], heading: float, frames: int) -> list[Pose2D]:
    """~``frames`` poses along the polyline ``points``, starting and ending with ``heading``:
    turns on the spot where the path bends (a frame per 30 deg), legs driven in equal steps."""
    turn_step = np.radians(30.0)
    legs = [np.subtract(q, p_) for p_, q in zip(points, points[1:], strict=False)]
    length = sum(float(np.hypot(*leg)) for leg in legs)
    bends = [float(np.arctan2(leg[1], leg[0])) for leg in legs] + [heading]
    n_turn = sum(
        int(np.ceil(abs(wrap_angle(b1 - b0)) / turn_step))
        for b0, b1 in zip([heading, *bends], bends, strict=False)
    )
    step = length / max(1, frames - n_turn)
    poses = [Pose2D(*points[0], heading)]
    x, y, h = points[0][0], points[0][1], heading
    for k, want in enumerate(bends):
        turn = wrap_angle(want - h)
        m = int(np.ceil(abs(turn) / turn_step))
        poses += [Pose2D(x, y, wrap_angle(h + turn * i / m)) for i in range(1, m + 1)]
        h = want
        if k < len(legs):
            m = max(1, round(float(np.hypot(*legs[k])) / step))
            for i in range(1, m + 1):
                q = np.add(points[k], legs[k] * i / m)
                poses.append(Pose2D(float(q[0]), float(q[1]), h))
            x, y = points[k + 1]
    return poses


def wrap_angle(a: float) -> float:
    return float(wrap(a))


def _duration(a: Pose2D, b: Pose2D, p: ScenarioParams) -> float:
    trans = float(np.hypot(b.x - a.x, b.y - a.y))
    rot = abs(float((b.theta - a.theta + np.pi) % (2 * np.pi) - np.pi))
    return max(trans / p.speed, rot / np.radians(p.turn_rate_deg), p.frame_period)


def plan(
    world: World,
    runs: Sequence[Run],
    seed: int,
    odometry: OdometryParams | None = None,
    params: ScenarioParams = ScenarioParams(),
    start_ns: int = 1_000_000_000,
) -> list[Shot]:
    """Time stamps and odometry for the runs, in order; odometry restarts at each run."""
    odometry = OdometryParams() if odometry is None else odometry
    shots: list[Shot] = []
    t = start_ns / 1e9
    for r, run in enumerate(runs):
        odom = drift(run.poses, odometry, np.random.default_rng([seed, 1, r]))
        for k, (pose, od) in enumerate(zip(run.poses, odom, strict=True)):
            if k > 0:
                t += _duration(run.poses[k - 1], pose, params)
            shots.append(
                Shot(
                    len(shots),
                    int(round(t * 1e9)),
                    run.sequence,
                    run.pass_index,
                    pose,
                    od,
                    run.variant,
                )
            )
        t += params.gap
    return shots


def scenario_runs(
    world: World,
    scenarios: Sequence[str],
    frames: int | None,
    seed: int,
    params: ScenarioParams = ScenarioParams(),
) -> list[Run]:
    """Runs of the named scenarios; ``frames`` in all (split evenly), or a step of ~0.1 m."""
    bad = [s for s in scenarios if s not in SCENARIOS]
    if bad:
        raise DoorbenchError(f"scenario {bad[0]!r}: expected one of {', '.join(SCENARIOS)}")
    rng = np.random.default_rng([seed, 0])
    span = world.corridor.length - 2 * params.margin
    runs: list[Run] = []
    if frames and frames < len(scenarios):  # fewer frames than scenarios: one frame each
        scenarios = scenarios[:frames]
    for name in scenarios:
        n = frames // len(scenarios) if frames else None
        if name == "corridor":
            runs += corridor_runs(world, n or int(span / 0.1), rng, params)
        elif name == "approach":
            runs += approach_runs(world, n or 40 * len(world.doors), rng, params)
        elif name == "two-pass":
            runs += two_pass_runs(world, n or 2 * int(span / 0.1), rng, params)
        elif name == "inside":
            runs += inside_runs(world, n or 40 * len(world.plan_rooms()), rng, params)
        else:
            runs += cross_runs(world, n or 40 * len(world.doors), rng, params)
    return runs


def default_runs(world: World, seed: int, params: ScenarioParams = ScenarioParams()) -> list[Run]:
    """The embedded default dataset's runs: the paper's office scenario (~1100 frames of the
    corridor, approach and two-pass scenarios) plus ~400 frames of views from inside offices
    and of paths across them (more than a fifth of all frames inside rooms)."""
    rng = np.random.default_rng([seed, 0])
    return (
        corridor_runs(world, 440, rng, params, both_ways=True)
        + approach_runs(world, 312, rng, params)
        + two_pass_runs(world, 360, rng, params)
        + inside_runs(world, 280, rng, params)
        + cross_runs(world, 120, rng, params)
    )
