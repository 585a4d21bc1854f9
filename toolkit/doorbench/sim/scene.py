"""A world compiled to 2.5-D geometry: vertical segments on the floor plan, each with a
height range [z0, z1], a surface kind, a colour and the object it belongs to.

Everything the renderer, the range finder and the labels see is here, so the three agree by
construction. Wall-local coordinates: ``s`` along the wall, ``w`` behind its plane (w > 0 is
inside the wall / the room behind it, w < 0 the corridor side).

Door anatomy (Posada §2.2: the inner and outer edge of the door case give double lines):
- *architrave* strips of ``case_width`` on the wall face beside and above the opening (the
  outer case edge against the wall, the inner against the opening), only on double edges;
- *jambs* lining the recess from the wall plane to the leaf plane ``recess`` deep, in the case
  colour for a double-edged post, in plaster for a flush (single-edged) one;
- the *leaf* (one or two) in the leaf plane, hinged on a post and swung into the room;
- the *soffit* under the lintel, drawn as the case-coloured face above the lintel in the leaf
  plane: a ray passing under the wall-plane lintel and rising above it before the leaf plane
  is exactly a ray that meets the soffit.
Boxes (cabinets, shelves, people) have all four faces; a face hit from behind is the box's top
seen from above.

Confusers real buildings show (issue #15) are compiled here too, each with an owner the
labeller names: a door's *glazing* (an office's glass front beside the hinge post: no face
where the glass is, on either face of the wall, so the room is seen and scanned through it;
metal mullions and a head rail at the lintel's height, plaster reveals through the wall's
thickness at its ends), furniture, rugs, signs, handrails and equipment, and the *corners*
where two walls meet (the corridor's and each room's), each seen as a corner only from inside
its angle.

Rooms (the plan's, :meth:`doorbench.sim.world.World.plan_rooms`) are furnished like offices:
a window with daylight (and blinds), bookshelves, desks with monitors and papers, chairs,
filing cabinets, plants, posters and whiteboards, and their own ceiling lamps, under their own
ceiling; the layout is drawn from the world's name and the room's id, so a world always looks
the same. The wall to the corridor has two faces, the corridor's (w = 0) and the room's
(w = the room's ``wall`` thickness); a door's case is on both and its jambs line the opening
through the wall, so a door seen from inside its room shows the posts and lintel of the same
opening. Each room is a lighting *zone* (its own lamps and ambient) and its faces are
contiguous rows, so the renderer casts them only through the room's doorways and glazing
unless the camera is inside it. The doors' swing and an aisle from each door across the room
are kept clear.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from doorbench.sim.textures import photograph
from doorbench.sim.world import WALL_MOUNTED, Distractor, Door, Room, World, bgr

# surface kinds (shading in render.py)
(
    PLASTER,
    WOOD,
    CASE,
    DECAL,
    WINDOW,
    PERSON,
    METAL,
    SHELF,
    ROOM,
    CONCRETE,
    SCREEN,
    FOLIAGE,
    FABRIC,
    OUTSIDE,
) = range(14)
KNOB_STYLE = {"none": 0, "lever": 1, "round": 2}
DECAL_SHAPE = (64, 48)  # rows (down the decal), columns
SKIN = "#c99a7a"
ARCHITRAVE_OFFSET = 0.008  # m in front of the wall (a proud case)
AISLE = 0.6  # m: half the width of the aisle kept clear from each door across its room
AISLE_END = 0.9  # m: the aisle stops this far from the back wall (furniture may stand there)
LANE_CLEAR = 0.45  # m: a room's lane (joining its doors' aisles) passes this far beyond the leaves


@dataclass(frozen=True)
class Owner:
    """The object a segment belongs to: kind 'wall' | 'door' | 'room' | 'distractor'."""

    kind: str
    id: str
    cls: str = ""


@dataclass(frozen=True)
class WallFrame:
    """A wall plane: world point = origin + s t + w out (``out`` points out of the corridor)."""

    origin: np.ndarray
    t: np.ndarray
    out: np.ndarray

    def point(self, s: float, w: float) -> np.ndarray:
        return self.origin + s * self.t + w * self.out

    def points(self, s: np.ndarray, w: float) -> np.ndarray:
        """(n, 2) world points along the wall at ``s`` (n,), ``w`` behind its plane."""
        return self.origin + np.asarray(s)[:, None] * self.t + w * self.out


def wall_frame(world: World, side: str) -> WallFrame:
    half, length = world.corridor.width / 2, world.corridor.length
    o, t, out = {
        "left": ((0.0, half), (1.0, 0.0), (0.0, 1.0)),
        "right": ((0.0, -half), (1.0, 0.0), (0.0, -1.0)),
        "start": ((0.0, 0.0), (0.0, 1.0), (-1.0, 0.0)),
        "end": ((length, 0.0), (0.0, 1.0), (1.0, 0.0)),
    }[side]
    return WallFrame(np.array(o), np.array(t), np.array(out))


@dataclass(frozen=True)
class DoorGeometry:
    """World points of one door (posts ordered by x) used by the labels, as seen from the
    corridor: ``frame``'s wall plane is the corridor's, the leaf ``recess`` behind it; or as
    seen from its room (:meth:`from_room`): the same opening in the room's face of the wall,
    ``wall`` thick, its frame turned to face the room."""

    door: Door
    owner: int
    frame: WallFrame
    lo: float  # s of the opening's edges
    hi: float
    room: int = -1  # index of the door's room in the scene's rooms (the plan's order)
    wall: float = 0.0  # thickness of the wall the door is in
    recess: float = 0.0  # leaf plane behind the frame's wall plane
    inside: bool = False  # seen from the room

    def from_room(self) -> DoorGeometry:
        """The door as seen from inside its room: the wall plane is the room's face."""
        f = self.frame
        turned = WallFrame(f.origin + self.wall * f.out, f.t, -f.out)
        return replace(self, frame=turned, recess=self.wall - self.recess, inside=True)

    def opening_edge(self, k: int, w: float = 0.0) -> np.ndarray:
        return self.frame.point(self.lo if k == 0 else self.hi, w)

    def outer_edge(self, k: int) -> np.ndarray:
        cw = self.door.case_width
        return self.frame.point(self.lo - cw if k == 0 else self.hi + cw, 0.0)

    @property
    def centre(self) -> np.ndarray:
        return self.frame.point((self.lo + self.hi) / 2, 0.0)


