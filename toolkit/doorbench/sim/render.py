"""A fast 2.5-D ray caster for the omni camera.

The camera axis is vertical, so a pixel's ray is fixed by its bearing and elevation
(``camera.pixel_to_ray``), both precomputed once. Bearings are quantised into ``columns``
azimuth columns; per frame each column's 2-D ray is cast against the scene's floor-plan
segments, keeping the nearest hits up to the first floor-to-ceiling face, each with its height
range [z0, z1]. A pixel then takes the first hit whose range contains the height of its ray
there, ``mount + d * tan(elevation)``; if the ray leaves [0, H] first it sees the floor or the
ceiling where it meets them. Cabinets and people are not full height: above them the ray
goes on to what is behind. A room's faces are cast only in the columns that look through its
doorway (from the corridor nothing else of a room can be seen), so furnished rooms cost
little.

Each room is a lighting zone: its faces, floor and ceiling are lit by its own ceiling lamps
and the daylight of its windows (plus its ambient), the corridor's by the corridor's lamps.

Image formation: lamp lighting with distance falloff and a corridor gradient, ambient
occlusion near floor/wall junctions and under objects, lamp reflections on the floor,
vignetting, slight defocus blur, shot and read noise, the black catadioptric blind centre
and outer border. JPEG compression is the writer's (``RecordingWriter(jpeg_quality=...)``).
None of these numbers come from the papers: they are chosen so that frames look like an
indoor catadioptric camera's (Posada §4: noise, illumination effects).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import cv2
import numpy as np
from numba import njit

from doorbench.camera import Camera
from doorbench.records import Pose2D
from doorbench.sim import scene as sc
from doorbench.sim import textures as tx
from doorbench.sim.world import FLOOR_PATTERNS, World, bgr


@dataclass(frozen=True)
class RenderParams:
    """Image formation (simulator choices, not paper values)."""

    columns: int = 2048  # azimuth columns (0.18 deg; 0.6 px at the 186 px rim)
    max_hits: int = 24  # hits kept per column up to the first full-height face (rooms: clutter)
    exposure: float = 0.74
    exposure_jitter: float = 0.04  # frame-to-frame auto-exposure wander (relative)
    blur_sigma: float = 0.75  # px, slight defocus of the mirror image
    read_noise: float = 2.0  # DN (of 255)
    shot_noise: float = 0.45  # DN per sqrt(DN)
    vignetting: float = 0.35  # brightness lost at the outer border
    ao_strength: float = 0.45  # darkening at floor/wall junctions and under objects
    ao_range: float = 0.18  # m
    skirting_m: float = 0.08  # height of the skirting board along the corridor walls
    blind_level: float = 12.0  # DN of the blind centre (the camera's own dark reflection)
    texture_seed: int = 7  # the procedural textures (fixed: a world's look never changes)


def _noise_texture(seed: int, size: int = 512) -> np.ndarray:
    """Tileable value noise in [-0.5, 0.5], a few octaves (plaster, wood, concrete)."""
    rng = np.random.default_rng(seed)
    out = np.zeros((size, size), np.float32)
    for octave, amp in ((8, 0.5), (32, 0.3), (128, 0.2), (512, 0.12)):
        base = rng.random((octave, octave)).astype(np.float32)
        tiled = np.tile(base, (3, 3))
        big = cv2.resize(tiled, (3 * size, 3 * size), interpolation=cv2.INTER_CUBIC)
        out += amp * big[size : 2 * size, size : 2 * size]
    out -= out.mean()
    return (out / (2.2 * np.abs(out).max())).astype(np.float32)


NO_ATLAS = np.zeros((len(tx.SURFACES), 1, 1), np.float32)  # a world that uses none


class Pixels(NamedTuple):
    """The usable pixels: flat index into the image, azimuth column, tan(elevation)."""

    flat: np.ndarray
    column: np.ndarray
    tan_e: np.ndarray


class Eye(NamedTuple):
    """The camera's floor position and the floor-plan direction of each azimuth column."""

    x: float
    y: float
    cos: np.ndarray
    sin: np.ndarray


class Plan(NamedTuple):
    """The scene's segments on the floor plan: from (p0x, p0y) along (ex, ey); whether each
    is a floor-to-ceiling face."""

    p0x: np.ndarray
    p0y: np.ndarray
    ex: np.ndarray
    ey: np.ndarray
    full: np.ndarray


class Hits(NamedTuple):
    """Each column's hits (:func:`cast_columns`), nearest first, (columns, max_hits): the
    distance, the segment, the fraction along it, whether it is seen from behind; and the
    number of hits of each column."""

    distance: np.ndarray
    segment: np.ndarray
    along: np.ndarray
    back: np.ndarray
    n_hits: np.ndarray


class Faces(NamedTuple):
    """The scene's segments as the shader reads them (:class:`doorbench.sim.scene.Scene`'s
    arrays, with each segment's length and unit normal), and the decal images."""

    z0: np.ndarray
    z1: np.ndarray
    kind: np.ndarray
    colour: np.ndarray  # BGR
    light: np.ndarray
    tex0: np.ndarray
    length: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    solid: np.ndarray
    decal: np.ndarray
    knob: np.ndarray  # (n, 3): along the leaf, height, style (0 none)
    zone: np.ndarray
    aux: np.ndarray
    decals: np.ndarray  # (k, rows, cols, 3) BGR
    atlas: np.ndarray = NO_ATLAS  # the surface textures (doorbench.sim.textures.atlas)


