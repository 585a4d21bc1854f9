"""Kinds of building the simulator draws worlds of (issue #15): each domain is a generator of
seeded random worlds, with a packaged example (``sim/worlds/<domain>.yaml``).

- ``office``: corridors of offices, many with glass fronts (glazing with mullions beside the
  door, the room seen through it), cabinets, pillars, posters, signs, people.
- ``home``: a narrow hallway with rooms off it, low ceilings (2.25-2.6 m, so the wall-ceiling
  edge falls where lintels fall), interior doors with wooden leaves, a runner rug, furniture
  against the walls, windows close to doors, pictures.
- ``lab``: a wide corridor (a laboratory or hospital), wide double doors, handrails along
  both walls between the doors, a sign beside every door, trolleys and machines, people.

What real buildings showed the detector (issue #15: wall-ceiling edges in the lintel band,
room corners, mullions, furniture, windows near doors, wood grain) is here so that a
threshold tuned on the default office can be checked on other buildings. None of these
numbers come from the papers: they are typical of such buildings.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from typing import Any

import numpy as np
import yaml

from doorbench.errors import DoorbenchError
from doorbench.sim.textures import PICTURES
from doorbench.sim.world import (
    EDGES,
    HINGES,
    SIDES,
    STANDARD_WIDTHS,
    Corridor,
    Distractor,
    Door,
    Lighting,
    Surfaces,
    World,
    validate_world,
    world_from_mapping,
)


def _hex(rgb: np.ndarray) -> str:
    r, g, b = (int(np.clip(v, 0, 255)) for v in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


class _Plan:
    """Spans taken along each side wall, so that doors and what stands by the walls do not
    overlap; and the ids handed out."""

    def __init__(self, rng: np.random.Generator, length: float):
        self.rng, self.length = rng, length
        self.taken: dict[str, list[tuple[float, float]]] = {s: [] for s in SIDES}
        self.doors: list[Door] = []
        self.items: list[Distractor] = []

    def free(self, side: str, lo: float, hi: float, gap: float) -> bool:
        return (
            lo >= 0.3
            and hi <= self.length - 0.3
            and all(hi + gap <= a or lo - gap >= b for a, b in self.taken[side])
        )

    def place(self, side: str, half: float, gap: float = 0.3) -> float | None:
        """The centre of a free stretch ``2 half`` long on ``side`` (None if none is found)."""
        for _ in range(60):
            x = float(self.rng.uniform(0.6 + half, self.length - 0.6 - half))
            if self.free(side, x - half, x + half, gap):
                self.taken[side].append((x - half, x + half))
                return x
        return None

    def door(self, side: str, width: float, **kw: Any) -> Door | None:
        """A door of ``width`` (its cases and glazing kept clear of everything else)."""
        kw = {k: round(v, 3) if isinstance(v, float) else v for k, v in kw.items()}
        glazing = float(kw.pop("glazing", 0.0))
        leaves, case = int(kw.get("leaves", 1)), float(kw.get("case_width", 0.05))
        hinge = str(kw.pop("hinge", self.rng.choice(HINGES)))
        probe = Door(id="?", width=width, case_width=case, glazing=glazing, leaves=leaves,
                     hinge=hinge)  # fmt: skip
        g0, g1 = probe.glazed()
        half = width / 2 + case + max(g0, g1)
        x = self.place(side, half, 0.35)
        if x is None:
            return None
        door = Door(id=f"D{len(self.doors) + 1}", side=side, x=round(x, 3), width=round(width, 3),
                    glazing=glazing, hinge=hinge, **kw)  # fmt: skip
        self.doors.append(door)
        return door

    def item(self, cls: str, **kw: Any) -> Distractor:
        d = Distractor(id=f"X{len(self.items) + 1}", cls=cls, **kw)
        self.items.append(d)
        return d

    def on_wall(self, cls: str, width: float, gap: float = 0.3, **kw: Any) -> None:
        side = SIDES[int(self.rng.integers(0, 2))]
        x = self.place(side, width / 2, gap)
        if x is not None:
            self.item(cls, side=side, x=round(x, 3), width=round(width, 3), **kw)

    def beside_door(self, door: Door, cls: str, width: float, gap: float, **kw: Any) -> bool:
        """A wall-mounted ``cls`` ``gap`` m beyond one of ``door``'s cases (a window close to
        a door, a sign beside it)."""
        lo, hi = door.span()
        for end in self.rng.permutation(2):
            x = lo - gap - width / 2 if end == 0 else hi + gap + width / 2
            if self.free(door.side, x - width / 2, x + width / 2, 0.05):
                self.taken[door.side].append((x - width / 2, x + width / 2))
                self.item(cls, side=door.side, x=round(x, 3), width=width, **kw)
                return True
        return False

    def person(self, width: float) -> None:
        """A person standing off the midline (the robot's path), towards one wall."""
        rng = self.rng
        side = 1.0 if rng.random() < 0.5 else -1.0
        self.item(
            "person",
            x=round(float(rng.uniform(1.0, self.length - 1.0)), 3),
            y=round(side * float(rng.uniform(0.5, 1.0)) * (width / 2 - 0.3), 3),
            height=round(float(rng.uniform(1.55, 1.9)), 3),
            facing=round(float(rng.uniform(-180, 180)), 1),
            colour=_hex(rng.integers(40, 200, 3)),
        )

    def world(self, name: str, corridor: Corridor, surfaces: Surfaces, lighting: Lighting,
              ) -> World:  # fmt: skip
        doors = tuple(sorted(self.doors, key=lambda d: (d.side, d.x)))
        opened = tuple(d.id for d in doors if d.state == "closed" and self.rng.random() < 0.5)
        w = World(name, corridor, surfaces, lighting, doors, tuple(self.items), opened)
        validate_world(w)
        return w


def _end_window(plan: _Plan, width: float) -> None:
    """Most corridors end in a window (the daylight the corridor gets)."""
    if plan.rng.random() < 0.6:
        side = str(plan.rng.choice(["start", "end"]))
        plan.item("window", side=side, x=0.0, width=round(min(1.6, width - 0.4), 2),
                  height=1.4, z0=0.9, depth=0.0, colour="#e8e8e4")  # fmt: skip


def _photo(rng: np.random.Generator) -> str:
    """A photograph for a picture or a poster (:data:`doorbench.sim.textures.PICTURES`)."""
    return str(rng.choice(PICTURES[:7]))


def _state(rng: np.random.Generator, p_open: float = 0.35) -> dict[str, Any]:
    u = rng.random()
    if u < p_open:
        return {"state": "open", "open_angle": round(float(rng.uniform(70, 110)), 1)}
    if u < p_open + 0.15:
        return {"state": "ajar", "open_angle": round(float(rng.uniform(15, 45)), 1)}
    return {"state": "closed"}


def office(seed: int) -> World:
    """Corridors of offices, many with glass fronts (glazing and mullions beside the door)."""
    rng = np.random.default_rng([seed, 101])
    length, width = float(rng.uniform(18, 30)), float(rng.uniform(1.8, 2.4))
    plan = _Plan(rng, length)
    for _ in range(int(rng.integers(6, 11))):
        glazed = rng.random() < 0.5
        double = not glazed and rng.random() < 0.15
        w = float(rng.uniform(1.4, 1.8)) if double else float(rng.choice(STANDARD_WIDTHS))
        metal = _hex(np.full(3, rng.integers(60, 120)))
        edges = [str(rng.choice(EDGES, p=[0.7, 0.3])) for _ in range(2)]
        plan.door(
            SIDES[int(rng.integers(0, 2))], w,
            glazing=float(rng.uniform(0.8, 2.0)) if glazed else 0.0,
            leaves=2 if double else 1,
            post_edges=("double", "double") if glazed else tuple(edges),
            lintel_edges="double" if glazed or "double" in edges else "single",
            recess=0.05 if glazed else float(rng.choice([0.0, 0.1, 0.15])),
            case_colour=metal if glazed else _hex(rng.integers(60, 160, 3)),
            leaf_colour=_hex(rng.integers(90, 210, 3)),
            knob=str(rng.choice(["lever", "round"])),
            **_state(rng),
        )  # fmt: skip
    for door in plan.doors:
        if rng.random() < 0.4:
            plan.beside_door(door, "sign", 0.2, 0.15, height=0.2, z0=1.45, depth=0.0,
                             colour="#e8e8e0", photo="text")  # fmt: skip
    for cls, dims in (("pillar", (0.45, 0.3, 2.7)), ("cabinet", (0.9, 0.45, 1.9)),
                      ("poster", (0.6, 0.0, 0.85)), ("picture", (0.6, 0.0, 0.45))):  # fmt: skip
        if rng.random() < 0.75:
            photo = {"poster": _photo(rng), "picture": _photo(rng)}.get(cls, "")
            plan.on_wall(cls, dims[0], depth=dims[1], height=dims[2],
                         z0={"poster": 0.95, "picture": 1.35}.get(cls, 0.0),
                         colour=_hex(rng.integers(60, 220, 3)), photo=photo)  # fmt: skip
    _end_window(plan, width)
    for _ in range(int(rng.integers(1, 4))):
        plan.person(width)
    grey = int(rng.integers(200, 235))
    return plan.world(
        f"office-{seed}",
        Corridor(round(length, 2), round(width, 2), round(float(rng.uniform(2.6, 3.0)), 2)),
        Surfaces(wall=_hex(np.array([grey, grey - 4, grey - 12])), floor_gloss=0.3,
                 floor_pattern=str(rng.choice(["tiles", "terrazzo"])),
                 wall_pattern="brick" if rng.random() < 0.3 else "plaster", grain=0.6),
        Lighting(ambient=round(float(rng.uniform(0.36, 0.48)), 3),
                 daylight=round(float(rng.uniform(0.0, 1.0)), 2)),  # fmt: skip
    )


def home(seed: int) -> World:
    """A hallway with rooms off it: low ceilings, wooden leaves, a runner rug, furniture
    against the walls, windows close to doors."""
    rng = np.random.default_rng([seed, 202])
    length, width = float(rng.uniform(6.5, 12)), float(rng.uniform(1.0, 1.4))
    height = round(float(rng.uniform(2.25, 2.6)), 2)
    plan = _Plan(rng, length)
    wood = [np.array(c) for c in ((150, 100, 60), (120, 78, 45), (175, 130, 85), (95, 60, 35))]
    for _ in range(int(rng.integers(3, 6))):
        painted = rng.random() < 0.3
        leaf = np.full(3, 235) if painted else wood[int(rng.integers(0, 4))] * rng.uniform(0.9, 1.1)
        plan.door(
            SIDES[int(rng.integers(0, 2))], float(rng.uniform(0.7, 0.84)),
            post_edges=("double", "double"), lintel_edges="double",
            case_width=float(rng.uniform(0.06, 0.09)),
            recess=float(rng.choice([0.0, 0.04, 0.08])),
            height=float(rng.uniform(1.98, 2.04)),
            case_colour=_hex(np.full(3, 240) if rng.random() < 0.6 else leaf * 0.9),
            leaf_colour=_hex(leaf), knob=str(rng.choice(["lever", "round"])),
            room_depth=float(rng.uniform(2.5, 4.0)),
            **_state(rng, 0.45),
        )  # fmt: skip
    windows = 0
    for i in rng.permutation(len(plan.doors)):
        if windows < 2 and plan.beside_door(
            plan.doors[int(i)], "window", round(float(rng.uniform(0.6, 1.1)), 2),
            float(rng.uniform(0.15, 0.5)), height=round(float(rng.uniform(1.0, 1.3)), 2),
            z0=0.9, depth=0.0, colour="#f2f2ee",
        ):  # fmt: skip
            windows += 1
    for _ in range(int(rng.integers(1, 4))):
        tall = rng.random() < 0.4
        plan.on_wall(
            "furniture", round(float(rng.uniform(0.8, 1.4)), 2),
            depth=round(float(rng.uniform(0.35, 0.55)), 2),
            height=round(float(rng.uniform(1.8, 2.1) if tall else rng.uniform(0.75, 1.0)), 2),
            colour=_hex(wood[int(rng.integers(0, 4))] * rng.uniform(0.8, 1.1)),
        )  # fmt: skip
    for _ in range(int(rng.integers(1, 4))):
        plan.on_wall("picture", round(float(rng.uniform(0.35, 0.8)), 2), height=0.45,
                     z0=round(float(rng.uniform(1.3, 1.5)), 2), depth=0.0,
                     colour=_hex(rng.integers(30, 200, 3)), photo=_photo(rng))  # fmt: skip
    rug = float(rng.uniform(2.0, min(4.0, length - 1.5)))
    plan.item("rug", x=round(float(rng.uniform(0.8 + rug / 2, length - 0.8 - rug / 2)), 3),
              y=0.0, width=round(rug, 2), depth=round(min(0.8, width - 0.3), 2), height=0.012,
              colour=_hex(rng.integers(60, 170, 3)))  # fmt: skip
    if width >= 1.2 and rng.random() < 0.5:
        plan.person(width)
    return plan.world(
        f"home-{seed}",
        Corridor(round(length, 2), round(width, 2), height),
        Surfaces(wall=_hex(np.array([238, 230, 214]) * rng.uniform(0.9, 1.0)),
                 floor=_hex(wood[int(rng.integers(0, 4))]), floor_gloss=0.1,
                 ceiling="#f0eeea", ceiling_tile=5.0, room_floor="#8a6040",
                 floor_pattern=str(rng.choice(["boards", "boards-across"])),
                 board_width=round(float(rng.uniform(0.1, 0.2)), 3), grain=1.0),
        Lighting(ambient=round(float(rng.uniform(0.3, 0.42)), 3), lamp_spacing=2.6,
                 gradient=0.1, daylight=round(float(rng.uniform(0.5, 1.5)), 2)),
    )  # fmt: skip


def lab(seed: int) -> World:
    """A laboratory or hospital corridor: wide double doors, handrails, signs, trolleys."""
    rng = np.random.default_rng([seed, 303])
    length, width = float(rng.uniform(20, 32)), float(rng.uniform(2.4, 3.2))
    plan = _Plan(rng, length)
    for _ in range(int(rng.integers(5, 9))):
        double = rng.random() < 0.6
        w = float(rng.uniform(1.6, 2.2)) if double else float(rng.uniform(0.89, 1.05))
        plan.door(
            SIDES[int(rng.integers(0, 2))], w, leaves=2 if double else 1,
            post_edges=("double", "double"), lintel_edges="double",
            case_width=float(rng.uniform(0.05, 0.08)), recess=float(rng.choice([0.0, 0.1])),
            height=float(rng.uniform(2.05, 2.2)),
            case_colour=_hex(np.full(3, rng.integers(90, 170))),
            leaf_colour=_hex(rng.integers(120, 230, 3)), knob="lever",
            **_state(rng, 0.3),
        )  # fmt: skip
    for door in plan.doors:
        plan.beside_door(door, "sign", 0.3, 0.12, height=0.2, z0=1.5, depth=0.0,
                         colour=_hex(rng.integers(30, 230, 3)), photo="page")  # fmt: skip
    # handrails along each wall between the doors (and what else is on the wall)
    for side in SIDES:
        taken = sorted(plan.taken[side])
        ends = [0.4, *(v for span in taken for v in span), length - 0.4]
        for a, b in zip(ends[::2], ends[1::2], strict=False):
            if b - a > 1.2:
                x, w = (a + b) / 2, b - a - 0.3
                plan.item("handrail", side=side, x=round(x, 3), width=round(w, 3), depth=0.08,
                          height=0.05, z0=0.9, colour="#b8bcc0")  # fmt: skip
    for _ in range(int(rng.integers(2, 5))):
        sign = 1.0 if rng.random() < 0.5 else -1.0
        w, d = float(rng.uniform(0.5, 0.9)), float(rng.uniform(0.4, 0.6))
        plan.item("equipment", x=round(float(rng.uniform(1.0, length - 1.0)), 3),
                  y=round(sign * (width / 2 - 0.18 - d / 2), 3), width=round(w, 2),
                  depth=round(d, 2), height=round(float(rng.uniform(0.9, 1.6)), 2),
                  colour=_hex(rng.integers(120, 230, 3)))  # fmt: skip
    if rng.random() < 0.7:
        plan.on_wall("cabinet", 0.9, depth=0.35, height=1.9, colour="#9aa0a6")
    _end_window(plan, width)
    for _ in range(int(rng.integers(1, 4))):
        plan.person(width)
    return plan.world(
        f"lab-{seed}",
        Corridor(round(length, 2), round(width, 2), round(float(rng.uniform(2.8, 3.2)), 2)),
        Surfaces(wall=_hex(np.array([236, 238, 236]) * rng.uniform(0.9, 1.0)),
                 floor="#9fa5a0", floor_gloss=0.45, floor_tile=0.5,
                 floor_pattern=str(rng.choice(["tiles", "terrazzo"]))),
        Lighting(ambient=round(float(rng.uniform(0.45, 0.55)), 3), lamp_spacing=2.8,
                 daylight=round(float(rng.uniform(0.0, 0.8)), 2)),
    )  # fmt: skip


GENERATORS: dict[str, Callable[[int], World]] = {"office": office, "home": home, "lab": lab}
DOMAINS = tuple(GENERATORS)


def domain_world(domain: str, seed: int) -> World:
    """A random world of ``domain`` drawn from ``seed`` (the same seed, the same world)."""
    if domain not in GENERATORS:
        raise DoorbenchError(f"domain {domain!r}: expected one of {', '.join(DOMAINS)}")
    return GENERATORS[domain](seed)


def example_world(domain: str) -> World:
    """The packaged example world of ``domain`` (``sim/worlds/<domain>-example.yaml``)."""
    if domain not in GENERATORS:
        raise DoorbenchError(f"domain {domain!r}: expected one of {', '.join(DOMAINS)}")
    name = f"worlds/{domain}-example.yaml"
    text = resources.files("doorbench.sim").joinpath(name).read_text()
    return world_from_mapping(yaml.safe_load(text), name)