@dataclass(frozen=True)
class Corner:
    """A vertical line where two walls meet, seen as a corner from inside the angle between
    the walls' directions ``u`` and ``v`` (unit vectors from the corner along each wall)."""

    id: str
    point: np.ndarray
    u: np.ndarray
    v: np.ndarray

    def seen_from(self, xy: np.ndarray) -> bool:
        d = np.asarray(xy) - self.point
        return bool(d @ self.u > 1e-3 and d @ self.v > 1e-3)


@dataclass
class Scene:
    """Segment arrays (one row per vertical face) and the objects they belong to."""

    p0: np.ndarray  # (n, 2)
    p1: np.ndarray
    z0: np.ndarray
    z1: np.ndarray
    kind: np.ndarray  # int32
    colour: np.ndarray  # (n, 3) BGR 0..1
    light: np.ndarray  # lighting factor (``Lighting.room`` in rooms)
    owner: np.ndarray  # int32 index into owners
    tex0: np.ndarray  # texture coordinate of p0 along the wall
    decal: np.ndarray  # int32 index into decals, -1
    knob: np.ndarray  # (n, 3): s from p0, z, style (0 none)
    owners: list[Owner]
    doors: list[DoorGeometry]
    solid: np.ndarray  # bool: a face of a box (hit from behind = its top seen from above)
    decals: np.ndarray  # (k, rows, cols, 3) BGR 0..1
    height: float
    zone: np.ndarray  # int32: 0 the corridor, k + 1 room k (whose lamps light the face)
    aux: np.ndarray  # a kind's own parameter: blinds' lower edge (OUTSIDE), on (SCREEN),
    # daylight (WINDOW), carpet on top (FABRIC)
    rooms: np.ndarray  # (k, 11): x0 x1 y0 y1 (floor rectangle), ambient, floor BGR, rows, ceiling
    # (m, 7): a doorway's edges a, b (its glazing included; wall plane), the wall's out
    # normal, the room's index in rooms
    apertures: np.ndarray
    lamps: np.ndarray  # (m, 8) room lamps: x y length width intensity z zone is_window
    corners: tuple[Corner, ...] = ()

    @property
    def full(self) -> np.ndarray:
        """Faces from floor to the ceiling of their zone: nothing behind them is seen."""
        ceiling = np.append(self.height, self.rooms[:, 10])[self.zone]
        return (self.z0 <= 0.0) & (self.z1 >= ceiling - 1e-9)

    def room_at(self, x: float, y: float) -> int:
        """Index of the room whose floor (its wall to the corridor included) holds (x, y), -1
        for the corridor or outside the plan."""
        r = self.rooms
        k = np.flatnonzero((r[:, 0] <= x) & (x <= r[:, 1]) & (r[:, 2] <= y) & (y <= r[:, 3]))
        return int(k[0]) if k.size else -1

    def owner_index(self, kind: str, ident: str) -> int:
        return next(i for i, o in enumerate(self.owners) if o.kind == kind and o.id == ident)


def _rng(name: str) -> np.random.Generator:
    """A generator fixed by an object's id, so its look never depends on the frame."""
    return np.random.default_rng(zlib.crc32(name.encode()))


class _Builder:
    def __init__(self, world: World) -> None:
        self.world = world
        self.rows: list[tuple] = []
        self.owners: list[Owner] = []
        self.decals: list[np.ndarray] = []
        self.zone = 0  # lighting zone of the faces added now
        self.rooms: list[list[float]] = []
        self.apertures: list[list[float]] = []
        self.lamps: list[list[float]] = []
        self.corners: list[Corner] = []

    def owner(self, kind: str, ident: str, cls: str = "") -> int:
        self.owners.append(Owner(kind, ident, cls))
        return len(self.owners) - 1

    def add(
        self,
        p0: np.ndarray,
        p1: np.ndarray,
        z0: float,
        z1: float,
        kind: int,
        colour: np.ndarray,
        owner: int,
        tex0: float = 0.0,
        decal: int = -1,
        knob: tuple[float, float, int] = (0.0, 0.0, 0),
        light: float = 1.0,
        solid: bool = False,
        aux: float = 0.0,
    ) -> None:
        self.rows.append(
            (p0, p1, z0, z1, kind, colour, light, owner, tex0, decal, knob, solid, self.zone, aux)
        )

    def wall_piece(
        self,
        f: WallFrame,
        s0: float,
        s1: float,
        w: float,
        z0: float,
        z1: float,
        kind: int,
        colour: np.ndarray,
        owner: int,
        **kw: object,
    ) -> None:
        if s1 - s0 > 1e-6:
            self.add(f.point(s0, w), f.point(s1, w), z0, z1, kind, colour, owner, tex0=s0, **kw)  # type: ignore[arg-type]

    def box(
        self,
        corners: np.ndarray,
        z0: float,
        z1: float,
        kind: int,
        colour: np.ndarray,
        owner: int,
        light: float = 1.0,
        aux: float = 0.0,
    ) -> None:
        """A prism; corners are put clockwise so the front (left) side of each face is outside."""
        x, y = corners[:, 0], corners[:, 1]
        if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0:
            corners = corners[::-1]
        for i in range(len(corners)):
            a, b = corners[i], corners[(i + 1) % len(corners)]
            self.add(
                a, b, z0, z1, kind, colour, owner, tex0=float(i), light=light, solid=True, aux=aux
            )

    def scene(self, doors: list[DoorGeometry]) -> Scene:
        cols = list(zip(*self.rows, strict=True))
        decals = np.stack(self.decals) if self.decals else np.zeros((1, *DECAL_SHAPE, 3))
        return Scene(
            p0=np.array(cols[0], float),
            p1=np.array(cols[1], float),
            z0=np.array(cols[2], float),
            z1=np.array(cols[3], float),
            kind=np.array(cols[4], np.int32),
            colour=np.array(cols[5], float),
            light=np.array(cols[6], float),
            owner=np.array(cols[7], np.int32),
            tex0=np.array(cols[8], float),
            decal=np.array(cols[9], np.int32),
            knob=np.array(cols[10], float),
            solid=np.array(cols[11], bool),
            owners=self.owners,
            doors=doors,
            decals=decals.astype(np.float32),
            height=self.world.corridor.height,
            zone=np.array(cols[12], np.int32),
            aux=np.array(cols[13], float),
            rooms=np.array(self.rooms, float).reshape(-1, 11),
            apertures=np.array(self.apertures, float).reshape(-1, 7),
            lamps=np.array(self.lamps, float).reshape(-1, 8),
            corners=tuple(self.corners),
        )