class Lighting(NamedTuple):
    """Lamps (rows x, y, length, width, intensity, z) sorted by zone, zone z's being rows
    lo[z]:hi[z] (zone 0 the corridor, k + 1 room k); rooms (rows x0, x1, y0, y1 of the
    floor, ambient, floor BGR); the BGR colours of the corridor's floor and ceiling and of
    the rooms' floors."""

    lamps: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    rooms: np.ndarray
    floor: np.ndarray
    ceiling: np.ndarray
    room_floor: np.ndarray


class Look(NamedTuple):
    """The world's and the renderer's numbers the shader uses (floats only: numba passes
    such a record as cheaply as the numbers themselves)."""

    height: float  # corridor (and room) height, m
    mount: float  # camera height, m
    half_width: float  # of the corridor
    length: float  # of the corridor
    ambient: float  # the corridor's
    falloff: float  # lamp distance falloff, m
    gradient: float  # light lost along the corridor
    gloss: float  # of the corridor floor
    wall_texture: float
    floor_tile: float  # m
    ceiling_tile: float  # m
    room_light: float  # a room's floor and ceiling light factor
    ao: float  # ambient occlusion strength
    ao_range: float  # m
    exposure: float
    skirting: float  # m
    floor_pattern: float = 0.0  # index in world.FLOOR_PATTERNS: tiles, boards, across, terrazzo
    board_width: float = 0.14  # m
    brick: float = 0.0  # 1: the corridor's walls are painted brick
    grain: float = 0.0  # real wood grain on wooden faces, 0..1


@njit(cache=True, inline="always")
def _ray_hit(ox, oy, dx, dy, px, py, ex, ey, tmax):  # type: ignore[no-untyped-def]
    """Distance t and fraction u along the segment (px, py) + u (ex, ey) where the ray from
    (ox, oy) along (dx, dy) meets it, with the determinant; t = -1 for no hit before tmax."""
    denom = dx * ey - dy * ex
    if abs(denom) < 1e-12:
        return -1.0, 0.0, denom
    qx = px - ox
    qy = py - oy
    t = (qx * ey - qy * ex) / denom
    if t <= 1e-6 or t >= tmax:
        return -1.0, 0.0, denom
    u = (qx * dy - qy * dx) / denom
    if u < 0.0 or u > 1.0:
        return -1.0, 0.0, denom
    return t, u, denom


@njit(cache=True)
def cast_columns(eye, plan, base, rows, seen, hits):  # type: ignore[no-untyped-def]
    """Per column of the ``eye``: its nearest hits of the ``plan``'s segments (distance,
    segment, fraction along it, from behind), sorted, up to and including the first
    full-height face, written to ``hits`` (at most its width). ``base`` segments are always
    tried, a room's ``rows`` only in the columns that look through its doorway (``seen``).
    The records are unpacked once, before the column loop."""
    ox, oy, dcos, dsin = eye.x, eye.y, eye.cos, eye.sin
    p0x, p0y, ex, ey, full = plan.p0x, plan.p0y, plan.ex, plan.ey, plan.full
    hd, hs, hu, hb, hn = hits.distance, hits.segment, hits.along, hits.back, hits.n_hits
    ncol, max_hits = dcos.size, hd.shape[1]
    cand = np.empty(p0x.size, np.int64)
    for c in range(ncol):
        dx = dcos[c]
        dy = dsin[c]
        m = base.size
        cand[:m] = base
        for r in range(rows.shape[0]):
            if seen[r, c]:
                for j in range(rows[r, 0], rows[r, 1]):
                    cand[m] = j
                    m += 1
        dfull = 1e30
        jfull = -1
        ufull = 0.0
        bfull = False
        for q in range(m):
            j = cand[q]
            if not full[j]:
                continue
            t, u, denom = _ray_hit(ox, oy, dx, dy, p0x[j], p0y[j], ex[j], ey[j], dfull)
            if t < 0.0:
                continue
            dfull = t
            jfull = j
            ufull = u
            bfull = denom < 0.0
        n = 0
        for q in range(m):
            j = cand[q]
            if full[j]:
                continue
            t, u, denom = _ray_hit(ox, oy, dx, dy, p0x[j], p0y[j], ex[j], ey[j], dfull)
            if t < 0.0:
                continue
            if n < max_hits - 1:
                pos = n
                n += 1
            elif t < hd[c, n - 1]:
                pos = n - 1
            else:
                continue
            while pos > 0 and hd[c, pos - 1] > t:
                hd[c, pos] = hd[c, pos - 1]
                hs[c, pos] = hs[c, pos - 1]
                hu[c, pos] = hu[c, pos - 1]
                hb[c, pos] = hb[c, pos - 1]
                pos -= 1
            hd[c, pos] = t
            hs[c, pos] = j
            hu[c, pos] = u
            hb[c, pos] = denom < 0.0
        if jfull >= 0:
            hd[c, n] = dfull
            hs[c, n] = jfull
            hu[c, n] = ufull
            hb[c, n] = bfull
            n += 1
        hn[c] = n


@njit(cache=True)
def _tex(noise, a, b):  # type: ignore[no-untyped-def]
    return noise[int(np.floor(a)) & 511, int(np.floor(b)) & 511]


