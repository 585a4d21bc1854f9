"""A fast 2.5-D ray caster for the omni camera.

The camera axis is vertical, so a pixel's ray is fixed by its bearing and elevation
(``camera.pixel_to_ray``), both precomputed once. Bearings are quantised into ``columns``
azimuth columns; per frame each column's 2-D ray is cast against the scene's floor-plan
segments, keeping the nearest hits up to the first floor-to-ceiling face, each with its height
range [z0, z1]. A pixel then takes the first hit whose range contains the height of its ray
there, ``mount + d * tan(elevation)``; if the ray leaves [0, H] first it sees the floor or the
ceiling where it meets them. Cabinets and people are not full height: above them the ray
goes on to what is behind.

Image formation: lamp lighting with distance falloff and a corridor gradient, ambient
occlusion near floor/wall junctions and under objects, lamp reflections on the floor,
vignetting, slight defocus blur, shot and read noise, the black catadioptric blind centre
and outer border. JPEG compression is the writer's (``RecordingWriter(jpeg_quality=...)``).
None of these numbers come from the papers: they are chosen so that frames look like an
indoor catadioptric camera's (Posada §4: noise, illumination effects).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numba import njit

from doorbench.camera import OmniCamera
from doorbench.records import Pose2D
from doorbench.sim import scene as sc
from doorbench.sim.world import World, bgr


@dataclass(frozen=True)
class RenderParams:
    """Image formation (simulator choices, not paper values)."""

    columns: int = 2048  # azimuth columns (0.18 deg; 0.6 px at the 186 px rim)
    max_hits: int = 14  # hits kept per column up to the first full-height face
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


@njit(cache=True)
def cast_columns(ox, oy, dcos, dsin, p0x, p0y, ex, ey, full, max_hits, hd, hs, hu, hb, hn):  # type: ignore[no-untyped-def]
    """Per column: nearest hits (distance, segment, fraction along it, from behind), sorted,
    up to and including the first full-height face."""
    ncol = dcos.size
    nseg = p0x.size
    for c in range(ncol):
        dx = dcos[c]
        dy = dsin[c]
        dfull = 1e30
        jfull = -1
        ufull = 0.0
        bfull = False
        for j in range(nseg):
            if not full[j]:
                continue
            denom = dx * ey[j] - dy * ex[j]
            if abs(denom) < 1e-12:
                continue
            qx = p0x[j] - ox
            qy = p0y[j] - oy
            t = (qx * ey[j] - qy * ex[j]) / denom
            if t <= 1e-6 or t >= dfull:
                continue
            u = (qx * dy - qy * dx) / denom
            if u < 0.0 or u > 1.0:
                continue
            dfull = t
            jfull = j
            ufull = u
            bfull = denom < 0.0
        n = 0
        for j in range(nseg):
            if full[j]:
                continue
            denom = dx * ey[j] - dy * ex[j]
            if abs(denom) < 1e-12:
                continue
            qx = p0x[j] - ox
            qy = p0y[j] - oy
            t = (qx * ey[j] - qy * ex[j]) / denom
            if t <= 1e-6 or t >= dfull:
                continue
            u = (qx * dy - qy * dx) / denom
            if u < 0.0 or u > 1.0:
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
def _hash01(i, j):  # type: ignore[no-untyped-def]
    h = (i * 374761393 + j * 668265263) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    return (h & 0xFFFF) / 65535.0


@njit(cache=True)
def _lamp_light(px, py, pz, nx, ny, nz, lamps, fall):  # type: ignore[no-untyped-def]
    """Sum over lamps of intensity * max(cos, 0) / (1 + (r / falloff)^2)."""
    total = 0.0
    for m in range(lamps.shape[0]):
        lx = lamps[m, 0] - px
        ly = lamps[m, 1] - py
        lz = lamps[m, 5] - pz
        r = np.sqrt(lx * lx + ly * ly + lz * lz) + 1e-6
        cos = (nx * lx + ny * ly + nz * lz) / r
        if cos < 0.0:
            cos = 0.0
        total += lamps[m, 4] * (0.15 + 0.85 * cos) / (1.0 + (r / fall) ** 2)
    return total


@njit(cache=True)
def shade(
    pix,
    pcol,
    ptan,
    ox,
    oy,
    dcos,
    dsin,
    hd,
    hs,
    hu,
    hb,
    hn,
    z0,
    z1,
    kind,
    colour,  # type: ignore[no-untyped-def]
    light,
    tex0,
    seglen,
    snx,
    sny,
    solid,
    decal,
    knob,
    decals,
    noise,
    lamps,
    prm,
    floor_c,
    ceil_c,
    roomfloor_c,
    out,
):
    """Colour (linear, 0..1+) of every usable pixel, written to ``out[pix]``."""
    H = prm[0]
    h = prm[1]
    half = prm[2]
    length = prm[3]
    amb = prm[4]
    fall = prm[5]
    grad = prm[6]
    gloss = prm[7]
    wtex = prm[8]
    ftile = prm[9]
    ctile = prm[10]
    roomf = prm[11]
    ao = prm[12]
    aor = prm[13]
    expo = prm[14]
    skirt = prm[15]
    for i in range(pix.size):
        c = pcol[i]
        te = ptan[i]
        dx = dcos[c]
        dy = dsin[c]
        n = hn[c]
        found = -1
        for k in range(n):
            z = h + hd[c, k] * te
            if z < 0.0 or z > H:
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
            if top:  # the top of a box seen from above
                m = 1.12 + 0.04 * _tex(noise, px * 150.0, py * 150.0)
                nx = 0.0
                ny = 0.0
            elif kd == sc.PLASTER or kd == sc.ROOM:
                m = 1.0 + wtex * 2.0 * (
                    _tex(noise, s * 170.0, z * 170.0)
                    + 0.6 * _tex(noise, s * 23.0 + 97.0, z * 23.0)
                    + 0.8 * _tex(noise, s * 2.1 + 31.0, z * 2.1 + 7.0)
                )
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
                style = knob[j, 2]
                if style > 0:
                    du = along - knob[j, 0]
                    dz = z - knob[j, 1]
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
            elif kd == sc.CASE:
                m = 1.0 + 0.03 * _tex(noise, s * 200.0, z * 200.0)
            elif kd == sc.CONCRETE:
                m = 1.0 + 0.12 * _tex(noise, s * 120.0, z * 120.0)
            elif kd == sc.PERSON:
                m = 0.9 + 0.2 * _tex(noise, s * 60.0 + tex0[j] * 50.0, z * 60.0)
            elif kd == sc.DECAL:
                q = decal[j]
                rows = decals.shape[1]
                cols = decals.shape[2]
                rr = int((z1[j] - z) / (z1[j] - z0[j] + 1e-9) * rows)
                cc = int(hu[c, k] * cols)
                if back:
                    cc = cols - 1 - cc
                rr = min(max(rr, 0), rows - 1)
                cc = min(max(cc, 0), cols - 1)
                cb = decals[q, rr, cc, 0]
                cg = decals[q, rr, cc, 1]
                cr = decals[q, rr, cc, 2]
            elif kd == sc.METAL:
                seam = along - 0.45 * np.floor(along / 0.45)
                m = 1.0 + 0.02 * _tex(noise, s * 200.0, z * 200.0)
                if seam < 0.008 or (seam > 0.39 and seam < 0.41 and z > 0.95 and z < 1.12):
                    m = 0.55
            elif kd == sc.SHELF:
                row = np.floor((z - 0.05) / 0.38)
                inrow = (z - 0.05) - 0.38 * row
                if along < 0.035 or along > seglen[j] - 0.035 or seglen[j] < 0.5 or inrow < 0.025:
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
            elif kd == sc.WINDOW:
                u01 = hu[c, k]
                v01 = (z - z0[j]) / (z1[j] - z0[j] + 1e-9)
                fu = 0.05 / (seglen[j] + 1e-9)
                fv = 0.05 / (z1[j] - z0[j] + 1e-9)
                if (
                    u01 < fu
                    or u01 > 1.0 - fu
                    or v01 < fv
                    or v01 > 1.0 - fv
                    or abs(u01 - 0.5) < fu * 0.5
                ):
                    m = 1.0
                else:
                    emissive = True
                    gl = 0.82 + 0.16 * v01 + 0.05 * _tex(noise, s * 40.0, z * 40.0)
                    cr = 0.93 * gl
                    cg = 0.95 * gl
                    cb = 1.0 * gl
            if emissive:
                lt = 1.0
            else:
                if top:
                    lt = amb + _lamp_light(px, py, z1[j], 0.0, 0.0, 1.0, lamps, fall)
                else:
                    lt = amb + _lamp_light(px, py, z, nx, ny, 0.0, lamps, fall)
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
                cr = floor_c[2]
                cg = floor_c[1]
                cb = floor_c[0]
                lf = 1.0
            else:
                m = 0.9 + 0.25 * _tex(noise, fx * 400.0, fy * 8.0)  # parquet in rooms
                cr = roomfloor_c[2]
                cg = roomfloor_c[1]
                cb = roomfloor_c[0]
                lf = roomf
            lt = (amb + _lamp_light(fx, fy, 0.0, 0.0, 0.0, 1.0, lamps, fall)) * lf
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
                    for mm in range(lamps.shape[0]):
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
        else:  # ceiling
            dc = (H - h) / max(te, 1e-6)
            qx = ox + dc * dx
            qy = oy + dc * dy
            inside = abs(qy) <= half and qx >= 0.0 and qx <= length
            m = 1.0 + 0.05 * _tex(noise, qx * 80.0, qy * 80.0)
            if inside:
                gx = qx / ctile - np.floor(qx / ctile)
                gy = qy / ctile - np.floor(qy / ctile)
                gl = min(min(gx, 1.0 - gx), min(gy, 1.0 - gy)) * ctile
                if gl < 0.012:
                    m *= 0.86
            lt = amb * 0.9
            for mm in range(lamps.shape[0]):
                ax = abs(qx - lamps[mm, 0])
                ay = abs(qy - lamps[mm, 1])
                if ax < lamps[mm, 2] / 2 and ay < lamps[mm, 3] / 2:
                    lt = 1.6 * lamps[mm, 4] / expo
                    m = 1.0
                    break
                rr2 = ax * ax + ay * ay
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


class Renderer:
    """Renders omni frames of one world for one camera (tables built once)."""

    def __init__(self, world: World, camera: OmniCamera, params: RenderParams = RenderParams()):
        self.world = world
        self.camera = camera
        self.params = params
        self.scene = sc.compile_scene(world)
        s = self.scene
        e = s.p1 - s.p0
        self._seg = dict(
            p0x=np.ascontiguousarray(s.p0[:, 0]),
            p0y=np.ascontiguousarray(s.p0[:, 1]),
            ex=np.ascontiguousarray(e[:, 0]),
            ey=np.ascontiguousarray(e[:, 1]),
            full=s.full,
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
        rad = np.hypot(g[..., 0] - camera.cx, g[..., 1] - camera.cy) / camera.radius
        self._vignette = (1.0 - params.vignetting * np.clip(rad, 0, 1) ** 2.5).astype(np.float32)
        self._usable = usable
        self._blind = np.hypot(g[..., 0] - camera.cx, g[..., 1] - camera.cy) < camera.blind_radius
        self._noise = _noise_texture(params.texture_seed)
        lamps = world.lamps()
        self._lamps = np.array(
            [
                [lp.x, lp.y, lp.length, lp.width, lp.intensity, world.corridor.height]
                for lp in lamps
            ],
            float,
        )
        w, li = world.surfaces, world.lighting
        self._prm = np.array(
            [
                world.corridor.height,
                camera.mount_height_m,
                world.corridor.width / 2,
                world.corridor.length,
                li.ambient,
                li.falloff,
                li.gradient,
                w.floor_gloss,
                w.wall_texture,
                w.floor_tile,
                w.ceiling_tile,
                li.room,
                params.ao_strength,
                params.ao_range,
                params.exposure,
                params.skirting_m,
            ],
            float,
        )
        self._colours = (bgr(w.floor), bgr(w.ceiling), bgr(w.room_floor))

    def cast(self, pose: Pose2D) -> tuple[np.ndarray, ...]:
        """Column hits for a pose: (distances, segments, fraction along, from behind, counts)."""
        ncol, k = self.params.columns, self.params.max_hits
        ang = pose.theta + self._col_bearing
        hd = np.zeros((ncol, k))
        hs = np.zeros((ncol, k), np.int64)
        hu = np.zeros((ncol, k))
        hb = np.zeros((ncol, k), np.bool_)
        hn = np.zeros(ncol, np.int64)
        q = self._seg
        cast_columns(
            pose.x,
            pose.y,
            np.cos(ang),
            np.sin(ang),
            q["p0x"],
            q["p0y"],
            q["ex"],
            q["ey"],
            q["full"],
            k,
            hd,
            hs,
            hu,
            hb,
            hn,
        )
        return hd, hs, hu, hb, hn, ang

    def radiance(self, pose: Pose2D) -> np.ndarray:
        """Noise-free linear image (h, w, 3) float32, 0..1+, black outside the annulus."""
        hd, hs, hu, hb, hn, ang = self.cast(pose)
        cam, s = self.camera, self.scene
        out = np.zeros(cam.height * cam.width * 3, np.float32)
        floor_c, ceil_c, room_c = self._colours
        shade(
            self._pix,
            self._pcol,
            self._ptan,
            pose.x,
            pose.y,
            np.cos(ang),
            np.sin(ang),
            hd,
            hs,
            hu,
            hb,
            hn,
            s.z0,
            s.z1,
            s.kind,
            s.colour,
            s.light,
            s.tex0,
            self._len,
            self._nx,
            self._ny,
            s.solid,
            s.decal,
            s.knob,
            s.decals,
            self._noise,
            self._lamps,
            self._prm,
            floor_c,
            ceil_c,
            room_c,
            out,
        )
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