def _photo_decal(name: str, frame_colour: np.ndarray, poster: bool) -> np.ndarray:
    """A photograph (:mod:`doorbench.sim.textures`) in a frame, or a poster: the photograph
    above lines of text on the paper."""
    rows, cols = DECAL_SHAPE
    b = max(3, rows // 12)
    img = np.empty((rows, cols, 3))
    img[:] = frame_colour
    if not poster:
        img[b:-b, b:-b] = photograph(name, rows - 2 * b, cols - 2 * b)
        return img
    top = int(rows * 0.55)
    img[b:top, b:-b] = photograph(name, top - b, cols - 2 * b)
    for r in range(top + 3, rows - 3, 4):
        img[r : r + 2, b : cols - b - (r * 7) % 12] = 0.25
    return img


def _picture(
    rng: np.random.Generator, frame_colour: np.ndarray, poster: bool, photo: str = ""
) -> np.ndarray:
    """A small picture (landscape in a frame) or poster (blocks and text lines), procedural
    unless a ``photo`` is named."""
    if photo:
        return _photo_decal(photo, frame_colour, poster)
    rows, cols = DECAL_SHAPE
    img = np.empty((rows, cols, 3))
    if poster:
        img[:] = frame_colour
        for _ in range(int(rng.integers(2, 5))):
            r0, c0 = rng.integers(4, rows - 12), rng.integers(3, cols - 12)
            img[r0 : r0 + rng.integers(6, 20), c0 : c0 + rng.integers(8, 30)] = rng.uniform(
                0.1, 0.9, 3
            )
        for r in range(int(rng.integers(rows // 2, rows - 10)), rows - 4, 4):
            img[r : r + 2, 4 : int(rng.integers(cols // 2, cols - 4))] = 0.25
        img[:4], img[:, :2] = rng.uniform(0.2, 0.6, 3), 0.8
        return img
    sky, land = rng.uniform(0.5, 0.95, 3), rng.uniform(0.15, 0.55, 3)
    horizon = rows * rng.uniform(0.35, 0.6) + 6 * np.sin(np.arange(cols) / rng.uniform(4, 9))
    row = np.arange(rows)[:, None]
    img[:] = np.where((row < horizon)[..., None], sky, land)
    b = max(3, rows // 12)
    img[:b], img[-b:], img[:, :b], img[:, -b:] = (
        frame_colour,
        frame_colour,
        frame_colour,
        frame_colour,
    )
    return img


def compile_scene(world: World) -> Scene:
    """Segments of the corridor walls, doors, the rooms of the plan and distractors."""
    b = _Builder(world)
    H = world.corridor.height
    wall_c, room_c = bgr(world.surfaces.wall), bgr(world.surfaces.room_wall)
    walls = {side: b.owner("wall", side) for side in ("left", "right", "start", "end")}
    doors: list[DoorGeometry] = []
    plan = world.plan_rooms()
    for side in ("left", "right"):
        f = wall_frame(world, side)
        glazing = [g for d in world.doors if d.side == side and (g := _glazed(d))]
        s = 0.0
        for k, (room, room_doors) in enumerate(plan):
            if room.side != side:
                continue
            for door in room_doors:
                lo, hi = door.x - door.width / 2, door.x + door.width / 2
                for a, c, z in _wall_stretches(s, lo, glazing):
                    b.wall_piece(f, a, c, 0.0, z, H, PLASTER, wall_c, walls[side])
                b.wall_piece(f, lo, hi, 0.0, door.height, H, PLASTER, wall_c, walls[side])
                s = hi
                _glazing(b, f, door, room.wall, wall_c, walls[side])
                doors.append(_door(b, world, f, door, lo, hi, wall_c, room.wall, k))
            _room(b, world, f, room, room_doors, room_c, world.lighting.room)
        for a, c, z in _wall_stretches(s, world.corridor.length, glazing):
            b.wall_piece(f, a, c, 0.0, z, H, PLASTER, wall_c, walls[side])
    half = world.corridor.width / 2
    for side in ("start", "end"):
        b.wall_piece(
            wall_frame(world, side), -half, half, 0.0, 0.0, H, PLASTER, wall_c, walls[side]
        )
    length = world.corridor.length
    for x, y, ux in ((0.0, half, 1.0), (0.0, -half, 1.0), (length, half, -1.0),
                     (length, -half, -1.0)):  # fmt: skip
        b.corners.append(
            Corner(f"corner-{'start' if x == 0 else 'end'}-{'left' if y > 0 else 'right'}",
                   np.array([x, y]), np.array([ux, 0.0]), np.array([0.0, -np.sign(y)]))
        )  # fmt: skip
    for item in world.distractors:
        _distractor(b, world, item)
    return b.scene(doors)


def _glazed(door: Door) -> tuple[float, float, float] | None:
    """The stretch (a, b) of wall a door's glazing takes and the height of its head."""
    if door.glazing <= 0:
        return None
    lo, hi = door.span()
    a, c = (lo, lo + door.glazing) if door.glazing_side < 0 else (hi - door.glazing, hi)
    return a, c, door.height + door.case_width


def _wall_stretches(
    s0: float, s1: float, glazed: list[tuple[float, float, float]]
) -> list[tuple[float, float, float]]:
    """The wall from s0 to s1 as (from, to, bottom) pieces: floor to ceiling, but from the
    head up over a glazed stretch."""
    out, s = [], s0
    for a, c, head in sorted(g for g in glazed if s0 - 1e-9 <= g[0] and g[1] <= s1 + 1e-9):
        out += [(s, a, 0.0), (a, c, head)]
        s = c
    return [*out, (s, s1, 0.0)]


MULLION = (0.05, 0.06)  # m: a mullion's width along the wall and its depth through it
MULLION_SPACING = 1.0  # m: the widest pane


def _glazing(
    b: _Builder, f: WallFrame, door: Door, wall: float, wall_c: np.ndarray, wall_own: int
) -> None:
    """A door's glazing (an office's glass front) in a wall ``wall`` thick: mullions at the far
    end and between panes, a head rail at the top of the lintel's case and a base rail, no face
    where the glass is (a camera and a laser see the room through it), the wall's reveals at
    both ends (its thickness closed, as the side walls of a room close it)."""
    g = _glazed(door)
    if g is None:
        return
    a, c, head = g
    for s in (a, c):
        b.add(f.point(s, 0.0), f.point(s, wall), 0.0, head, PLASTER, wall_c * 0.92, wall_own)
    w, d = MULLION
    metal = bgr(door.case_colour)
    panes = max(1, int(np.ceil(door.glazing / MULLION_SPACING)))
    far = a if door.glazing_side < 0 else c - w  # the far mullion, then one between panes
    starts = [far - door.glazing_side * k * door.glazing / panes for k in range(panes)]

    def bar(s_lo: float, s_hi: float, z0: float, z1: float, own: int) -> None:
        corners = np.array([f.point(s_lo, -d / 2), f.point(s_hi, -d / 2),
                            f.point(s_hi, d / 2), f.point(s_lo, d / 2)])  # fmt: skip
        b.box(corners, z0, z1, METAL, metal, own)

    for k, s in enumerate(sorted(starts)):
        bar(s, s + w, 0.0, head, b.owner("distractor", f"{door.id}-M{k + 1}", "glass-mullion"))
    own = b.owner("distractor", f"{door.id}-rails", "glass-mullion")
    bar(a, c, head - 0.06, head, own)
    bar(a, c, 0.0, 0.06, own)


def _door(
    b: _Builder,
    world: World,
    f: WallFrame,
    door: Door,
    lo: float,
    hi: float,
    wall_c: np.ndarray,
    wall: float,
    room: int,
) -> DoorGeometry:
    """The door's case on both faces of the wall (``wall`` thick), its jambs through the wall,
    soffit, light switch and leaves."""
    H, cw, r, h = world.corridor.height, door.case_width, door.recess, door.height
    case_c = bgr(door.case_colour)
    own = b.owner("door", door.id)
    lintel_double = door.lintel_edges == "double"
    top = h + (cw if lintel_double else 0.0)
    for face, front in ((0.0, -ARCHITRAVE_OFFSET), (wall, wall + ARCHITRAVE_OFFSET)):
        for k, (s_edge, outward) in enumerate(((lo, -1.0), (hi, 1.0))):
            if door.post_edges[k] == "double":
                s_out = s_edge + outward * cw
                b.wall_piece(
                    f, min(s_edge, s_out), max(s_edge, s_out), front, 0.0, top, CASE, case_c, own
                )
                # the architrave's side face (it stands proud of the wall)
                side_c = case_c * 0.8
                b.add(f.point(s_out, front), f.point(s_out, face), 0.0, top, CASE, side_c, own)
        if lintel_double:
            b.wall_piece(f, lo - cw, hi + cw, front, h, top, CASE, case_c, own)
    for k, s_edge in enumerate((lo, hi)):  # the jambs line the opening through the wall
        double = door.post_edges[k] == "double"
        b.add(
            f.point(s_edge, 0.0),
            f.point(s_edge, wall),
            0.0,
            h,
            CASE if double else PLASTER,
            case_c if double else wall_c * 0.92,
            own,
        )
    if r > 0:
        b.wall_piece(
            f,
            lo,
            hi,
            r,
            h,
            H,
            CASE if lintel_double else PLASTER,
            case_c if lintel_double else wall_c * 0.92,
            own,
        )
    # a light switch beside the latch post, as in most offices
    latch_out = 1.0 if door.leaves == 2 or door.hinge == "start" else -1.0
    s_sw = (hi if latch_out > 0 else lo) + latch_out * (cw + 0.12)
    b.wall_piece(
        f,
        s_sw - 0.04,
        s_sw + 0.04,
        -0.012,
        1.02,
        1.10,
        CASE,
        np.array([0.88, 0.9, 0.9]),
        b.owner("wall", f"switch-{door.id}"),
    )
    # leaves, hinged on a post, swung into the room by the door's angle
    a = np.radians(door.angle)
    leaf_c = bgr(door.leaf_colour)
    hinges = (
        [(lo, 1.0), (hi, -1.0)]
        if door.leaves == 2
        else ([(lo, 1.0)] if door.hinge == "start" else [(hi, -1.0)])
    )
    leaf_len = (hi - lo) / door.leaves
    style = KNOB_STYLE[door.knob]
    for s_h, sign in hinges:
        p0 = f.point(s_h, r)
        p1 = p0 + leaf_len * (np.cos(a) * sign * f.t + np.sin(a) * f.out)
        b.add(
            p0,
            p1,
            0.008,
            h - 0.004,
            WOOD,
            leaf_c,
            own,
            tex0=s_h,
            knob=(leaf_len - 0.07, door.knob_height, style),
        )
    return DoorGeometry(door, own, f, lo, hi, room, wall, r)


Rect = tuple[float, float, float, float]  # s0, s1, w0, w1 in a wall's frame


class _Room:
    """Furnishes the office behind one door, in its wall's (s, w) frame: free spots along the
    back and side walls, kept out of the door's swing and of what is already there."""

    def __init__(
        self,
        b: _Builder,
        f: WallFrame,
        own: int,
        s0: float,
        s1: float,
        w0: float,
        w1: float,
        rng: np.random.Generator,
        light: float,
    ):
        self.b, self.f, self.own, self.rng, self.light = b, f, own, rng, light
        self.s0, self.s1, self.w0, self.w1 = s0, s1, w0, w1
        self.taken: list[tuple[Rect, float, float]] = []  # footprints and their height range

    def corners(self, r: Rect) -> np.ndarray:
        sa, sb, wa, wb = r
        return np.array([self.f.point(s, w) for s, w in ((sa, wa), (sb, wa), (sb, wb), (sa, wb))])

    def free(self, r: Rect, z0: float, z1: float) -> bool:
        """Is footprint ``r`` inside the room and clear of what is there over [z0, z1]?"""
        sa, sb, wa, wb = r
        if sa < self.s0 - 1e-9 or sb > self.s1 + 1e-9 or wa < self.w0 or wb > self.w1 + 1e-9:
            return False
        return not any(
            sa < t[1] + 0.03 and t[0] - 0.03 < sb and wa < t[3] + 0.03 and t[2] - 0.03 < wb
            for t, lo, hi in self.taken
            if lo < z1 and z0 < hi
        )

    def spot(self, wall: str, length: float, depth: float, z1: float) -> Rect | None:
        """A free footprint ``length`` along ``wall`` ('back', 's0', 's1') and ``depth`` deep."""
        for _ in range(30):
            if wall == "back":
                c = self.rng.uniform(
                    self.s0 + length / 2, max(self.s1 - length / 2, self.s0 + length / 2)
                )
                r: Rect = (c - length / 2, c + length / 2, self.w1 - depth, self.w1)
            else:
                c = self.rng.uniform(
                    self.w0 + length / 2, max(self.w1 - length / 2, self.w0 + length / 2)
                )
                sa = self.s0 if wall == "s0" else self.s1 - depth
                r = (sa, sa + depth, c - length / 2, c + length / 2)
            if self.free(r, 0.0, z1):
                self.taken.append((r, 0.0, z1))
                return r
        return None

    def front(self, r: Rect, wall: str, proud: float = 0.004) -> tuple[np.ndarray, np.ndarray]:
        """The face of footprint ``r`` that looks into the room (just in front of it)."""
        sa, sb, wa, wb = r
        if wall == "back":
            return self.f.point(sb, wa - proud), self.f.point(sa, wa - proud)
        if wall == "s0":
            return self.f.point(sb + proud, wb), self.f.point(sb + proud, wa)
        return self.f.point(sa - proud, wa), self.f.point(sa - proud, wb)

    def box(self, r: Rect, z0: float, z1: float, kind: int, colour: np.ndarray) -> None:
        self.b.box(self.corners(r), z0, z1, kind, colour, self.own, light=self.light)

    def face(
        self,
        ends: tuple[np.ndarray, np.ndarray],
        z0: float,
        z1: float,
        kind: int,
        colour: np.ndarray,
        **kw: Any,
    ) -> None:
        self.b.add(ends[0], ends[1], z0, z1, kind, colour, self.own, light=self.light, **kw)

    def on_wall(self, wall: str, length: float, z0: float, z1: float) -> Rect | None:
        """A free stretch of wall from height z0 (for windows, posters, whiteboards)."""
        for _ in range(30):
            if wall == "back":
                c = self.rng.uniform(
                    self.s0 + length / 2 + 0.1,
                    max(self.s1 - length / 2 - 0.1, self.s0 + length / 2 + 0.1),
                )
                r: Rect = (c - length / 2, c + length / 2, self.w1 - 0.02, self.w1)
            else:
                c = self.rng.uniform(
                    self.w0 + length / 2 + 0.1,
                    max(self.w1 - length / 2 - 0.1, self.w0 + length / 2 + 0.1),
                )
                sa = self.s0 if wall == "s0" else self.s1 - 0.02
                r = (sa, sa + 0.02, c - length / 2, c + length / 2)
            if self.free(r, z0, z1):
                self.taken.append((r, z0, z1))
                return r
        return None

    # ---- furniture -------------------------------------------------------------------------
    def bookshelf(self, wall: str) -> None:
        rng = self.rng
        h = float(rng.uniform(1.4, 2.2))
        r = self.spot(wall, float(rng.uniform(0.8, 1.3)), 0.32, h)
        if r is not None:
            self.box(r, 0.0, h, CASE, rng.uniform(0.25, 0.75) * np.array([0.8, 0.9, 1.0]))
            self.face(
                self.front(r, wall), 0.0, h, SHELF, np.zeros(3), tex0=float(rng.uniform(0, 50))
            )

    def cabinet(self, wall: str) -> None:
        rng = self.rng
        h = float(rng.choice([0.72, 1.02, 1.32]))
        r = self.spot(wall, 0.47, 0.62, h)
        if r is not None:
            self.box(r, 0.0, h, METAL, np.full(3, rng.uniform(0.35, 0.8)))

    def local(self, wall: str, r: Rect, u: float, v: float) -> tuple[float, float]:
        """(s, w) of the point ``u`` along footprint ``r``'s wall side and ``v`` out from the
        wall (into the room)."""
        sa, sb, wa, wb = r
        if wall == "back":
            return sa + u, wb - v
        return (sa + v, wa + u) if wall == "s0" else (sb - v, wa + u)

    def local_rect(self, wall: str, r: Rect, u0: float, u1: float, v0: float, v1: float) -> Rect:
        (sa, wa), (sb, wb) = self.local(wall, r, u0, v0), self.local(wall, r, u1, v1)
        return min(sa, sb), max(sa, sb), min(wa, wb), max(wa, wb)

    def desk(self, wall: str) -> None:
        """A desk against ``wall`` with a monitor, keyboard, papers and books, and its chair."""
        rng = self.rng
        n, deep = float(rng.uniform(1.2, 1.7)), 0.75
        space = self.spot(wall, n, 1.5, 0.76)  # the desk and the chair in front of it
        if space is None:
            return

        def part(
            u0: float,
            u1: float,
            v0: float,
            v1: float,
            z0: float,
            z1: float,
            kind: int,
            colour: np.ndarray,
        ) -> Rect:
            r = self.local_rect(wall, space, u0, u1, v0, v1)
            self.box(r, z0, z1, kind, colour)
            return r

        tops = [[0.35, 0.5, 0.65], [0.8, 0.8, 0.78], [0.25, 0.33, 0.45]]
        part(0.0, n, 0.0, deep, 0.71, 0.75, WOOD, rng.choice(tops) * rng.uniform(0.85, 1.1))
        frame = np.full(3, rng.uniform(0.3, 0.75))
        # a drawer pedestal or a panel leg at each end, a modesty panel at the back
        for u0 in (0.02, n - 0.44):
            if rng.random() < 0.5:
                part(u0, u0 + 0.42, 0.05, deep - 0.05, 0.0, 0.71, METAL, frame)
            else:
                edge = 0.02 if u0 < n / 2 else n - 0.05
                part(edge, edge + 0.03, 0.02, deep - 0.02, 0.0, 0.71, CASE, frame)
        part(0.05, n - 0.05, 0.02, 0.04, 0.3, 0.71, CASE, frame)
        # a monitor on its stand, a keyboard, papers and a pile of books on the top
        u = float(rng.uniform(0.35, 0.65)) * n
        w = float(rng.uniform(0.5, 0.65))
        part(u - 0.04, u + 0.04, 0.11, 0.19, 0.75, 0.93, METAL, np.full(3, 0.15))
        mon = part(
            u - w / 2,
            u + w / 2,
            0.13,
            0.18,
            0.93,
            0.93 + float(rng.uniform(0.3, 0.38)),
            CASE,
            np.full(3, 0.08),
        )
        on = float(rng.random() < 0.7)
        self.face(
            self.front(mon, wall, 0.006),
            0.95,
            1.21,
            SCREEN,
            np.full(3, 0.1),
            aux=on,
            tex0=float(rng.uniform(0, 100)),
        )
        part(u - 0.22, u + 0.22, deep - 0.33, deep - 0.17, 0.75, 0.775, CASE, np.full(3, 0.12))
        for _ in range(int(rng.integers(1, 4))):
            a, b = float(rng.uniform(0.05, n - 0.35)), float(rng.uniform(0.2, 0.5))
            part(
                a,
                a + 0.3,
                b,
                b + 0.22,
                0.75,
                0.75 + float(rng.uniform(0.005, 0.06)),
                CASE,
                np.full(3, 0.93),
            )
        if rng.random() < 0.6:
            a = 0.05 if rng.random() < 0.5 else n - 0.27
            part(
                a,
                a + 0.22,
                0.1,
                0.38,
                0.75,
                0.75 + float(rng.uniform(0.08, 0.25)),
                SHELF,
                rng.uniform(0.2, 0.7, 3),
            )
        # the chair, pulled out and turned a little
        cs, cw = self.local(
            wall, space, u + float(rng.uniform(-0.2, 0.2)), deep + float(rng.uniform(0.1, 0.4))
        )
        self.chair(self.f.point(cs, cw), float(rng.uniform(-np.pi, np.pi)))

    def table(self) -> None:
        """A small meeting table standing free, with chairs around it."""
        rng = self.rng
        a, b = float(rng.uniform(0.7, 1.2)), float(rng.uniform(0.7, 0.9))
        if self.s1 - self.s0 < a + 1.2 or self.w1 - self.w0 < b + 1.2:
            return
        for _ in range(30):
            s = float(rng.uniform(self.s0 + 0.6 + a / 2, self.s1 - 0.6 - a / 2))
            w = float(rng.uniform(self.w0 + 0.6 + b / 2, self.w1 - 0.6 - b / 2))
            r: Rect = (s - a / 2, s + a / 2, w - b / 2, w + b / 2)
            room: Rect = (r[0] - 0.55, r[1] + 0.55, r[2] - 0.55, r[3] + 0.55)
            if self.free(room, 0.0, 1.2):
                break
        else:
            return
        self.taken.append((room, 0.0, 1.2))
        self.box(r, 0.71, 0.75, WOOD, rng.uniform(0.3, 0.8) * np.array([0.75, 0.85, 0.95]))
        self.box((s - 0.04, s + 0.04, w - 0.04, w + 0.04), 0.0, 0.71, METAL, np.full(3, 0.2))
        for k in rng.permutation(4)[: int(rng.integers(2, 5))]:
            ds, dw = [(0.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)][k]
            c = self.f.point(s + ds * (a / 2 + 0.3), w + dw * (b / 2 + 0.3))
            out = ds * self.f.t + dw * self.f.out
            self.chair(c, float(np.arctan2(out[1], out[0])) + float(rng.uniform(-0.4, 0.4)))

    def bin(self) -> None:
        """A waste-paper basket by a wall."""
        r = self.spot(str(self.rng.choice(["back", "s0", "s1"])), 0.3, 0.3, 0.35)
        if r is not None:
            self.box(r, 0.0, 0.35, METAL, self.rng.uniform(0.1, 0.6, 3))

    def chair(self, c: np.ndarray, yaw: float) -> None:
        rng = self.rng
        fabric = rng.choice(
            [[0.15, 0.15, 0.15], [0.45, 0.25, 0.1], [0.1, 0.1, 0.45], [0.3, 0.35, 0.3]]
        )
        t = np.array([np.cos(yaw), np.sin(yaw)])
        n = np.array([-t[1], t[0]])

        def quad(a: float, b: float, off: float) -> np.ndarray:
            m = c + off * n
            return np.array(
                [
                    m + sa * a / 2 * t + sb * b / 2 * n
                    for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1))
                ]
            )

        self.b.box(
            quad(0.6, 0.6, 0.0), 0.02, 0.08, METAL, np.full(3, 0.1), self.own, light=self.light
        )
        self.b.box(
            quad(0.06, 0.06, 0.0), 0.08, 0.42, METAL, np.full(3, 0.2), self.own, light=self.light
        )
        self.b.box(quad(0.48, 0.46, 0.0), 0.42, 0.5, FABRIC, fabric, self.own, light=self.light)
        side = 1.0 if rng.random() < 0.5 else -1.0
        self.b.box(
            quad(0.46, 0.07, side * 0.24),
            0.55,
            float(rng.uniform(0.9, 1.15)),
            FABRIC,
            fabric * 0.9,
            self.own,
            light=self.light,
        )

    def plant(self) -> None:
        rng = self.rng
        if self.w1 - self.w0 < 0.6:
            return
        for _ in range(10):
            s = float(rng.choice([self.s0 + 0.3, self.s1 - 0.3]))
            w = float(rng.uniform(self.w0 + 0.3, self.w1 - 0.3))
            if self.free((s - 0.3, s + 0.3, w - 0.3, w + 0.3), 0.0, 1.7):
                break
        else:
            return
        self.taken.append(((s - 0.3, s + 0.3, w - 0.3, w + 0.3), 0.0, 1.7))
        c = self.f.point(s, w)
        ang = np.arange(8) * np.pi / 4 + np.pi / 8
        ring = np.column_stack([np.cos(ang), np.sin(ang)])
        self.b.box(
            c + 0.16 * ring, 0.0, 0.34, CASE, np.array([0.2, 0.35, 0.6]), self.own, light=self.light
        )
        h = float(rng.uniform(0.9, 1.7))
        self.b.box(
            c + float(rng.uniform(0.22, 0.32)) * ring,
            0.34,
            h,
            FOLIAGE,
            np.array([0.15, 0.45, 0.2]),
            self.own,
            light=self.light,
        )

    def wall_face(
        self, r: Rect, wall: str, z0: float, z1: float, kind: int, colour: np.ndarray, **kw: Any
    ) -> None:
        self.face(self.front(r, wall, 0.006 + 0.0), z0, z1, kind, colour, **kw)


def _room(
    b: _Builder,
    world: World,
    f: WallFrame,
    plan_room: Room,
    doors: tuple[Door, ...],
    room_c: np.ndarray,
    light: float,
) -> None:
    """The office ``plan_room``: its walls (the face of the wall to the corridor too, cut by
    its doors and their glazing), windows, lamps and furniture, one lighting zone; its
    apertures (each doorway with its glazing) and its corners. Furniture keeps out of each
    door's swing and of an aisle from each door across the room (where the robot walks)."""
    rng = _rng(f"{world.name}/{plan_room.id}")
    H = world.ceiling(plan_room)
    s0, s1, T, back = plan_room.x0, plan_room.x1, plan_room.wall, plan_room.depth
    own = b.owner("room", plan_room.id)
    b.zone = len(b.rooms) + 1
    first = len(b.rows)
    wall_c = np.clip(room_c * rng.uniform(0.95, 1.2) + rng.uniform(-0.06, 0.06, 3), 0.0, 1.0)
    b.wall_piece(f, s0, s1, back, 0.0, H, ROOM, wall_c, own, light=light)
    # the side walls start at the corridor's wall plane: they close the wall's thickness too,
    # which a ray grazing the doorway would otherwise run along to the next door
    b.add(f.point(s0, 1e-3), f.point(s0, back), 0.0, H, ROOM, wall_c * 0.95, own, light=light)
    b.add(f.point(s1, 1e-3), f.point(s1, back), 0.0, H, ROOM, wall_c * 0.95, own, light=light)
    s = s0  # the wall to the corridor, seen from the room, cut by the doors and their glazing
    glazing = [g for d in doors if (g := _glazed(d))]
    for door in doors:
        lo, hi = door.x - door.width / 2, door.x + door.width / 2
        for g0, g1, z in _wall_stretches(s, lo, glazing):
            b.wall_piece(f, g0, g1, T, z, H, ROOM, wall_c, own, light=light)
        b.wall_piece(f, lo, hi, T, door.height, H, ROOM, wall_c, own, light=light)
        s = hi
    for g0, g1, z in _wall_stretches(s, s1, glazing):
        b.wall_piece(f, g0, g1, T, z, H, ROOM, wall_c, own, light=light)
    room = _Room(b, f, own, s0, s1, T, back, rng, light)
    for door in doors:
        lo, hi = door.x - door.width / 2, door.x + door.width / 2
        leaf = (hi - lo) / door.leaves  # the swing and the aisle stay clear
        r = door.recess
        room.taken.append(
            ((lo - 0.6 * leaf - 0.15, hi + 0.6 * leaf + 0.15, r, r + leaf + 0.35), 0.0, H)
        )
        room.taken.append(((door.x - AISLE, door.x + AISLE, T, back - AISLE_END), 0.0, H))
    if len(doors) > 1:
        lane = lane_depth(plan_room, doors)
        room.taken.append(((doors[0].x, doors[-1].x, lane - AISLE, lane + AISLE), 0.0, H))
    # daylight through windows in the back wall (blinds part-lowered or up)
    daylight = 0.0
    drawn = int(rng.choice([0, 1, 1, 1, 2]))
    for _ in range(drawn if plan_room.windows is None else plan_room.windows):
        z0, z1 = float(rng.uniform(0.75, 1.0)), min(H - 0.2, float(rng.uniform(2.0, 2.3)))
        spot = room.on_wall("back", float(rng.uniform(0.9, 1.7)), z0, z1)
        if spot is None:
            continue
        blinds = float(rng.uniform(z0, z1)) if rng.random() < 0.5 else z1
        room.wall_face(
            spot,
            "back",
            z0,
            z1,
            OUTSIDE,
            np.full(3, 0.9),
            aux=blinds,
            tex0=float(rng.uniform(0, 100)),
        )
        sun = float(rng.uniform(0.7, 1.3))
        daylight += sun
        p = f.point((spot[0] + spot[1]) / 2, back - 0.3)
        b.lamps.append([p[0], p[1], 0.0, 0.0, sun, (z0 + z1) / 2, b.zone, 1.0])
    if plan_room.furnished:
        _furnish(room, rng, H)
    # ceiling lamps (sometimes off) and the floor
    inner = back - T
    n_lamps = 1 if inner < 2.5 else 2
    on = rng.random() < 0.85 or daylight == 0.0
    for i in range(n_lamps):
        p = f.point((s0 + s1) / 2, T + inner * (i + 0.5) / n_lamps)
        b.lamps.append([p[0], p[1], 1.2, 0.3, float(rng.uniform(0.8, 1.2)) * on, H, b.zone, 0.0])
    a, c = f.point(s0, 0.0), f.point(s1, back)
    floor_c = rng.choice(
        [[0.3, 0.33, 0.36], [0.45, 0.35, 0.3], [0.25, 0.4, 0.55], [0.4, 0.45, 0.5]]
    )
    ambient = 0.2 + 0.12 * min(daylight, 1.5) + float(rng.uniform(0.0, 0.1))
    b.rooms.append(
        [
            min(a[0], c[0]),
            max(a[0], c[0]),
            min(a[1], c[1]),
            max(a[1], c[1]),
            ambient,
            *(floor_c * rng.uniform(0.8, 1.2)),
            first,
            len(b.rows),
            H,
        ]
    )
    room_index = len(b.rooms) - 1
    for door in doors:  # the doorways (and glazing) the room is seen through from the corridor
        lo, hi = door.x - door.width / 2, door.x + door.width / 2
        g = _glazed(door)
        view = (min(lo, g[0]), max(hi, g[1])) if g else (lo, hi)
        pa, pb = f.point(view[0], 0.0), f.point(view[1], 0.0)
        b.apertures.append([pa[0], pa[1], pb[0], pb[1], f.out[0], f.out[1], room_index])
    for s_c, along in ((s0, f.t), (s1, -f.t)):  # where the side walls meet the back and front
        for w_c, into in ((back, -f.out), (T, f.out)):
            b.corners.append(
                Corner(f"corner-{plan_room.id}-{'back' if w_c == back else 'front'}-"
                       f"{'s0' if s_c == s0 else 's1'}", f.point(s_c, w_c), along, into)
            )  # fmt: skip
    b.zone = 0


def lane_depth(room: Room, doors: tuple[Door, ...]) -> float:
    """Depth (w) of the lane that joins the aisles of a room's doors, clear of every leaf's
    reach (kept free of furniture, ``AISLE`` either side)."""
    reach = max(d.recess + d.width / d.leaves for d in doors)
    return min(reach + LANE_CLEAR, room.depth - AISLE_END - 0.2)


def _furnish(room: _Room, rng: np.random.Generator, H: float) -> None:
    """Desks, bookshelves and cabinets against the walls, a table, a plant, a bin, and
    posters, pictures and a whiteboard on the walls."""
    b = room.b
    for _ in range(int(rng.integers(1, 3))):
        room.desk(str(rng.choice(["back", "s0", "s1"])))
    for _ in range(int(rng.integers(2, 5))):
        room.bookshelf(str(rng.choice(["back", "s0", "s1", "s0", "s1"])))
    for _ in range(int(rng.integers(1, 3))):
        room.cabinet(str(rng.choice(["back", "s0", "s1"])))
    if rng.random() < 0.6:
        room.table()
    if rng.random() < 0.6:
        room.plant()
    room.bin()
    for _ in range(int(rng.integers(2, 5))):
        wall = str(rng.choice(["back", "s0", "s1"]))
        kind = int(rng.integers(0, 3))
        width, height = [(0.5, 0.7), (0.6, 0.45), (1.2, 0.9)][kind]
        z0 = float(rng.uniform(1.0, 1.35))
        z1 = min(z0 + height, H - 0.05)
        spot = room.on_wall(wall, width * float(rng.uniform(0.8, 1.3)), z0, z1)
        if spot is None:
            continue
        paper = np.full(3, 0.95) if kind == 2 else rng.uniform(0.3, 0.95, 3)
        b.decals.append(_picture(rng, paper, kind != 1))
        room.wall_face(spot, wall, z0, z1, DECAL, paper, decal=len(b.decals) - 1)


def _distractor(b: _Builder, world: World, item: Distractor) -> None:
    own = b.owner("distractor", item.id, item.cls)
    colour = bgr(item.colour)
    if item.cls == "person":
        _person(b, item, colour, own)
        return
    if item.cls in ("equipment", "rug"):  # a trolley or a machine; a rug (its top is seen)
        c, yaw = np.array([item.x, item.y]), np.radians(item.facing)
        t, n = np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])
        corners = np.array([c + sa * item.width / 2 * t + sb * item.depth / 2 * n
                            for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1))])  # fmt: skip
        rug = item.cls == "rug"  # aux: a rug's top is carpet
        b.box(corners, 0.0, item.height, FABRIC if rug else METAL, colour, own, aux=float(rug))
        return
    f = wall_frame(world, item.side)
    s0, s1 = item.x - item.width / 2, item.x + item.width / 2
    if item.cls in WALL_MOUNTED:
        if item.cls == "window":
            sun = world.lighting.daylight * item.width * item.height
            b.wall_piece(f, s0, s1, -0.004, item.z0, item.z0 + item.height, WINDOW, colour, own,
                         aux=sun)  # fmt: skip
            if sun > 0:  # the daylight it lets in: a lamp of the corridor's zone before it
                p = f.point(item.x, -0.3)
                b.lamps.append([p[0], p[1], 0.0, 0.0, sun, item.z0 + item.height / 2, 0, 1.0])
            return
        b.decals.append(_picture(_rng(item.id), colour, item.cls != "picture", item.photo))
        b.wall_piece(
            f,
            s0,
            s1,
            -0.006,
            item.z0,
            item.z0 + item.height,
            DECAL,
            colour,
            own,
            decal=len(b.decals) - 1,
        )
        return
    kind = {"pillar": CONCRETE, "cabinet": METAL, "shelf": SHELF, "furniture": WOOD,
            "handrail": CASE}[item.cls]  # fmt: skip
    z0 = item.z0 if item.cls == "handrail" else 0.0
    height = world.corridor.height if item.cls == "pillar" else item.height
    d = item.depth
    corners = np.array([f.point(s0, 0.0), f.point(s0, -d), f.point(s1, -d), f.point(s1, 0.0)])
    b.box(corners, z0, z0 + height, kind, colour, own)


def _person(b: _Builder, item: Distractor, shirt: np.ndarray, own: int) -> None:
    """Legs, torso and head as stacked octagonal prisms (elliptical across the shoulders)."""
    rng = _rng(item.id)
    h = item.height
    c = np.array([item.x, item.y])
    yaw = np.radians(item.facing)
    ang = np.arange(8) * np.pi / 4 + np.pi / 8
    parts = (
        (0.0, 0.47 * h, 0.34 * item.width, rng.uniform(0.08, 0.3, 3)),  # trousers
        (0.47 * h, 0.82 * h, 0.5 * item.width, shirt),
        (0.86 * h, h, 0.22 * item.width, bgr(SKIN)),
    )
    for z0, z1, rad, colour in parts:
        across, along = rad, rad * 0.7
        pts = np.stack(
            [
                c[0] + across * np.sin(ang) * -np.sin(yaw) + along * np.cos(ang) * np.cos(yaw),
                c[1] + across * np.sin(ang) * np.cos(yaw) + along * np.cos(ang) * np.sin(yaw),
            ],
            axis=1,
        )
        b.box(pts, z0, z1, PERSON, np.asarray(colour, float), own)
