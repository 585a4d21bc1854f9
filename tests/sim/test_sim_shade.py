"""The shader (``render.shade``) on a scene built by hand, against the lighting model
computed here: one plaster wall facing the camera in the corridor, one lamp panel on the
ceiling, a noise texture of zeros (so every texture term is 0 and only the lighting, the
surface colours and the documented factors remain)."""

import math

import numpy as np

from doorbench.sim import scene as sc
from doorbench.sim.render import Eye, Faces, Hits, Lighting, Look, Pixels, shade

LOOK = Look(
    height=2.5, mount=1.2, half_width=1.0, length=20.0, ambient=0.3, falloff=3.0,
    gradient=0.2, gloss=0.3, wall_texture=0.05, floor_tile=1.0, ceiling_tile=0.7,
    room_light=0.8, ao=0.45, ao_range=0.18, exposure=0.74, skirting=0.08,
)  # fmt: skip
EYE_X, EYE_Y = 0.5, 0.3  # the camera, looking along +x in its one column
WALL_X = 2.0  # the wall: x = 2 from y = -1 to 1, floor to ceiling, normal (-1, 0) (to the camera)
WALL_BGR = (0.5, 0.6, 0.7)
WALL_LIGHT = 0.9
FLOOR_BGR, CEILING_BGR = (0.35, 0.4, 0.45), (0.8, 0.82, 0.85)
LAMP = (1.0, 0.3, 0.6, 0.4, 0.8, 2.5)  # x, y, length, width, intensity, z (on the ceiling)


def _scene() -> tuple[Eye, Hits, Faces, Lighting]:
    eye = Eye(EYE_X, EYE_Y, np.array([1.0]), np.array([0.0]))
    d = WALL_X - EYE_X
    hits = Hits(
        np.array([[d]]),
        np.array([[0]], np.int64),
        np.array([[(EYE_Y + 1.0) / 2.0]]),  # fraction along the wall, from y = -1
        np.array([[False]]),
        np.array([1], np.int64),
    )
    one = np.ones(1)
    faces = Faces(
        z0=np.zeros(1), z1=np.full(1, LOOK.height), kind=np.array([sc.PLASTER], np.int32),
        colour=np.array([WALL_BGR]), light=WALL_LIGHT * one, tex0=np.zeros(1),
        length=2.0 * one, nx=-one, ny=np.zeros(1), solid=np.zeros(1, bool),
        decal=np.full(1, -1, np.int32), knob=np.zeros((1, 3)), zone=np.zeros(1, np.int32),
        aux=np.zeros(1), decals=np.zeros((1, 2, 2, 3), np.float32),
    )  # fmt: skip
    lighting = Lighting(
        lamps=np.array([LAMP]), lo=np.array([0], np.int64), hi=np.array([1], np.int64),
        rooms=np.zeros((0, 10)), floor=np.array(FLOOR_BGR), ceiling=np.array(CEILING_BGR),
        room_floor=np.array([0.3, 0.3, 0.3]),
    )  # fmt: skip
    return eye, hits, faces, lighting


def _shade(tan_e: list[float]) -> np.ndarray:
    """The kernel's BGR colour of one pixel per tan(elevation), all in the camera's column."""
    n = len(tan_e)
    px = Pixels(np.arange(n, dtype=np.int64), np.zeros(n, np.int64), np.array(tan_e))
    out = np.zeros(3 * n, np.float32)
    shade(px, *_scene(), LOOK, np.zeros((512, 512), np.float32), out)
    return out.reshape(n, 3)


def _lamp(p: tuple[float, float, float], normal: tuple[float, float, float]) -> float:
    """The lamp's light at p on a surface of that normal: intensity (0.15 + 0.85 max(cos, 0))
    / (1 + (r / falloff)^2)."""
    x, y, _, _, intensity, z = LAMP
    to = (x - p[0], y - p[1], z - p[2])
    r = math.sqrt(sum(t * t for t in to)) + 1e-6
    cos = max(sum(n * t for n, t in zip(normal, to, strict=True)) / r, 0.0)
    return intensity * (0.15 + 0.85 * cos) / (1.0 + (r / LOOK.falloff) ** 2)


def _gradient(x: float) -> float:
    return 1.0 - LOOK.gradient * x / LOOK.length


def _hash01(i: int, j: int) -> float:
    """The tiles' shade hash, in Python integers."""
    h = (i * 374761393 + j * 668265263) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    return (h & 0xFFFF) / 65535.0


def _bgr(rgb_like_bgr: tuple[float, ...], factor: float) -> np.ndarray:
    return np.array(rgb_like_bgr) * factor * LOOK.exposure


def test_wall_pixels_are_lit_by_ambient_lamp_gradient_and_occlusion() -> None:
    d = WALL_X - EYE_X
    heights = [1.5, 0.05]  # mid-wall, and on the skirting board
    got = _shade([(z - LOOK.mount) / d for z in heights])
    for z, colour in zip(heights, got, strict=True):
        lt = LOOK.ambient + _lamp((WALL_X, EYE_Y, z), (-1.0, 0.0, 0.0))
        lt *= _gradient(WALL_X) * WALL_LIGHT
        lt *= 1.0 - LOOK.ao * math.exp(-z / LOOK.ao_range)  # standing on the floor
        lt *= 1.0 - 0.5 * LOOK.ao * math.exp(-(LOOK.height - z) / LOOK.ao_range)  # to the ceiling
        bgr = WALL_BGR if z >= LOOK.skirting else (0.38, 0.40, 0.42)
        np.testing.assert_allclose(colour, _bgr(bgr, lt), rtol=1e-6)
    assert got[0].sum() > 2 * got[1].sum()  # the skirting is dark and occluded


def test_floor_pixel_is_a_lit_tile_with_the_walls_contact_shadow() -> None:
    tan_e = -2.0
    df = -LOOK.mount / tan_e  # 0.6 m out: at (1.1, 0.3), tile (1, 0), 0.1 m from its grout
    fx, fy = EYE_X + df, EYE_Y
    m = 0.96 + 0.08 * _hash01(1, 0)
    lt = LOOK.ambient + _lamp((fx, fy, 0.0), (0.0, 0.0, 1.0))
    lt *= _gradient(fx)
    lt *= 1.0 - LOOK.ao * math.exp(-(WALL_X - fx) / LOOK.ao_range)
    # the lamp's mirror image lies beyond the wall (df + H / -tan_e > 1.5 m): no reflection
    np.testing.assert_allclose(_shade([tan_e])[0], _bgr(FLOOR_BGR, m * lt), rtol=1e-6)


def test_ceiling_pixels_beside_and_on_the_lamp_panel() -> None:
    rise = LOOK.height - LOOK.mount
    beside, on = rise / 1.3, rise / 0.5  # to (1.8, 0.3), 0.8 m from the lamp; to (1.0, 0.3)
    got = _shade([beside, on])
    qx = EYE_X + 1.3
    lt = 0.9 * LOOK.ambient + 0.35 * LAMP[4] / (1.0 + (qx - LAMP[0]) ** 2 / LOOK.falloff**2)
    np.testing.assert_allclose(got[0], _bgr(CEILING_BGR, lt * _gradient(qx)), rtol=1e-6)
    panel = max(1.6 * LAMP[4] / LOOK.exposure, 0.5) * _gradient(LAMP[0])
    np.testing.assert_allclose(got[1], _bgr(CEILING_BGR, panel), rtol=1e-6)
