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
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from doorbench.sim.world import WALL_MOUNTED, Distractor, Door, World, bgr

# surface kinds (shading in render.py)
PLASTER, WOOD, CASE, DECAL, WINDOW, PERSON, METAL, SHELF, ROOM, CONCRETE = range(10)
KNOB_STYLE = {"none": 0, "lever": 1, "round": 2}
DECAL_SHAPE = (64, 48)  # rows (down the decal), columns
SKIN = "#c99a7a"
ARCHITRAVE_OFFSET = 0.008  # m in front of the wall (a proud case)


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
    """World points of one door (posts ordered by x) used by the labels."""

    door: Door
    owner: int
    frame: WallFrame
    lo: float  # s of the opening's edges
    hi: float

    def opening_edge(self, k: int, w: float = 0.0) -> np.ndarray:
        return self.frame.point(self.lo if k == 0 else self.hi, w)

    def outer_edge(self, k: int) -> np.ndarray:
        cw = self.door.case_width
        return self.frame.point(self.lo - cw if k == 0 else self.hi + cw, 0.0)

    @property
    def centre(self) -> np.ndarray:
        return self.frame.point((self.lo + self.hi) / 2, 0.0)


@dataclass
class Scene:
    """Segment arrays (one row per vertical face) and the objects they belong to."""

    p0: np.ndarray  # (n, 2)
    p1: np.ndarray
    z0: np.ndarray
    z1: np.ndarray
    kind: np.ndarray  # int32
    colour: np.ndarray  # (n, 3) BGR 0..1
    light: np.ndarray  # lighting factor (rooms are darker)
    owner: np.ndarray  # int32 index into owners
    tex0: np.ndarray  # texture coordinate of p0 along the wall
    decal: np.ndarray  # int32 index into decals, -1
    knob: np.ndarray  # (n, 3): s from p0, z, style (0 none)
    owners: list[Owner]
    doors: list[DoorGeometry]
    solid: np.ndarray  # bool: a face of a box (hit from behind = its top seen from above)
    decals: np.ndarray  # (k, rows, cols, 3) BGR 0..1
    height: float

    @property
    def full(self) -> np.ndarray:
        """Faces from floor to ceiling: nothing behind them is seen."""
        return (self.z0 <= 0.0) & (self.z1 >= self.height)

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
    ) -> None:
        self.rows.append((p0, p1, z0, z1, kind, colour, light, owner, tex0, decal, knob, solid))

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
    ) -> None:
        """A prism; corners are put clockwise so the front (left) side of each face is outside."""
        x, y = corners[:, 0], corners[:, 1]
        if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0:
            corners = corners[::-1]
        for i in range(len(corners)):
            a, b = corners[i], corners[(i + 1) % len(corners)]
            self.add(a, b, z0, z1, kind, colour, owner, tex0=float(i), light=light, solid=True)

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
        )


def _picture(rng: np.random.Generator, frame_colour: np.ndarray, poster: bool) -> np.ndarray:
    """A small procedural picture (landscape in a frame) or poster (blocks and text lines)."""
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
    """Segments of the corridor walls, doors (with rooms behind) and distractors."""
    b = _Builder(world)
    H = world.corridor.height
    wall_c, room_c = bgr(world.surfaces.wall), bgr(world.surfaces.room_wall)
    room_light = world.lighting.room
    walls = {side: b.owner("wall", side) for side in ("left", "right", "start", "end")}
    doors: list[DoorGeometry] = []
    for side in ("left", "right"):
        f = wall_frame(world, side)
        cuts = sorted(
            (d.x - d.width / 2, d.x + d.width / 2, d) for d in world.doors if d.side == side
        )
        s = 0.0
        for lo, hi, door in cuts:
            b.wall_piece(f, s, lo, 0.0, 0.0, H, PLASTER, wall_c, walls[side])
            b.wall_piece(f, lo, hi, 0.0, door.height, H, PLASTER, wall_c, walls[side])
            s = hi
            doors.append(_door(b, world, f, door, lo, hi, wall_c, room_c, room_light))
        b.wall_piece(f, s, world.corridor.length, 0.0, 0.0, H, PLASTER, wall_c, walls[side])
    half = world.corridor.width / 2
    for side in ("start", "end"):
        b.wall_piece(
            wall_frame(world, side), -half, half, 0.0, 0.0, H, PLASTER, wall_c, walls[side]
        )
    for item in world.distractors:
        _distractor(b, world, item)
    return b.scene(doors)