@njit(cache=True)
def _room_at(x, y, rooms):  # type: ignore[no-untyped-def]
    """Index of the room whose floor contains (x, y), -1 if none."""
    for k in range(rooms.shape[0]):
        if rooms[k, 0] <= x <= rooms[k, 1] and rooms[k, 2] <= y <= rooms[k, 3]:
            return k
    return -1


@njit(cache=True)
def ceiling_hit(ox, oy, h, te, dx, dy, look, rooms, here, last_zone):  # type: ignore[no-untyped-def]
    """Where a ray rising from the camera at (ox, oy, h), tan(elevation) ``te`` > 0, along
    (dx, dy), meets a ceiling, each zone's at its own height (the corridor's ``look.height``,
    room k's ``rooms[k, 10]``): first the camera's zone's (``here``, -1 the corridor), then,
    if the ray is under another zone there, that zone's; a ray past the last wall it meets
    (zone ``last_zone``, 0 the corridor) takes the ceiling of the zone that wall faces.
    Returns (ceiling height, distance, x, y, in the corridor, room index or -1)."""
    H = look.height
    hc = H if here < 0 else rooms[here, 10]
    dc = 0.0
    qx = ox
    qy = oy
    inside = False
    room = -1
    for _ in range(3):
        dc = (hc - h) / max(te, 1e-6)
        qx = ox + dc * dx
        qy = oy + dc * dy
        inside = abs(qy) <= look.half_width and qx >= 0.0 and qx <= look.length
        room = -1 if inside else _room_at(qx, qy, rooms)
        if not inside and room < 0:  # past the last wall
            room = last_zone - 1
            inside = room < 0
        hz = H if room < 0 else rooms[room, 10]
        if hz == hc:
            break
        hc = hz
    return hc, dc, qx, qy, inside, room


@njit(cache=True)
def _hash01(i, j):  # type: ignore[no-untyped-def]
    h = (i * 374761393 + j * 668265263) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    return (h & 0xFFFF) / 65535.0


@njit(cache=True)
def _lamp_light(px, py, pz, nx, ny, nz, lamps, lo, hi, fall):  # type: ignore[no-untyped-def]
    """Sum over the lamps lo..hi (one zone's) of intensity * max(cos, 0) / (1 + (r / falloff)^2)."""
    total = 0.0
    for m in range(lo, hi):
        lx = lamps[m, 0] - px
        ly = lamps[m, 1] - py
        lz = lamps[m, 5] - pz
        r = np.sqrt(lx * lx + ly * ly + lz * lz) + 1e-6
        cos = (nx * lx + ny * ly + nz * lz) / r
        if cos < 0.0:
            cos = 0.0
        total += lamps[m, 4] * (0.15 + 0.85 * cos) / (1.0 + (r / fall) ** 2)
    return total


# Surface kinds drawn by their own step (called only for the pixels that show them).


@njit(cache=True)
def _knob(along, z, knob_s, knob_z, style, cr, cg, cb, m):  # type: ignore[no-untyped-def]
    """A door leaf's knob, ``knob_s`` along the leaf and ``knob_z`` high: a lever on a
    rosette (style 1) or a round knob (2), metallic; (colour, brightness) at (along, z)."""
    if style > 0:
        du = along - knob_s
        dz = z - knob_z
        hit_knob = False
        if style == 1:  # lever on a rosette
            hit_knob = (du > -0.12 and du < 0.015 and abs(dz) < 0.011) or (
                du * du + dz * dz < 0.028 * 0.028
            )
        else:  # round knob
            hit_knob = du * du + dz * dz < 0.032 * 0.032
        if hit_knob:
            shine = 0.55 + 0.45 * (1.0 - abs(dz) / 0.032)
            cr = 0.78 * shine
            cg = 0.77 * shine
            cb = 0.74 * shine
            m = 1.0
    return cr, cg, cb, m


@njit(cache=True)
def _decal(image, u, z, z0, z1, back):  # type: ignore[no-untyped-def]
    """The decal ``image``'s pixel (red, green, blue) at fraction ``u`` along its face and
    height z, the face spanning z0..z1 (mirrored when seen from behind)."""
    rows = image.shape[0]
    cols = image.shape[1]
    rr = int((z1 - z) / (z1 - z0 + 1e-9) * rows)
    cc = int(u * cols)
    if back:
        cc = cols - 1 - cc
    rr = min(max(rr, 0), rows - 1)
    cc = min(max(cc, 0), cols - 1)
    return image[rr, cc, 2], image[rr, cc, 1], image[rr, cc, 0]


@njit(cache=True)
def _shelf(length, along, s, z, cr, cg, cb, noise):  # type: ignore[no-untyped-def]
    """A bookshelf ``length`` m wide: its frame and boards, and rows of books of random
    heights and greys; (colour, brightness) at ``along`` m and height z."""
    row = np.floor((z - 0.05) / 0.38)
    inrow = (z - 0.05) - 0.38 * row
    if along < 0.035 or along > length - 0.035 or length < 0.5 or inrow < 0.025:
        m = 1.0 + 0.05 * _tex(noise, s * 100.0, z * 100.0)
    else:
        book = int(np.floor(along / 0.032))
        hb_ = 0.22 + 0.12 * _hash01(book, int(row) + 11)
        if inrow > hb_:
            m = 0.35
        else:
            grey = 0.2 + 0.45 * _hash01(book * 3, int(row) + 5)
            cr = grey + 0.25 * (_hash01(book, int(row)) - 0.5)
            cg = grey + 0.2 * (_hash01(book + 3, int(row) * 7) - 0.5)
            cb = grey + 0.2 * (_hash01(book * 5, int(row) + 2) - 0.5)
            m = 0.85
    return cr, cg, cb, m


