"""The simulated world: a floor plan of a corridor and the rooms off it, with their doors,
distractors and lamps.

A world is a straight corridor along +x (from x = 0 to ``length``), ``width`` wide, its left
wall at y = +width/2 and its right wall at y = -width/2. Doors sit in the side walls; each
door joins the corridor to a room behind its wall. Rooms are parts of the plan
(:class:`Room`): a rectangle behind a side wall (``x0..x1`` along it, ``depth`` deep from the
corridor's wall plane), with its own ceiling height, wall thickness, windows and furniture,
joined to the corridor by every door in that stretch of wall. A door no listed room holds gets
a room of its own (:meth:`World.plan_rooms`: up to halfway to its neighbours,
``room_depth`` behind its leaf), as every door had before rooms were listed. The robot may
stand in the corridor or in any room (:meth:`World.room_at`). Distractors are the door-like
objects the papers name (Posada §4: pillars, cabinets, frames, shelves; people in front of
doors).

Worlds are read from YAML (:func:`load_world`), with one clear error per bad field, e.g.
``office.yaml: doors[3].width: expected a number > 0, got -0.8``. :func:`default_world` is the
packaged office floor (``sim/worlds/office.yaml``); :func:`random_world` draws one from a seed.
Colours are ``"#rrggbb"`` (RGB, as people write them); lengths in metres, angles in degrees.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from doorbench.errors import DoorbenchError
from doorbench.params import read_yaml
from doorbench.records import DOOR_STATES, PLACED_CONFUSERS, POSADA_CLASSES
from doorbench.sim.textures import PICTURES

SIDES = ("left", "right")
WALL_SIDES = ("left", "right", "start", "end")
EDGES = ("double", "single")
KNOBS = ("lever", "round", "none")
HINGES = ("start", "end")  # the hinge is on the post nearer the corridor's start or end
WALL_MOUNTED = ("picture", "poster", "window", "sign")  # flat on a wall, no depth
FREE_STANDING = ("person", "equipment", "rug")  # at (x, y) in the corridor, not on a wall
PLACED_CLASSES = POSADA_CLASSES + PLACED_CONFUSERS  # what a world may place
# Lee §2/§4.3: standard doors 790 and 890 mm; assist doors narrower; double doors ~1.6 m.
STANDARD_WIDTHS = (0.79, 0.89)
FLOOR_PATTERNS = ("tiles", "boards", "boards-across", "terrazzo")
WALL_PATTERNS = ("plaster", "brick")
ROOM_HALF_WIDTH = 2.2  # m: a door's own room's largest extent either side of its centre


def _num(lo: float | None = None, hi: float | None = None, gt: float | None = None) -> Any:
    return {"lo": lo, "hi": hi, "gt": gt}


@dataclass(frozen=True)
class Corridor:
    length: float = field(default=28.0, metadata=_num(gt=2.0))
    width: float = field(default=2.0, metadata=_num(gt=0.8))  # Lee's hallway, GVG on the midline
    height: float = field(default=2.7, metadata=_num(gt=2.2))


@dataclass(frozen=True)
class Surfaces:
    wall: str = "#d9d4c8"  # plaster
    floor: str = "#8a8780"  # linoleum
    ceiling: str = "#e6e6e2"  # acoustic tiles
    room_wall: str = "#b5ab98"
    room_floor: str = "#6b5d4f"
    floor_tile: float = field(default=0.6, metadata=_num(gt=0.05))
    ceiling_tile: float = field(default=0.6, metadata=_num(gt=0.05))
    wall_texture: float = field(default=0.07, metadata=_num(lo=0.0, hi=0.5))  # noise amplitude
    floor_gloss: float = field(default=0.25, metadata=_num(lo=0.0, hi=1.0))  # lamp reflections
    # the corridor's surfaces (doorbench.sim.textures): floor tiles, floorboards along or
    # across the corridor (planks of board_width) or terrazzo (the gravel photograph);
    # plaster walls or painted brick (the brick photograph); real wood grain on wooden faces
    # (leaves, furniture) from 0 (the plain streaks) to 1
    floor_pattern: str = field(default="tiles", metadata={"choices": FLOOR_PATTERNS})
    board_width: float = field(default=0.14, metadata=_num(gt=0.03))
    wall_pattern: str = field(default="plaster", metadata={"choices": WALL_PATTERNS})
    grain: float = field(default=0.0, metadata=_num(lo=0.0, hi=1.0))


@dataclass(frozen=True)
class Lamp:
    x: float = field(default=0.0, metadata=_num())
    y: float = field(default=0.0, metadata=_num())
    length: float = field(default=1.2, metadata=_num(gt=0.0))
    width: float = field(default=0.3, metadata=_num(gt=0.0))
    intensity: float = field(default=1.0, metadata=_num(lo=0.0))


@dataclass(frozen=True)
class Lighting:
    ambient: float = field(default=0.42, metadata=_num(lo=0.0, hi=2.0))
    lamp_spacing: float = field(default=3.2, metadata=_num(gt=0.5))  # used when no lamps listed
    falloff: float = field(default=2.2, metadata=_num(gt=0.1))  # m, half-brightness distance
    gradient: float = field(default=0.25, metadata=_num(lo=0.0, hi=1.0))  # dimmer towards end
    room: float = field(default=0.9, metadata=_num(lo=0.0, hi=2.0))  # scale of rooms' own light
    # sun through the corridor's windows: a bright patch on the floor and walls before each,
    # over-exposed glass (0: overcast, the windows only glow)
    daylight: float = field(default=0.0, metadata=_num(lo=0.0, hi=3.0))
    lamps: tuple[Lamp, ...] = ()


@dataclass(frozen=True)
class Door:
    """A door in a side wall; posts are ordered by x (the one nearer the corridor start first)."""

    id: str
    side: str = field(default="left", metadata={"choices": SIDES})
    x: float = field(default=0.0, metadata=_num())  # centre of the opening along the corridor
    width: float = field(default=0.89, metadata=_num(gt=0.3, hi=3.0))  # clear opening, Lee §2
    height: float = field(default=2.05, metadata=_num(gt=1.5))  # lintel (top of the opening)
    case_width: float = field(default=0.05, metadata=_num(gt=0.0, hi=0.3))  # Lee: < ~50 mm
    post_edges: tuple[str, str] = ("double", "double")  # architrave on each post or flush
    lintel_edges: str = field(default="double", metadata={"choices": EDGES})
    recess: float = field(default=0.12, metadata=_num(lo=0.0, hi=0.6))  # leaf behind wall plane
    state: str = field(default="closed", metadata={"choices": DOOR_STATES})
    open_angle: float | None = field(default=None, metadata=_num(lo=0.0, hi=120.0))  # deg
    hinge: str = field(default="start", metadata={"choices": HINGES})
    leaves: int = field(default=1, metadata=_num(lo=1, hi=2))
    knob: str = field(default="lever", metadata={"choices": KNOBS})
    knob_height: float = field(default=1.0, metadata=_num(gt=0.3, hi=1.6))
    leaf_colour: str = "#a47a52"
    case_colour: str = "#6e6a66"
    room_depth: float = field(default=3.0, metadata=_num(gt=0.5))
    # m of glass partition beside the hinge post (an office front), mullions every metre or so
    glazing: float = field(default=0.0, metadata=_num(lo=0.0, hi=3.0))

    @property
    def angle(self) -> float:
        """Leaf angle in degrees (0 closed); defaults by state: open 90, ajar 25."""
        if self.open_angle is not None:
            return self.open_angle
        return {"closed": 0.0, "open": 90.0, "ajar": 25.0}[self.state]

    def with_state(self, state: str) -> Door:
        return dataclasses.replace(self, state=state, open_angle=None)

    @property
    def glazing_side(self) -> int:
        """-1 when the glazing is beside the post nearer the corridor start, +1 the end."""
        return -1 if self.leaves == 2 or self.hinge == "start" else 1

    def glazed(self) -> tuple[float, float]:
        """How far the glazing reaches beyond the case at the start end and at the end end."""
        return (self.glazing, 0.0) if self.glazing_side < 0 else (0.0, self.glazing)

    def span(self) -> tuple[float, float]:
        """The stretch of wall the door takes: its opening, cases and glazing."""
        g0, g1 = self.glazed()
        lo, hi = self.x - self.width / 2, self.x + self.width / 2
        return lo - self.case_width - g0, hi + self.case_width + g1


@dataclass(frozen=True)
class Room:
    """An office behind the ``side`` wall from ``x0`` to ``x1`` (along the corridor), ``depth``
    deep from the corridor's wall plane (the wall's thickness included), with its own ceiling
    ``height`` (None: the corridor's). ``wall`` is the thickness of the wall to the corridor
    (at least every door's recess). ``windows``: how many daylight windows in the back wall
    (None: drawn from the room's id); ``furnished``: desks, shelves and cabinets against its
    walls, a table, a plant (drawn from the room's id, clear of the doors' swing and of an
    aisle from each door across the room)."""

    id: str
    side: str = field(default="left", metadata={"choices": SIDES})
    x0: float = field(default=0.0, metadata=_num())
    x1: float = field(default=4.0, metadata=_num())
    depth: float = field(default=3.5, metadata=_num(gt=1.0))
    height: float | None = field(default=None, metadata=_num(gt=2.1))
    wall: float = field(default=0.12, metadata=_num(gt=0.0, hi=0.5))
    windows: int | None = field(default=None, metadata=_num(lo=0, hi=3))
    furnished: bool = True


@dataclass(frozen=True)
class Distractor:
    """A door-like object. Wall-mounted ones (picture, poster, window, sign) are flat on
    ``side``; pillars, cabinets, shelves and furniture stand against ``side``; a handrail runs
    along ``side`` from height ``z0``; a person, equipment (a trolley, a machine) and a rug
    stand at (x, y), ``width`` along the corridor and ``depth`` across it."""

    id: str
    cls: str = field(default="pillar", metadata={"choices": PLACED_CLASSES})
    side: str = field(default="left", metadata={"choices": WALL_SIDES})
    x: float = field(default=0.0, metadata=_num())  # along the wall (y for start/end walls)
    y: float = field(default=0.0, metadata=_num())  # free-standing ones only
    width: float = field(default=0.5, metadata=_num(gt=0.02))
    depth: float = field(default=0.3, metadata=_num(lo=0.0))  # how far it stands out
    height: float = field(default=1.8, metadata=_num(gt=0.005))  # a rug's: its pile
    z0: float = field(default=0.0, metadata=_num(lo=0.0))  # bottom edge (wall-mounted)
    colour: str = "#7a7f86"
    facing: float = field(default=0.0, metadata=_num())  # people: heading, deg
    # pictures, posters, signs: a photograph (doorbench.sim.textures.PICTURES), '' procedural
    photo: str = field(default="", metadata={"choices": ("", *PICTURES)})


@dataclass(frozen=True)
class World:
    name: str = "world"
    corridor: Corridor = Corridor()
    surfaces: Surfaces = Surfaces()
    lighting: Lighting = Lighting()
    doors: tuple[Door, ...] = ()
    distractors: tuple[Distractor, ...] = ()
    two_pass_open: tuple[str, ...] = ()  # doors opened for the second pass (Lee §4.3)
    rooms: tuple[Room, ...] = ()  # listed rooms; doors outside them get one each (plan_rooms)

    def door(self, door_id: str) -> Door:
        return next(d for d in self.doors if d.id == door_id)

    def plan_rooms(self) -> tuple[tuple[Room, tuple[Door, ...]], ...]:
        """Every room of the plan with the doors joining it to the corridor, by side then x:
        the listed rooms (each holding the doors whose stretch of wall, glazing included, is
        in its own), and a room for each door none of them holds (it spans at most
        ``ROOM_HALF_WIDTH`` either side of the door, its glazing with 0.3 m to spare, up to
        halfway to the neighbouring doors and rooms, 1 cm apart so that neighbouring rooms'
        side walls are not one plane)."""
        out: list[tuple[Room, tuple[Door, ...]]] = []
        for side in SIDES:
            listed = [r for r in self.rooms if r.side == side]
            held = {d.id for r in listed for d in self.doors if _holds(r, d)}
            spans = sorted(
                [(*d.span(), None, d) for d in self.doors if d.side == side and d.id not in held]
                + [(r.x0, r.x1, r, None) for r in listed],
                key=lambda t: t[0],
            )  # fmt: skip
            for i, (lo, hi, room, door) in enumerate(spans):
                if room is not None:
                    doors = tuple(
                        sorted((d for d in self.doors if _holds(room, d)), key=lambda d: d.x)
                    )
                    out.append((room, doors))
                    continue
                assert door is not None
                half = max(door.width / 2 + 1.3, ROOM_HALF_WIDTH)
                s0, s1 = min(door.x - half, lo - 0.3), max(door.x + half, hi + 0.3)
                if i > 0:
                    prev = spans[i - 1]
                    s0 = max(s0, prev[1] if prev[2] is not None else (prev[1] + lo) / 2)
                if i + 1 < len(spans):
                    nxt = spans[i + 1]
                    s1 = min(s1, nxt[0] if nxt[2] is not None else (hi + nxt[0]) / 2)
                derived = Room(
                    id=door.id,
                    side=side,
                    x0=s0 + 0.005,
                    x1=s1 - 0.005,
                    depth=door.recess + door.room_depth,
                    wall=max(door.recess + 0.04, 0.1),
                )
                out.append((derived, (door,)))
        return tuple(out)

    def room_at(self, x: float, y: float) -> Room | None:
        """The room whose floor (its wall to the corridor included) holds (x, y), or None (the
        corridor, or outside the plan)."""
        half = self.corridor.width / 2
        for room, _ in self.plan_rooms():
            w = (y - half) if room.side == "left" else (-half - y)
            if room.x0 <= x <= room.x1 and 0.0 < w <= room.depth:
                return room
        return None

    def room_of(self, door_id: str) -> Room:
        """The room a door joins to the corridor."""
        return next(r for r, doors in self.plan_rooms() if any(d.id == door_id for d in doors))

    def ceiling(self, room: Room) -> float:
        return self.corridor.height if room.height is None else room.height

    def lamps(self) -> tuple[Lamp, ...]:
        """The listed lamps, or a row along the midline every ``lamp_spacing`` metres."""
        if self.lighting.lamps:
            return self.lighting.lamps
        n = max(1, int(self.corridor.length // self.lighting.lamp_spacing))
        step = self.corridor.length / n
        return tuple(Lamp(x=step * (i + 0.5)) for i in range(n))

    def with_door_states(self, states: Mapping[str, str]) -> World:
        """Copy with some doors put in another state (e.g. all closed for pass 0)."""
        doors = tuple(d.with_state(states[d.id]) if d.id in states else d for d in self.doors)
        return dataclasses.replace(self, doors=doors)


def _holds(room: Room, door: Door) -> bool:
    """Is ``door``'s stretch of wall (its case and glazing included) in ``room``'s?"""
    lo, hi = door.span()
    return door.side == room.side and room.x0 <= lo and hi <= room.x1


# ---- colours ------------------------------------------------------------------------------
def bgr(colour: str) -> np.ndarray:
    """``"#rrggbb"`` -> BGR floats in 0..1."""
    h = colour.lstrip("#")
    r, g, b = (int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4))
    return np.array([b, g, r])


def luminance(colour: str) -> float:
    """Rec. 601 luma of a colour, 0..1."""
    b, g, r = bgr(colour)
    return float(0.299 * r + 0.587 * g + 0.114 * b)


# ---- YAML schema ----------------------------------------------------------------------------
def _expected(meta: Mapping[str, Any]) -> str:
    parts = []
    if meta.get("gt") is not None:
        parts.append(f"> {meta['gt']:g}")
    if meta.get("lo") is not None:
        parts.append(f">= {meta['lo']:g}")
    if meta.get("hi") is not None:
        parts.append(f"<= {meta['hi']:g}")
    return "a number" + (" " + " and ".join(parts) if parts else "")


def _check_number(value: Any, meta: Mapping[str, Any], where: str, integer: bool) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and np.isfinite(value)
    if ok and integer and int(value) != value:
        ok = False
    if ok:
        v = float(value)
        gt, lo, hi = meta.get("gt"), meta.get("lo"), meta.get("hi")
        ok = (gt is None or v > gt) and (lo is None or v >= lo) and (hi is None or v <= hi)
    if not ok:
        kind = "an integer" if integer else "a number"
        raise DoorbenchError(
            f"{where}: expected {_expected(meta).replace('a number', kind)}, got {value!r}"
        )
    return int(value) if integer else float(value)


def _check_colour(value: Any, where: str) -> str:
    ok = isinstance(value, str) and len(value) == 7 and value[0] == "#"
    if ok:
        try:
            int(value[1:], 16)
        except ValueError:
            ok = False
    if not ok:
        raise DoorbenchError(f"{where}: expected a colour '#rrggbb', got {value!r}")
    return str(value)


def _parse(cls: Any, data: Any, where: str) -> Any:
    """Build dataclass ``cls`` from YAML ``data``; every error names ``where.field``."""
    if not isinstance(data, Mapping):
        raise DoorbenchError(f"{where}: expected a mapping, got {data!r}")
    flds = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(flds))
    if unknown:
        raise DoorbenchError(
            f"{where}.{unknown[0]}: unknown field (known: {', '.join(sorted(flds))})"
        )
    kwargs: dict[str, Any] = {}
    for name, f in flds.items():
        key = f"{where}.{name}"
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise DoorbenchError(f"{key}: missing (required)")
            continue
        value = data[name]
        default = f.default
        if name in ("corridor", "surfaces", "lighting"):
            kwargs[name] = _parse(type(default), value, key)
        elif name in ("doors", "distractors", "lamps", "rooms", "two_pass_open", "post_edges"):
            if not isinstance(value, list):
                raise DoorbenchError(f"{key}: expected a list, got {value!r}")
            item = {"doors": Door, "distractors": Distractor, "lamps": Lamp, "rooms": Room}.get(
                name
            )
            if item is not None:
                kwargs[name] = tuple(_parse(item, v, f"{key}[{i}]") for i, v in enumerate(value))
            elif name == "post_edges":
                if len(value) != 2 or any(v not in EDGES for v in value):
                    raise DoorbenchError(f"{key}: expected two of {EDGES}, got {value!r}")
                kwargs[name] = tuple(value)
            else:
                if not all(isinstance(v, str) for v in value):
                    raise DoorbenchError(f"{key}: expected a list of door ids, got {value!r}")
                kwargs[name] = tuple(value)
        elif isinstance(default, bool):
            if not isinstance(value, bool):
                raise DoorbenchError(f"{key}: expected true or false, got {value!r}")
            kwargs[name] = value
        elif "choices" in f.metadata:
            if value not in f.metadata["choices"]:
                allowed = ", ".join(f.metadata["choices"])
                raise DoorbenchError(f"{key}: expected one of {allowed}, got {value!r}")
            kwargs[name] = value
        elif {"lo", "hi", "gt"} & set(f.metadata):
            if value is None and default is None:
                kwargs[name] = None
            else:
                integer = isinstance(default, int) or name == "windows"
                kwargs[name] = _check_number(value, f.metadata, key, integer)
        elif name.endswith("colour") or name in Surfaces.__dataclass_fields__:
            kwargs[name] = _check_colour(value, key)
        else:  # ids and names
            if not isinstance(value, str | int) or isinstance(value, bool) or value == "":
                raise DoorbenchError(f"{key}: expected a non-empty name, got {value!r}")
            kwargs[name] = str(value)
    return cls(**kwargs)


def validate_world(world: World) -> None:
    """Checks across fields: unique ids, doors inside the corridor and not overlapping."""
    length = world.corridor.length
    seen: dict[str, str] = {}
    groups: tuple[tuple[str, tuple[Door | Distractor, ...]], ...] = (
        ("doors", world.doors),
        ("distractors", world.distractors),
    )
    for kind, items in groups:
        for i, item in enumerate(items):
            if item.id in seen:
                raise DoorbenchError(
                    f"{kind}[{i}].id: {item.id!r} is already used by {seen[item.id]}"
                )
            seen[item.id] = f"{kind}[{i}]"
    spans: dict[str, list[tuple[float, float, int]]] = {s: [] for s in SIDES}
    for i, d in enumerate(world.doors):
        lo, hi = d.span()
        if lo < 0.05 or hi > length - 0.05:
            raise DoorbenchError(
                f"doors[{i}].x: door {d.id} spans {lo:.2f}..{hi:.2f} m, outside the corridor "
                f"(0..{length:g} m)"
            )
        for lo2, hi2, j in spans[d.side]:
            if lo < hi2 and lo2 < hi:
                raise DoorbenchError(
                    f"doors[{i}].x: door {d.id} overlaps doors[{j}] ({world.doors[j].id}) "
                    f"on the {d.side} wall"
                )
        spans[d.side].append((lo, hi, i))
        if d.state == "closed" and d.angle != 0.0:
            raise DoorbenchError(
                f"doors[{i}].open_angle: a closed door has angle 0, got {d.angle:g}"
            )
        if d.state != "closed" and d.angle <= 0.0:
            raise DoorbenchError(f"doors[{i}].open_angle: an {d.state} door needs an angle > 0")
    for i, s in enumerate(world.distractors):
        if s.cls == "person" and abs(s.y) > world.corridor.width / 2 - 0.15:
            raise DoorbenchError(f"distractors[{i}].y: person {s.id} stands outside the corridor")
        if s.cls in ("equipment", "rug") and (
            abs(s.y) + s.depth / 2 > world.corridor.width / 2 - 0.02
            or s.x - s.width / 2 < 0.02
            or s.x + s.width / 2 > length - 0.02
        ):
            raise DoorbenchError(
                f"distractors[{i}]: {s.cls} {s.id} ({s.width:g} x {s.depth:g} m at x {s.x:g}, "
                f"y {s.y:g}) does not fit in the corridor"
            )
        if s.cls == "rug" and s.height > 0.05:
            raise DoorbenchError(
                f"distractors[{i}].height: a rug lies flat (<= 0.05 m), {s.id} is {s.height:g} m"
            )
        if s.cls not in FREE_STANDING and s.side in ("start", "end") and s.cls not in WALL_MOUNTED:
            raise DoorbenchError(
                f"distractors[{i}].side: only pictures, posters, windows and signs go on end "
                "walls"
            )
    _validate_rooms(world)
    ids = {d.id for d in world.doors}
    for i, door_id in enumerate(world.two_pass_open):
        if door_id not in ids:
            raise DoorbenchError(f"two_pass_open[{i}]: no door {door_id!r}")


def _validate_rooms(world: World) -> None:
    """Listed rooms: unique ids, inside the corridor's length, not overlapping on a wall, each
    holding at least one door whole (no door half in a room), every held door's leaf within
    the wall's thickness and its lintel below the room's ceiling."""
    length = world.corridor.length
    seen: dict[str, int] = {}
    for i, r in enumerate(world.rooms):
        where = f"rooms[{i}]"
        if r.id in seen:
            raise DoorbenchError(f"{where}.id: {r.id!r} is already used by rooms[{seen[r.id]}]")
        seen[r.id] = i
        if not 0.0 <= r.x0 < r.x1 - 0.5 or r.x1 > length:
            raise DoorbenchError(
                f"{where}.x1: room {r.id} spans {r.x0:g}..{r.x1:g} m; expected at least 0.5 m "
                f"within the corridor (0..{length:g} m)"
            )
        for j, other in enumerate(world.rooms[:i]):
            if other.side == r.side and r.x0 < other.x1 and other.x0 < r.x1:
                raise DoorbenchError(
                    f"{where}.x0: room {r.id} overlaps rooms[{j}] ({other.id}) on the {r.side} wall"
                )
        held = [d for d in world.doors if _holds(r, d)]
        for d in world.doors:
            lo, hi = d.span()
            cut = d.side == r.side and r.x0 < hi and lo < r.x1
            if cut and d not in held:
                raise DoorbenchError(
                    f"{where}.x0: door {d.id} is cut by the room's side wall ({r.x0:g}..{r.x1:g} m)"
                )
            if d in held and d.recess >= r.wall:
                raise DoorbenchError(
                    f"{where}.wall: {r.wall:g} m is not thicker than door {d.id}'s recess "
                    f"({d.recess:g} m)"
                )
            if d in held and d.height >= world.ceiling(r) - 0.05:
                raise DoorbenchError(
                    f"{where}.height: the ceiling ({world.ceiling(r):g} m) is not above door "
                    f"{d.id}'s lintel ({d.height:g} m)"
                )
        if not held:
            raise DoorbenchError(f"{where}: room {r.id} has no door to the corridor")
        if r.id in {d.id for d in world.doors if d not in held}:
            raise DoorbenchError(f"{where}.id: {r.id!r} names a door of another room")


def world_from_mapping(data: Any, where: str = "world") -> World:
    """A validated :class:`World` from a YAML mapping; errors are prefixed with ``where``."""
    try:
        world = _parse(World, data, "")
        validate_world(world)
    except DoorbenchError as exc:
        raise DoorbenchError(f"{where}: {str(exc).lstrip('.')}") from exc
    return world


def load_world(path: str | Path) -> World:
    """Read a world YAML file; every error names the file and the field."""
    path = Path(path)
    return world_from_mapping(read_yaml(path, "world"), path.name)


def world_to_mapping(world: World) -> dict[str, Any]:
    """Plain mapping (YAML-ready) of a world; :func:`world_from_mapping` reads it back."""

    def plain(obj: Any) -> Any:
        if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
            return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        if isinstance(obj, tuple):
            return [plain(v) for v in obj]
        return obj

    data = plain(world)
    if not data["rooms"]:
        del data["rooms"]  # a world of doors only reads as it always did
    for d in data["doors"]:
        if d["open_angle"] is None:
            del d["open_angle"]
        if d["glazing"] == 0.0:
            del d["glazing"]
    for x in data["distractors"]:
        if x["photo"] == "":
            del x["photo"]
    return data  # type: ignore[no-any-return]


def default_world() -> World:
    """The packaged office floor (``sim/worlds/office.yaml``)."""
    text = resources.files("doorbench.sim").joinpath("worlds/office.yaml").read_text()
    return world_from_mapping(yaml.safe_load(text), "office.yaml")


def random_world(seed: int, doors: int | None = None, distractors: bool = True) -> World:
    """An office corridor drawn from ``seed``: doors of Lee's widths on both sides, with
    varied cases, recesses, states and contrast, and distractors of every class."""
    rng = np.random.default_rng(seed)
    length = float(rng.uniform(20.0, 32.0))
    width = float(rng.uniform(1.8, 2.4))
    wall = rng.integers(195, 235)
    wall_hex = f"#{wall:02x}{wall - 4:02x}{wall - 14:02x}"
    n_doors = int(rng.integers(6, 13)) if doors is None else doors
    taken: dict[str, list[tuple[float, float]]] = {"left": [], "right": []}

    def place(side: str, half: float) -> float | None:
        for _ in range(40):
            x = float(rng.uniform(1.0 + half, length - 1.0 - half))
            if all(x + half + 0.3 < lo or x - half - 0.3 > hi for lo, hi in taken[side]):
                taken[side].append((x - half, x + half))
                return x
        return None

    door_list = []
    for i in range(n_doors):
        side = SIDES[int(rng.integers(0, 2))]
        kind = rng.choice(["standard", "standard", "standard", "assist", "double"])
        w = {
            "standard": float(rng.choice(STANDARD_WIDTHS)),
            "assist": float(rng.uniform(0.55, 0.7)),
            "double": float(rng.uniform(1.4, 1.8)),
        }[str(kind)]
        x = place(side, w / 2 + 0.06)
        if x is None:
            continue
        state = str(rng.choice(["closed", "closed", "open", "ajar"]))
        low_contrast = rng.random() < 0.25
        case = wall - int(rng.integers(5, 15)) if low_contrast else int(rng.integers(60, 150))
        edges = [str(rng.choice(EDGES, p=[0.75, 0.25])) for _ in range(2)]
        door_list.append(
            Door(
                id=f"D{i + 1}",
                side=side,
                x=round(x, 3),
                width=round(w, 3),
                case_width=float(rng.uniform(0.04, 0.07)),
                post_edges=(edges[0], edges[1]),
                lintel_edges="double" if "double" in edges else "single",
                recess=float(rng.choice([0.0, 0.08, 0.12, 0.18])),
                state=state,
                hinge=str(rng.choice(HINGES)),
                leaves=2 if kind == "double" else 1,
                knob=str(rng.choice(KNOBS, p=[0.6, 0.3, 0.1])),
                leaf_colour="#{:02x}{:02x}{:02x}".format(
                    *(int(v) for v in rng.integers(70, 200, 3))
                ),
                case_colour=f"#{case:02x}{case:02x}{max(case - 6, 0):02x}",
            )
        )
    items = []
    if distractors:
        for i, cls in enumerate(POSADA_CLASSES):
            side = SIDES[int(rng.integers(0, 2))]
            dims = {
                "pillar": (0.45, 0.3, 2.7),
                "cabinet": (0.9, 0.45, 1.9),
                "shelf": (1.0, 0.35, 1.8),
                "picture": (0.6, 0.0, 0.45),
                "poster": (0.6, 0.0, 0.85),
                "window": (1.2, 0.0, 1.0),
                "person": (0.45, 0.3, 1.75),
            }[cls]
            x = place(side, dims[0] / 2) if cls != "person" else float(rng.uniform(2, length - 2))
            if x is None:
                continue
            items.append(
                Distractor(
                    id=f"X{i + 1}",
                    cls=cls,
                    side=side,
                    x=round(x, 3),
                    y=float(rng.uniform(-0.4, 0.4) * width / 2) if cls == "person" else 0.0,
                    width=dims[0],
                    depth=dims[1],
                    height=dims[2],
                    z0={"picture": 1.35, "poster": 0.95, "window": 1.0}.get(cls, 0.0),
                    colour="#{:02x}{:02x}{:02x}".format(
                        *(int(v) for v in rng.integers(60, 200, 3))
                    ),
                )
            )
    opened = tuple(d.id for d in door_list if d.state == "closed" and rng.random() < 0.5)
    world = World(
        name=f"random-{seed}",
        corridor=Corridor(length=round(length, 2), width=round(width, 2)),
        surfaces=Surfaces(wall=wall_hex),
        doors=tuple(door_list),
        distractors=tuple(items),
        two_pass_open=opened,
    )
    validate_world(world)
    return world
