"""Seeded episodes: a corridor with the door to pass, where the robot starts, and who stands
in front of the door for part of the approach.

Posada §4: "traversal scenarios with different doors, illumination and directions of
approach have been repeated successfully and consistently about hundred times"; in Fig. 5 B
a person stands in front of a door during the approach. Each episode is drawn from
``(seed, index)`` alone, so any episode can be run again on its own, by any worker.

The world is a short corridor of the simulator's office floors (:mod:`doorbench.sim.world`)
with the target door, its furnished room behind (:mod:`doorbench.sim.scene`: walls, leaves,
furniture kept out of the door's swing and the way in), sometimes a second door further
along the same wall (a door to confuse it with), a cabinet or a shelf opposite, a poster
beside the door. The robot drives towards +x along the corridor; the door is on its left
or its right.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from doorbench.records import Pose2D
from doorbench.sim.world import (
    EDGES,
    HINGES,
    KNOBS,
    Corridor,
    Distractor,
    Door,
    Lighting,
    Surfaces,
    World,
    world_from_mapping,
    world_to_mapping,
)
from doorbench.traverse.params import EpisodeParams

START_X = 0.8  # m from the corridor's start wall to the robot's start
TARGET = "T"  # id of the door to pass
PERSON = "P"  # id of the person in front of it


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode: the world, the door to pass, the start pose and the person's timing."""

    index: int
    seed: int
    world: World  # with the person, if there is one
    door_id: str
    start: Pose2D
    person_leaves_x: float | None  # the person is gone once the robot is past this x (m)
    # 'approach' (Fig. 5 B: along the corridor) or 'check' (Fig. 5 C: already facing the
    # door, which is checked and then traversed)
    start_phase: str = "approach"

    @property
    def door(self) -> Door:
        return self.world.door(self.door_id)

    @property
    def expected(self) -> str:
        """What a correct run does: 'pass' an open door, 'refuse' a closed or ajar one (an
        ajar leaf leaves a gap narrower than the robot, see :func:`gap`)."""
        return "pass" if self.door.state == "open" else "refuse"

    def world_at(self, x: float) -> World:
        """The world with the robot at ``x``: the person has left once it is past their mark."""
        if self.person_leaves_x is None or x < self.person_leaves_x:
            return self.world
        return dataclasses.replace(
            self.world, distractors=tuple(d for d in self.world.distractors if d.id != PERSON)
        )


def gap(door: Door) -> float:
    """The clear width (m) a leaf at ``door.angle`` leaves in the opening (single leaf; each
    leaf of a double door takes its share): the opening less the leaf's projection."""
    leaf = door.width / door.leaves
    return door.width - door.leaves * leaf * math.cos(math.radians(door.angle))


def _hex(rgb: np.ndarray) -> str:
    return "#{:02x}{:02x}{:02x}".format(*(int(v) for v in rgb))