@njit(cache=True)
def _screen(u, z, z0, z1, tex0, aux, cr, cg, cb):  # type: ignore[no-untyped-def]
    """A monitor (on when ``aux`` >= 0.5): bezel, then a glowing desktop of windows and text
    lines; (colour, brightness, glows) at fraction ``u`` along it and height z."""
    m = 1.0
    emissive = False
    v01 = (z1 - z) / (z1 - z0 + 1e-9)
    if u < 0.04 or u > 0.96 or v01 < 0.05 or v01 > 0.95 or aux < 0.5:
        m = 1.0 if aux < 0.5 or u < 0.04 or u > 0.96 else 0.6
    else:
        emissive = True
        cell = int(tex0) + int(u * 3.0) * 7 + int(v01 * 2.0) * 13
        shade_ = 0.35 + 0.55 * _hash01(cell, 3)
        cr = shade_ * (0.6 + 0.4 * _hash01(cell, 5))
        cg = shade_ * (0.6 + 0.4 * _hash01(cell, 7))
        cb = shade_ * (0.7 + 0.3 * _hash01(cell, 9))
        line = v01 * 24.0
        if line - np.floor(line) < 0.45 and _hash01(int(line), cell) > 0.3:
            cr *= 0.35
            cg *= 0.35
            cb *= 0.35
    return cr, cg, cb, m, emissive


@njit(cache=True)
def _outside(u, s, z, z0, z1, length, tex0, aux, noise):  # type: ignore[no-untyped-def]
    """A room's window: its frame, venetian blinds above ``aux`` lit from behind, and the
    daylight view of buildings across the street (with their windows) and the sky;
    (colour, glows) at fraction ``u`` along it and height z."""
    emissive = False
    v01 = (z - z0) / (z1 - z0 + 1e-9)
    fu = 0.05 / (length + 1e-9)
    fv = 0.05 / (z1 - z0 + 1e-9)
    if u < fu or u > 1.0 - fu or v01 < fv or v01 > 1.0 - fv:
        cr = 0.85
        cg = 0.85
        cb = 0.85
    elif z > aux:  # venetian blinds, lit from behind
        slat = (z1 - z) / 0.05
        cr = 0.8
        cg = 0.78
        cb = 0.72
        if slat - np.floor(slat) < 0.18:
            emissive = True
            cr = 1.1
            cg = 1.1
            cb = 1.15
    else:
        emissive = True
        col = int(np.floor((s + tex0) / 0.22))
        roof = 0.25 + 0.5 * _hash01(col, 17)
        if v01 < roof:  # a building across the street, with its windows
            gx = (s + tex0) / 0.07
            gz = z / 0.09
            lit = gx - np.floor(gx) < 0.5 and gz - np.floor(gz) < 0.5
            base_ = 0.35 + 0.25 * _hash01(col, 19)
            cr = base_ * (1.3 if lit else 1.0)
            cg = base_ * (1.3 if lit else 1.0)
            cb = base_ * (1.45 if lit else 1.1)
        else:
            gl = 1.05 + 0.25 * v01 + 0.05 * _tex(noise, s * 40.0, z * 40.0)
            cr = 0.9 * gl
            cg = 0.95 * gl
            cb = 1.05 * gl
    return cr, cg, cb, emissive


@njit(cache=True)
def _window(u, s, z, z0, z1, length, cr, cg, cb, noise):  # type: ignore[no-untyped-def]
    """A corridor window: its frame and mullion, and glowing glass; (colour, brightness,
    glows) at fraction ``u`` along it and height z."""
    m = 1.0
    emissive = False
    v01 = (z - z0) / (z1 - z0 + 1e-9)
    fu = 0.05 / (length + 1e-9)
    fv = 0.05 / (z1 - z0 + 1e-9)
    if u < fu or u > 1.0 - fu or v01 < fv or v01 > 1.0 - fv or abs(u - 0.5) < fu * 0.5:
        m = 1.0
    else:
        emissive = True
        gl = 0.82 + 0.16 * v01 + 0.05 * _tex(noise, s * 40.0, z * 40.0)
        cr = 0.93 * gl
        cg = 0.95 * gl
        cb = 1.0 * gl
    return cr, cg, cb, m, emissive


