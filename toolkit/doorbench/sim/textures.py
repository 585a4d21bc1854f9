"""Surface textures from real photographs and procedural ones (issue #15).

Photographs are those scikit-image ships inside its package (``skimage.data``, no download):
``brick`` and ``gravel`` as surface detail, and pictures for what hangs on walls (an
astronaut, a cup of coffee, a cat, a rocket, a galaxy field, a cameraman, coins, a printed
page, text). Wood grain (rings cut along a plank: the long, nearly parallel dark lines of a
wooden door leaf or floorboard, the post-like lines real leaves showed the detector) and
carpet (fibre noise with a woven pattern) are procedural.

Every texture is a tileable-enough 2-D array of relative brightness in [-0.5, 0.5]
(:func:`surface`) or a small BGR image (:func:`photograph`), fixed by its name and seed so
a world always looks the same.
"""

from __future__ import annotations

from functools import cache

import cv2
import numpy as np
from numba import njit

from doorbench.errors import DoorbenchError

PICTURES = ("astronaut", "coffee", "chelsea", "rocket", "hubble_deep_field", "camera", "coins",
            "page", "text")  # fmt: skip
SURFACES = ("brick", "gravel", "wood", "carpet")
SIZE = 512  # px of a surface texture (its scale on a surface is the renderer's)


def _skimage(name: str) -> np.ndarray:
    import skimage.data  # imported when a photograph is first used: it loads a few modules

    return np.asarray(getattr(skimage.data, name)())