def _door(
    b: _Builder,
    world: World,
    f: WallFrame,
    door: Door,
    lo: float,
    hi: float,
    wall_c: np.ndarray,
    room_c: np.ndarray,
    room_light: float,
) -> DoorGeometry:
    H, cw, r, h = world.corridor.height, door.case_width, door.recess, door.height
    case_c = bgr(door.case_colour)
    own = b.owner("door", door.id)
    lintel_double = door.lintel_edges == "double"
    top = h + (cw if lintel_double else 0.0)
    front = -ARCHITRAVE_OFFSET
    for k, (s_edge, outward) in enumerate(((lo, -1.0), (hi, 1.0))):
        double = door.post_edges[k] == "double"
        if double:
            s_out = s_edge + outward * cw
            b.wall_piece(
                f, min(s_edge, s_out), max(s_edge, s_out), front, 0.0, top, CASE, case_c, own
            )
            # the architrave's side face (it stands proud of the wall)
            b.add(f.point(s_out, front), f.point(s_out, 0.0), 0.0, top, CASE, case_c * 0.8, own)
        if r > 0:
            b.add(
                f.point(s_edge, 0.0),
                f.point(s_edge, r),
                0.0,
                h,
                CASE if double else PLASTER,
                case_c if double else wall_c * 0.92,
                own,
            )
    if lintel_double:
        b.wall_piece(f, lo - cw, hi + cw, front, h, top, CASE, case_c, own)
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
    # the room behind: darker walls, a window, furniture
    rng = _rng(door.id)
    room_w = max(door.width + 1.6, 2.6)
    s0, s1 = door.x - room_w / 2, door.x + room_w / 2
    back = r + door.room_depth
    room = b.owner("room", door.id)
    b.wall_piece(f, s0, s1, back, 0.0, H, ROOM, room_c, room, light=room_light)
    b.add(f.point(s0, r), f.point(s0, back), 0.0, H, ROOM, room_c * 0.95, room, light=room_light)
    b.add(f.point(s1, r), f.point(s1, back), 0.0, H, ROOM, room_c * 0.95, room, light=room_light)
    wx = float(rng.uniform(s0 + 0.4, s1 - 1.6))
    b.wall_piece(f, wx, wx + 1.2, back - 0.01, 0.9, 2.1, WINDOW, np.full(3, 0.85), room)
    for _ in range(int(rng.integers(2, 4))):
        w_, d_ = rng.uniform(0.4, 1.2), rng.uniform(0.4, 0.8)
        cs = float(rng.uniform(s0 + 0.1 + w_ / 2, s1 - 0.1 - w_ / 2))
        cd = float(rng.uniform(r + 0.9, back - d_ / 2 - 0.05))
        corners = np.array(
            [
                f.point(cs + u * w_ / 2, cd + v * d_ / 2)
                for u, v in ((-1, -1), (1, -1), (1, 1), (-1, 1))
            ]
        )
        b.box(
            corners,
            0.0,
            float(rng.uniform(0.5, 1.9)),
            int(rng.choice([METAL, SHELF, ROOM])),
            rng.uniform(0.2, 0.6, 3),
            room,
            light=room_light,
        )
    return DoorGeometry(door, own, f, lo, hi)


def _distractor(b: _Builder, world: World, item: Distractor) -> None:
    own = b.owner("distractor", item.id, item.cls)
    colour = bgr(item.colour)
    if item.cls == "person":
        _person(b, item, colour, own)
        return
    f = wall_frame(world, item.side)
    s0, s1 = item.x - item.width / 2, item.x + item.width / 2
    if item.cls in WALL_MOUNTED:
        if item.cls == "window":
            b.wall_piece(f, s0, s1, -0.004, item.z0, item.z0 + item.height, WINDOW, colour, own)
            return
        b.decals.append(_picture(_rng(item.id), colour, item.cls == "poster"))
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
    kind = {"pillar": CONCRETE, "cabinet": METAL, "shelf": SHELF}[item.cls]
    height = world.corridor.height if item.cls == "pillar" else item.height
    d = item.depth
    corners = np.array([f.point(s0, 0.0), f.point(s0, -d), f.point(s1, -d), f.point(s1, 0.0)])
    b.box(corners, 0.0, height, kind, colour, own)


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