@njit(cache=True)
def shade(px, eye, hits, faces, lighting, look, noise, out):  # type: ignore[no-untyped-def]
    """Colour (linear, 0..1+) of every usable pixel, written to ``out`` (flat BGR) at
    ``px.flat``: the face its ray meets first, else the floor below or the ceiling above.

    The records are unpacked once here, into the names the per-pixel loop reads: a record
    of arrays read inside the loop would cost reference counting at every pixel."""
    pix, pcol, ptan = px.flat, px.column, px.tan_e
    ox, oy, dcos, dsin = eye.x, eye.y, eye.cos, eye.sin
    hd, hs, hu, hb, hn = hits.distance, hits.segment, hits.along, hits.back, hits.n_hits
    z0, z1, kind, colour, light, tex0 = (
        faces.z0,
        faces.z1,
        faces.kind,
        faces.colour,
        faces.light,
        faces.tex0,
    )
    seglen, snx, sny, solid, decal, knob = (
        faces.length,
        faces.nx,
        faces.ny,
        faces.solid,
        faces.decal,
        faces.knob,
    )
    zone, aux, decals, atlas = faces.zone, faces.aux, faces.decals, faces.atlas
    lamps, lamp_lo, lamp_hi, rooms = lighting.lamps, lighting.lo, lighting.hi, lighting.rooms
    floor_c, ceil_c, roomfloor_c = lighting.floor, lighting.ceiling, lighting.room_floor
    H = look.height
    h = look.mount
    half = look.half_width
    length = look.length
    amb = look.ambient
    fall = look.falloff
    grad = look.gradient
    gloss = look.gloss
    wtex = look.wall_texture
    ftile = look.floor_tile
    ctile = look.ceiling_tile
    roomf = look.room_light
    ao = look.ao
    aor = look.ao_range
    expo = look.exposure
    skirt = look.skirting
    floorp = look.floor_pattern
    boardw = look.board_width
    brick = look.brick > 0.5
    grain = look.grain
    hmax = max(H, rooms[:, 10].max()) if rooms.shape[0] else H  # the highest ceiling
    here = _room_at(ox, oy, rooms)  # the camera's zone (-1 the corridor)
    for i in range(pix.size):
        c = pcol[i]
        te = ptan[i]
        dx = dcos[c]
        dy = dsin[c]
        n = hn[c]
        found = -1
        for k in range(n):
            z = h + hd[c, k] * te
            if z < 0.0 or z > hmax:
                break
            j = hs[c, k]
            if z >= z0[j] and z <= z1[j]:
                found = k
                break
        r = 0.0
        g = 0.0
        b = 0.0
        if found >= 0:
            k = found
            j = hs[c, k]
            d = hd[c, k]
            z = h + d * te
            px = ox + d * dx
            py = oy + d * dy
            along = hu[c, k] * seglen[j]
            s = tex0[j] + along
            kd = kind[j]
            zn = zone[j]
            a0 = amb if zn == 0 else rooms[zn - 1, 4]
            back = hb[c, k]
            nx = snx[j]
            ny = sny[j]
            if back:
                nx = -nx
                ny = -ny
            cr = colour[j, 2]
            cg = colour[j, 1]
            cb = colour[j, 0]
            m = 1.0
            emissive = False
            top = solid[j] and back
            if top:  # the top of a box seen from above (a rug's: carpet)
                m = 1.12 + 0.04 * _tex(noise, px * 150.0, py * 150.0)
                if kd == sc.FABRIC and aux[j] > 0.5:
                    m = tx.carpet_top(px, py, atlas)
                nx = 0.0
                ny = 0.0
            elif kd == sc.PLASTER or kd == sc.ROOM:
                m = 1.0 + wtex * 2.0 * (
                    _tex(noise, s * 170.0, z * 170.0)
                    + 0.6 * _tex(noise, s * 23.0 + 97.0, z * 23.0)
                    + 0.8 * _tex(noise, s * 2.1 + 31.0, z * 2.1 + 7.0)
                )
                if brick and kd == sc.PLASTER and zn == 0:  # painted brick
                    m *= tx.photo_surface(tx.BRICK, z, s, 0.45, atlas)
                if z < 0.5:  # scuffs low on the walls
                    m *= 1.0 - 0.12 * (1.0 - z / 0.5) * max(
                        0.0, _tex(noise, s * 6.0 + 211.0, z * 9.0)
                    )
                if kd == sc.PLASTER and z < skirt and z0[j] <= 0.0 and seglen[j] > 0.3:
                    cr = 0.42
                    cg = 0.40
                    cb = 0.38
                    m = 1.0 + 0.03 * _tex(noise, s * 200.0, z * 200.0)
            elif kd == sc.WOOD:
                m = (
                    0.93
                    + 0.22 * _tex(noise, s * 260.0, z * 9.0)
                    + 0.05 * _tex(noise, s * 90.0, z * 90.0)
                )
                if grain > 0.0:
                    m = tx.wood_face(s, z, grain, m, atlas)
                cr, cg, cb, m = _knob(along, z, knob[j, 0], knob[j, 1], knob[j, 2], cr, cg, cb, m)
            elif kd == sc.CASE:
                m = 1.0 + 0.03 * _tex(noise, s * 200.0, z * 200.0)
            elif kd == sc.CONCRETE:
                m = 1.0 + 0.12 * _tex(noise, s * 120.0, z * 120.0)
            elif kd == sc.PERSON:
                m = 0.9 + 0.2 * _tex(noise, s * 60.0 + tex0[j] * 50.0, z * 60.0)
            elif kd == sc.DECAL:
                cr, cg, cb = _decal(decals[decal[j]], hu[c, k], z, z0[j], z1[j], back)
            elif kd == sc.METAL:
                seam = along - 0.45 * np.floor(along / 0.45)
                m = 1.0 + 0.02 * _tex(noise, s * 200.0, z * 200.0)
                if seam < 0.008 or (seam > 0.39 and seam < 0.41 and z > 0.95 and z < 1.12):
                    m = 0.55
            elif kd == sc.SHELF:
                cr, cg, cb, m = _shelf(seglen[j], along, s, z, cr, cg, cb, noise)
            elif kd == sc.FABRIC:
                m = 0.92 + 0.16 * _tex(noise, s * 300.0, z * 300.0)
            elif kd == sc.FOLIAGE:  # leaves: light and dark blotches a few cm across
                v = _tex(noise, s * 45.0 + tex0[j] * 7.0, z * 45.0) + 0.5 * _tex(
                    noise, s * 130.0 + 17.0, z * 130.0
                )
                m = 0.35 + 2.2 * max(v + 0.1, 0.0)
                cg = colour[j, 1] * (0.8 + 0.6 * _tex(noise, s * 20.0 + 5.0, z * 20.0))
            elif kd == sc.SCREEN:
                cr, cg, cb, m, emissive = _screen(
                    hu[c, k], z, z0[j], z1[j], tex0[j], aux[j], cr, cg, cb
                )
            elif kd == sc.OUTSIDE:
                cr, cg, cb, emissive = _outside(
                    hu[c, k], s, z, z0[j], z1[j], seglen[j], tex0[j], aux[j], noise
                )
            elif kd == sc.WINDOW:
                cr, cg, cb, m, emissive = _window(
                    hu[c, k], s, z, z0[j], z1[j], seglen[j], cr, cg, cb, noise
                )
                if emissive and aux[j] > 0.0:  # sunlit: over-exposed glass
                    m = 1.0 + 1.5 * aux[j]
            if emissive:
                lt = 1.0
            else:
                llo = lamp_lo[zn]
                lhi = lamp_hi[zn]
                if top:
                    lt = a0 + _lamp_light(px, py, z1[j], 0.0, 0.0, 1.0, lamps, llo, lhi, fall)
                else:
                    lt = a0 + _lamp_light(px, py, z, nx, ny, 0.0, lamps, llo, lhi, fall)
                lt *= 1.0 - grad * px / length
                lt *= light[j]
                if z0[j] <= 0.01 and not top:
                    lt *= 1.0 - ao * np.exp(-z / aor)
                if z1[j] >= H - 0.01:
                    lt *= 1.0 - 0.5 * ao * np.exp(-(H - z) / aor)
            r = cr * m * lt
            g = cg * m * lt
            b = cb * m * lt
        elif te < 0.0:  # floor
            df = -h / te
            fx = ox + df * dx
            fy = oy + df * dy
            inside = abs(fy) <= half and fx >= 0.0 and fx <= length
            room = -1 if inside else _room_at(fx, fy, rooms)
            zn = room + 1
            a0 = amb
            if inside:
                ti = int(np.floor(fx / ftile))
                tj = int(np.floor(fy / ftile))
                m = 0.96 + 0.08 * _hash01(ti, tj) + 0.1 * _tex(noise, fx * 60.0, fy * 60.0)
                gx = fx / ftile - ti
                gy = fy / ftile - tj
                gl = min(min(gx, 1.0 - gx), min(gy, 1.0 - gy)) * ftile
                foot = 0.0035 * df
                if gl < max(0.003, 0.5 * foot):
                    m *= 1.0 - 0.2 * min(1.0, 0.006 / max(foot, 0.006))
                if floorp == 3.0:  # terrazzo: the slabs' aggregate
                    m *= tx.photo_surface(tx.GRAVEL, fy, fx, 0.5, atlas)
                elif floorp > 0.0:  # floorboards (along the corridor, or across it)
                    m = tx.board_floor(fx, fy, floorp == 2.0, boardw, atlas)
                cr = floor_c[2]
                cg = floor_c[1]
                cb = floor_c[0]
                lf = 1.0
            else:  # rooms: parquet, planks 0.9 x 0.12 m in staggered rows, each its own shade
                m = 0.9 + 0.25 * _tex(noise, fx * 400.0, fy * 8.0)
                row = np.floor(fy / 0.12)
                along = fx / 0.9 + 0.37 * row
                if fy / 0.12 - row < 0.08 or along - np.floor(along) < 0.012:
                    m *= 0.6
                m *= 0.75 + 0.5 * _hash01(int(np.floor(along)), int(row))
                cr = roomfloor_c[2]
                cg = roomfloor_c[1]
                cb = roomfloor_c[0]
                if room >= 0:
                    cb = rooms[room, 5]
                    cg = rooms[room, 6]
                    cr = rooms[room, 7]
                    a0 = rooms[room, 4]
                lf = roomf
            lt = a0 * lf
            if inside or room >= 0:
                lt += (
                    _lamp_light(fx, fy, 0.0, 0.0, 0.0, 1.0, lamps, lamp_lo[zn], lamp_hi[zn], fall)
                    * lf
                )
            lt *= 1.0 - grad * fx / length
            for k in range(n):  # contact shadows: darker near what stands on the floor
                if hd[c, k] > df and z0[hs[c, k]] <= 0.01:
                    lt *= 1.0 - ao * np.exp(-(hd[c, k] - df) / aor)
                    break
            r = cr * m * lt
            g = cg * m * lt
            b = cb * m * lt
            if inside and gloss > 0.0 and n > 0:  # lamps mirrored in the floor
                dm = df + H / (-te)
                if dm < hd[c, n - 1]:
                    qx = ox + dm * dx
                    qy = oy + dm * dy
                    for mm in range(lamp_lo[0], lamp_hi[0]):
                        ax = abs(qx - lamps[mm, 0]) - lamps[mm, 2] / 2
                        ay = abs(qy - lamps[mm, 1]) - lamps[mm, 3] / 2
                        wgt = max(0.0, 1.0 - max(ax, 0.0) / 0.35) * max(
                            0.0, 1.0 - max(ay, 0.0) / 0.2
                        )
                        if wgt > 0.0:
                            add = gloss * wgt * lamps[mm, 4] / (1.0 + df * 0.3)
                            r += add
                            g += add
                            b += add
        else:  # ceiling, each zone's at its height
            last = zone[hs[c, n - 1]] if n > 0 else 0
            hc, dc, qx, qy, inside, room = ceiling_hit(
                ox, oy, h, te, dx, dy, look, rooms, here, last
            )
            zn = room + 1
            m = 1.0 + 0.05 * _tex(noise, qx * 80.0, qy * 80.0)
            if inside:
                gx = qx / ctile - np.floor(qx / ctile)
                gy = qy / ctile - np.floor(qy / ctile)
                gl = min(min(gx, 1.0 - gx), min(gy, 1.0 - gy)) * ctile
                if gl < 0.012:
                    m *= 0.86
            lt = 0.9 * (amb if room < 0 else rooms[room, 4])
            if inside or room >= 0:
                for mm in range(lamp_lo[zn], lamp_hi[zn]):
                    ax = abs(qx - lamps[mm, 0])
                    ay = abs(qy - lamps[mm, 1])
                    if ax < lamps[mm, 2] / 2 and ay < lamps[mm, 3] / 2:  # a panel (on or off)
                        lt = max(1.6 * lamps[mm, 4] / expo, 0.5)
                        m = 1.0
                        break
                    rr2 = ax * ax + ay * ay + (hc - lamps[mm, 5]) ** 2
                    lt += 0.35 * lamps[mm, 4] / (1.0 + rr2 / (fall * fall))
            if not inside:
                lt *= roomf
            lt *= 1.0 - grad * qx / length
            r = ceil_c[2] * m * lt
            g = ceil_c[1] * m * lt
            b = ceil_c[0] * m * lt
        o = pix[i] * 3
        out[o] = b * expo
        out[o + 1] = g * expo
        out[o + 2] = r * expo