@cache
def photograph(name: str, rows: int, cols: int) -> np.ndarray:
    """``skimage.data``'s photograph ``name`` cropped to the aspect ``rows`` x ``cols`` about
    its centre and resized: (rows, cols, 3) BGR float32 in 0..1."""
    if name not in PICTURES:
        raise DoorbenchError(f"photograph {name!r}: expected one of {', '.join(PICTURES)}")
    img = _skimage(name).astype(np.float32) / 255.0
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    h, w = img.shape[:2]
    if h / w > rows / cols:  # too tall: crop rows
        keep = int(round(w * rows / cols))
        img = img[(h - keep) // 2 : (h - keep) // 2 + keep]
    else:
        keep = int(round(h * cols / rows))
        img = img[:, (w - keep) // 2 : (w - keep) // 2 + keep]
    small = cv2.resize(img, (cols, rows), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(small[..., ::-1], dtype=np.float32)


def _normalised(t: np.ndarray) -> np.ndarray:
    t = t.astype(np.float32) - float(t.mean())
    return (0.5 * t / (float(np.abs(t).max()) + 1e-9)).astype(np.float32)


def wood_grain(seed: int = 11, size: int = SIZE) -> np.ndarray:
    """Flat-sawn grain: a log's growth rings cut by a plane, so dark late-wood lines run
    along the plank (axis 1) and bend around a few knots; rows across it."""
    rng = np.random.default_rng(seed)
    u = np.arange(size, dtype=np.float32)[None, :] / size  # along the plank
    v = np.arange(size, dtype=np.float32)[:, None] / size  # across it
    wobble = np.zeros((size, size), np.float32)
    for k in (1, 2, 3):
        wobble += rng.uniform(0.01, 0.03) / k * np.sin(
            2 * np.pi * (k * u + rng.uniform()) + rng.uniform(0, 2 * np.pi)
        ).astype(np.float32)
    radius = v + wobble
    for _ in range(3):  # knots: the rings bend around them
        cu, cv_ = rng.uniform(), rng.uniform()
        du = (u - cu + 0.5) % 1.0 - 0.5
        radius += 0.02 * np.exp(-((du / 0.04) ** 2 + ((v - cv_) / 0.01) ** 2))
    # rings of uneven width (good and bad years), their index at each point
    edges = np.concatenate([[-1.0], np.cumsum(rng.uniform(0.012, 0.05, 200)) - 1.0])
    rings = np.interp(radius, edges, np.arange(edges.size)).astype(np.float32)
    late = np.abs((rings % 1.0) - 0.5) * 2  # 0 at a ring's late wood
    late *= rng.uniform(0.6, 1.0, edges.size)[rings.astype(int)]  # some rings darker
    short = rng.standard_normal((size, size // 16)).astype(np.float32)
    fibre = cv2.resize(short, (size, size), interpolation=cv2.INTER_LINEAR)  # long along u
    return _normalised(np.power(late, 0.4) + 0.08 * fibre)


def carpet(seed: int = 13, size: int = SIZE) -> np.ndarray:
    """Cut-pile carpet: fine fibre noise on a small woven check."""
    rng = np.random.default_rng(seed)
    fibre = cv2.GaussianBlur(rng.standard_normal((size, size)).astype(np.float32), (0, 0), 0.8)
    i = np.arange(size)
    weave = ((i[:, None] // 4 + i[None, :] // 4) % 2).astype(np.float32)
    return _normalised(fibre + 0.5 * weave)


@cache
def surface(name: str) -> np.ndarray:
    """The (SIZE, SIZE) relative-brightness texture ``name``: a photograph's luminance
    (``brick``, ``gravel``) or a procedural one (``wood``, ``carpet``)."""
    if name == "wood":
        return wood_grain()
    if name == "carpet":
        return carpet()
    if name not in ("brick", "gravel"):
        raise DoorbenchError(f"texture {name!r}: expected one of {', '.join(SURFACES)}")
    img = cv2.resize(_skimage(name).astype(np.float32), (SIZE, SIZE), interpolation=cv2.INTER_AREA)
    return _normalised(img - cv2.GaussianBlur(img, (0, 0), SIZE / 8) * 0.5)


# ---- the renderer's steps for these surfaces (numba; ``atlas`` = :func:`atlas`) ---------------
WOOD, CARPET, BRICK, GRAVEL = range(4)  # layers of the atlas, in SURFACES order
BOARD_LENGTH = 1.2  # m: a floorboard's length (joints staggered from row to row)


def atlas(names: tuple[str, ...]) -> np.ndarray:
    """(4, SIZE, SIZE) float32: the textures ``names`` (of SURFACES) in their layers, the
    others zero (a photograph is loaded only when a world uses it)."""
    out = np.zeros((len(SURFACES), SIZE, SIZE), np.float32)
    for n in names:
        out[SURFACES.index(n)] = surface(n)
    return out


@njit(cache=True, inline="always")
def _at(tex, layer, a, b):  # type: ignore[no-untyped-def]
    return tex[layer, int(np.floor(a)) & (SIZE - 1), int(np.floor(b)) & (SIZE - 1)]


@njit(cache=True)
def _hash(i, j):  # type: ignore[no-untyped-def]
    h = (i * 374761393 + j * 668265263) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    return (h & 0xFFFF) / 65535.0


@njit(cache=True)
def board_floor(x, y, across, width, tex):  # type: ignore[no-untyped-def]
    """Brightness of a board floor at floor point (x, y): planks ``width`` m wide along the
    corridor (across it if ``across``), each its own shade with its own grain, dark seams
    between them and staggered joints."""
    if across:
        x, y = y, x
    row = np.floor(y / width)
    along = x / BOARD_LENGTH + 0.37 * row
    plank = np.floor(along)
    m = (0.8 + 0.4 * _hash(int(plank), int(row))) * (
        1.0 + 0.55 * _at(tex, WOOD, y * 1280.0 + plank * 97.0, x * 256.0)
    )
    if y / width - row < 0.04 or along - plank < 0.008:
        m *= 0.45
    return m


@njit(cache=True)
def wood_face(s, z, grain, plain, tex):  # type: ignore[no-untyped-def]
    """Brightness of a wooden face (a leaf, furniture) at (s along it, height z): real grain
    running up the face mixed in by ``grain`` over the ``plain`` streaks."""
    return (1.0 - grain) * plain + grain * (0.95 + 0.5 * _at(tex, WOOD, s * 1280.0, z * 256.0))


@njit(cache=True)
def photo_surface(layer, a, b, strength, tex):  # type: ignore[no-untyped-def]
    """Brightness of a photographed surface (brick, gravel) at (a, b) m: 200 px a metre."""
    return 1.0 + strength * _at(tex, layer, a * 200.0, b * 200.0)


@njit(cache=True)
def carpet_top(x, y, tex):  # type: ignore[no-untyped-def]
    """Brightness of a rug's top (cut pile) at floor point (x, y)."""
    return 1.0 + 0.6 * _at(tex, CARPET, y * 400.0, x * 400.0)