def draw_episode(seed: int, index: int, params: EpisodeParams | None = None) -> EpisodeSpec:
    """Episode ``index`` of the series ``seed``."""
    rng = np.random.default_rng([seed, index])
    p = params or EpisodeParams()
    width = float(rng.uniform(1.8, 2.4))
    half = width / 2
    distance = float(rng.uniform(*p.start_distance))
    double = bool(rng.random() < p.double_share)
    door_w = float(rng.uniform(*(p.double_width if double else p.single_width)))
    u = rng.random()
    state = (
        "closed" if u < p.closed_share else "ajar" if u < p.closed_share + p.ajar_share else "open"
    )
    side = "left" if rng.random() < 0.5 else "right"
    door_x = START_X + distance
    length = door_x + 5.5
    wall = int(rng.integers(195, 235))
    wall_hex = f"#{wall:02x}{wall - 4:02x}{wall - 14:02x}"
    low = bool(rng.random() < p.low_contrast_share)
    case = wall - int(rng.integers(5, 15)) if low else int(rng.integers(60, 150))
    flush = bool(rng.random() < 0.3)
    edges = (
        ("single", "single")
        if flush
        else tuple(str(rng.choice(EDGES, p=[0.8, 0.2])) for _ in range(2))
    )
    target = Door(
        id=TARGET,
        side=side,
        x=round(door_x, 3),
        width=round(door_w, 3),
        case_width=float(rng.uniform(0.04, 0.07)),
        post_edges=(edges[0], edges[1]),
        lintel_edges="double" if "double" in edges else "single",
        recess=0.0 if flush else float(rng.choice([0.08, 0.12, 0.18])),
        state=state,
        hinge=str(rng.choice(HINGES)),
        leaves=2 if double else 1,
        knob=str(rng.choice(KNOBS, p=[0.6, 0.3, 0.1])),
        leaf_colour=_hex(rng.integers(70, 200, 3)),
        case_colour=f"#{case:02x}{case:02x}{max(case - 6, 0):02x}",
    )
    doors = [target]
    if rng.random() < p.second_door_share:
        w2 = float(rng.choice([0.79, 0.89]))
        x2 = door_x + door_w / 2 + w2 / 2 + float(rng.uniform(1.6, 2.6))
        if x2 + w2 / 2 < length - 0.6:
            doors.append(
                Door(
                    id="D2",
                    side=side,
                    x=round(x2, 3),
                    width=w2,
                    state=str(rng.choice(["closed", "open"])),
                    case_colour=target.case_colour,
                    leaf_colour=_hex(rng.integers(70, 200, 3)),
                )
            )
    other = "right" if side == "left" else "left"
    items = [
        Distractor(
            id="X1",
            cls=str(rng.choice(["cabinet", "shelf"])),
            side=other,
            x=round(float(rng.uniform(START_X + 0.8, length - 1.2)), 3),
            width=float(rng.uniform(0.8, 1.1)),
            depth=0.35,
            height=float(rng.uniform(1.4, 2.0)),
            colour=_hex(rng.integers(60, 200, 3)),
        ),
        Distractor(
            id="X2",
            cls="poster",
            side=side,
            x=round(max(0.4, door_x - door_w / 2 - 0.6 - float(rng.uniform(0.0, 0.4))), 3),
            width=0.5,
            height=0.7,
            z0=1.05,
            colour="#f2efe4",
        ),
    ]
    leaves_x = None
    if rng.random() < p.person_share:
        sign = 1.0 if side == "left" else -1.0
        items.append(
            Distractor(
                id=PERSON,
                cls="person",
                x=round(door_x + float(rng.uniform(-0.15, 0.15)), 3),
                y=round(sign * (half - 0.3), 3),
                height=float(rng.uniform(1.65, 1.85)),
                width=0.42,
                colour=_hex(rng.integers(40, 160, 3)),
                facing=float(rng.uniform(-180, 180)),
            )
        )
        # gone (walked into the room) after part of the approach, before the robot turns
        leaves_x = START_X + distance * float(rng.uniform(0.4, 0.7))
    world = World(
        name=f"traverse-{seed}-{index}",
        corridor=Corridor(length=round(length, 2), width=round(width, 2)),
        surfaces=Surfaces(wall=wall_hex),
        lighting=Lighting(
            ambient=float(rng.uniform(0.3, 0.55)),
            lamp_spacing=float(rng.uniform(2.5, 4.0)),
            gradient=float(rng.uniform(0.0, 0.4)),
            room=float(rng.uniform(0.6, 1.2)),
        ),
        doors=tuple(doors),
        distractors=tuple(items),
    )
    world = world_from_mapping(world_to_mapping(world), world.name)  # the simulator's checks
    start = Pose2D(
        START_X,
        float(rng.uniform(-p.lateral_offset, p.lateral_offset)),
        math.radians(float(rng.uniform(-p.heading_deg, p.heading_deg))),
    )
    return EpisodeSpec(index, seed, world, TARGET, start, leaves_x)