def _atlas(world: World) -> np.ndarray:
    """The surface textures the world's surfaces use (none: a 1-pixel stand-in)."""
    w = world.surfaces
    used = {
        "wood": w.grain > 0 or w.floor_pattern in ("boards", "boards-across"),
        "carpet": any(d.cls == "rug" for d in world.distractors),
        "brick": w.wall_pattern == "brick",
        "gravel": w.floor_pattern == "terrazzo",
    }
    names = tuple(n for n in tx.SURFACES if used[n])
    return tx.atlas(names) if names else NO_ATLAS


class Renderer:
    """Renders omni frames of one world for one camera (tables built once)."""

    def __init__(self, world: World, camera: Camera, params: RenderParams = RenderParams()):
        self.world = world
        self.camera = camera
        self.params = params
        self.scene = sc.compile_scene(world)
        s = self.scene
        e = s.p1 - s.p0
        self._plan = Plan(
            np.ascontiguousarray(s.p0[:, 0]),
            np.ascontiguousarray(s.p0[:, 1]),
            np.ascontiguousarray(e[:, 0]),
            np.ascontiguousarray(e[:, 1]),
            s.full,
        )
        self._len = np.hypot(e[:, 0], e[:, 1])
        self._nx = -e[:, 1] / np.maximum(self._len, 1e-12)
        self._ny = e[:, 0] / np.maximum(self._len, 1e-12)
        # per pixel: column and tan(elevation), for the usable annulus only
        rays = camera.pixel_to_ray(camera.pixel_grid())
        bearing = np.arctan2(rays[..., 1], rays[..., 0])
        tan_e = rays[..., 2] / np.hypot(rays[..., 0], rays[..., 1])
        usable = camera.usable_mask()
        ncol = params.columns
        col = np.floor((bearing + np.pi) / (2 * np.pi) * ncol).astype(np.int64) % ncol
        self._pix = np.flatnonzero(usable.ravel()).astype(np.int64)
        self._pcol = col.ravel()[self._pix]
        self._ptan = tan_e.ravel()[self._pix].astype(np.float64)
        self._col_bearing = -np.pi + (np.arange(ncol) + 0.5) * 2 * np.pi / ncol
        g = camera.pixel_grid()
        rad = camera.radius_of(g) / camera.radius
        self._vignette = (1.0 - params.vignetting * np.clip(rad, 0, 1) ** 2.5).astype(np.float32)
        self._usable = usable
        self._blind = camera.radius_of(g) < camera.blind_radius
        self._noise = _noise_texture(params.texture_seed)
        H = world.corridor.height
        corridor = [
            [lp.x, lp.y, lp.length, lp.width, lp.intensity, H, 0, 0] for lp in world.lamps()
        ]
        lamps = np.array(corridor + s.lamps.tolist(), float).reshape(-1, 8)
        lamps = lamps[np.argsort(lamps[:, 6], kind="stable")]  # by zone: each zone a slice
        zones = np.arange(len(s.rooms) + 1)
        self._lamps = np.ascontiguousarray(lamps[:, :6])
        self._lamp_lo = np.searchsorted(lamps[:, 6], zones, "left").astype(np.int64)
        self._lamp_hi = np.searchsorted(lamps[:, 6], zones, "right").astype(np.int64)
        # rooms are cast only through their doorways; everything else always
        self._rows = s.rooms[:, 8:10].astype(np.int64)
        in_room = np.zeros(len(s.p0), bool)
        for a, b in self._rows:
            in_room[a:b] = True
        self._base = np.flatnonzero(~in_room).astype(np.int64)
        w, li = world.surfaces, world.lighting
        self._look = Look(
            *map(float, (
                world.corridor.height, camera.mount_height_m, world.corridor.width / 2,
                world.corridor.length, li.ambient, li.falloff, li.gradient, w.floor_gloss,
                w.wall_texture, w.floor_tile, w.ceiling_tile, li.room, params.ao_strength,
                params.ao_range, params.exposure, params.skirting_m,
                FLOOR_PATTERNS.index(w.floor_pattern), w.board_width, w.wall_pattern == "brick",
                w.grain,
            ))
        )  # fmt: skip
        self._pixels = Pixels(self._pix, self._pcol, self._ptan)
        self._faces = Faces(
            s.z0, s.z1, s.kind, s.colour, s.light, s.tex0, self._len, self._nx, self._ny,
            s.solid, s.decal, s.knob, s.zone, s.aux, s.decals, _atlas(world),
        )  # fmt: skip
        self._lighting = Lighting(
            self._lamps, self._lamp_lo, self._lamp_hi, np.ascontiguousarray(s.rooms),
            bgr(w.floor), bgr(w.ceiling), bgr(w.room_floor),
        )  # fmt: skip

    def cast(self, pose: Pose2D) -> tuple[np.ndarray, ...]:
        """Column hits for a pose: (distances, segments, fraction along, from behind, counts)."""
        ncol, k = self.params.columns, self.params.max_hits
        ang = pose.theta + self._col_bearing
        hits = Hits(
            np.zeros((ncol, k)),
            np.zeros((ncol, k), np.int64),
            np.zeros((ncol, k)),
            np.zeros((ncol, k), np.bool_),
            np.zeros(ncol, np.int64),
        )
        eye = Eye(pose.x, pose.y, np.cos(ang), np.sin(ang))
        cast_columns(eye, self._plan, self._base, self._rows, self._seen(pose, ang), hits)
        hd, hs, hu, hb, hn = hits
        return hd, hs, hu, hb, hn, ang

    def _seen(self, pose: Pose2D, ang: np.ndarray) -> np.ndarray:
        """(rooms, columns): does the column look through one of the room's doorways? A camera
        inside a room sees all of it and nothing of the rooms behind the same wall (a line
        crosses that wall's plane once); a camera behind a wall's plane but in no room of it
        (outside the plan) sees those rooms in every column."""
        ap = self.scene.apertures
        seen = np.zeros((len(self.scene.rooms), ang.size), np.bool_)
        o = np.array([pose.x, pose.y])
        here = _room_at(pose.x, pose.y, self.scene.rooms)
        for ax, ay, bx, by, nx, ny, r in ap:
            if (o - (ax, ay)) @ (nx, ny) > -0.02:
                seen[int(r)] = here < 0 or here == int(r)
                continue
            a0 = np.arctan2(ay - o[1], ax - o[0])
            width = np.remainder(np.arctan2(by - o[1], bx - o[0]) - a0, 2 * np.pi)
            if width > np.pi:  # the doorway spans clockwise from a to b
                a0, width = a0 + width, 2 * np.pi - width
            pad = 4 * np.pi / ang.size  # two columns either side
            seen[int(r)] |= np.remainder(ang - a0 + pad, 2 * np.pi) <= width + 2 * pad
        if here >= 0:
            seen[here] = True
        return seen

    def radiance(self, pose: Pose2D) -> np.ndarray:
        """Noise-free linear image (h, w, 3) float32, 0..1+, black outside the annulus."""
        hd, hs, hu, hb, hn, ang = self.cast(pose)
        cam = self.camera
        out = np.zeros(cam.height * cam.width * 3, np.float32)
        eye = Eye(pose.x, pose.y, np.cos(ang), np.sin(ang))
        hits = Hits(hd, hs, hu, hb, hn)
        shade(self._pixels, eye, hits, self._faces, self._lighting, self._look, self._noise, out)
        return out.reshape(cam.height, cam.width, 3)

    def render(self, pose: Pose2D, rng: np.random.Generator) -> np.ndarray:
        """A BGR uint8 frame as the camera records it (before JPEG)."""
        p = self.params
        gain = 255.0 * (1.0 + p.exposure_jitter * float(rng.standard_normal()))  # auto exposure
        img: np.ndarray = self.radiance(pose) * self._vignette[..., None] * gain
        if p.blur_sigma > 0:
            img = cv2.GaussianBlur(img, (0, 0), p.blur_sigma)
        noise = rng.standard_normal(img.shape, dtype=np.float32)
        img += noise * (p.read_noise + p.shot_noise * np.sqrt(np.clip(img, 0, None)))
        img[~self._usable] = 0.0
        img[self._blind] = p.blind_level + 2.0 * noise[self._blind]
        return np.clip(img + 0.5, 0, 255).astype(np.uint8)
