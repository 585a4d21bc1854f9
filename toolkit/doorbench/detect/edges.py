"""Image processing of Posada §2.1: equalisation, Canny, then binary morphology on the edges.

Pipeline: histogram equalisation -> Gaussian (9 px, sigma 1.85) -> Canny (15, 30) -> thinning
-> gap bridging (repeated until nothing changes) -> pruning of spurs -> isolated pixel removal.

The morphology is hit-or-miss on 3x3 neighbourhoods, as in MATLAB's ``bwmorph`` (whose
operation names the paper uses): each pixel's neighbourhood is packed into a 9-bit code and
looked up in a 512-entry table (the tables are built once below from their definitions).
The codes of all pixels are set once from the edge pixels (each sets its bit in its 9
neighbours) and then kept in step as pixels flip; a code's centre bit is the pixel itself,
so the codes are the kernels' only image (and edge linking reads them as they are left). The
passes visit only edge pixels (numba), and every pass is parallel: decisions are taken on the
image before the pass, then applied together.

* thinning: Lam, Lee & Suen's two sub-iterations (``bwmorph 'thin'``), until no change;
* gap bridging: ``bwmorph 'bridge'`` (its 119 patterns), repeated until no change as the
  paper says; it closes one-pixel gaps; ``bridge_gap > 1`` additionally joins an end point
  to an edge pixel up to that many pixels straight ahead (not in the paper);
* pruning: branches of at most ``prune_length`` px running from an end point to a junction
  are removed (the textbook spur removal; main lines keep their length, unlike iterated
  end-point removal);
* isolated pixel removal: ``bwmorph 'clean'``.

Canny mapping. OpenCV's ``Canny`` has no sigma, so the paper's smoothing is done explicitly
with ``cv2.GaussianBlur(9x9, 1.85)`` and Canny then runs with its 3x3 Sobel aperture. The
paper's thresholds 15 and 30 are integers on the grey-level scale: MATLAB's ``edge(...,
'canny')`` takes thresholds in [0, 1] relative to the largest gradient, and would derive a
15-tap kernel from sigma 1.85 (it does not take a kernel size), whereas an explicit 9-tap
blur followed by OpenCV's Canny with 15 and 30 is exactly what the text describes. So by
default (``threshold_scale="opencv"``) 15 and 30 are used as they are, on OpenCV's scale:
the L1 norm |gx| + |gy| of the 3x3 Sobel response of the 0-255 image (a ramp of g grey
levels per pixel gives 8 g). ``threshold_scale="relative"`` reads them instead as percent
of the frame's largest gradient magnitude (MATLAB's normalisation), for comparison.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Literal

import cv2
import numpy as np
from numba import njit

from doorbench.camera import Camera
from doorbench.errors import DoorbenchError
from doorbench.params import NonNegative, NonNegativeInt, Positive, PositiveInt


@dataclass(frozen=True)
class EdgeParams:
    """Parameters of the image processing stage (Posada §2.1)."""

    # Posada §2.1 (histogram over usable pixels)
    equalize: Literal["mask", "image", "none"] = "mask"
    gaussian_size: PositiveInt = 9  # Posada §2.1: "a kernel of nine pixels"
    canny_sigma: Positive = 1.85  # Posada §2.1
    canny_low: NonNegative = 15.0  # Posada §2.1
    canny_high: NonNegative = 30.0  # Posada §2.1
    threshold_scale: Literal["opencv", "relative"] = "opencv"  # see module docstring
    l2_gradient: bool = False  # OpenCV's default L1 magnitude (see module docstring)
    # px kept clear inside the mirror rim and blind centre (not in paper)
    mask_margin: NonNegativeInt = 5
    bridge_gap: NonNegativeInt = 1  # px; 1 = the 3x3 hit-or-miss bridge of Posada §2.1
    # px; spurs up to this long are removed (Posada §2.1 gives none)
    prune_length: NonNegativeInt = 5

    def __post_init__(self) -> None:
        if self.gaussian_size < 1 or self.gaussian_size % 2 == 0:
            raise DoorbenchError(
                f"edges.gaussian_size: expected an odd size >= 1, got {self.gaussian_size}"
            )
        if not 0 <= self.canny_low <= self.canny_high:
            raise DoorbenchError(
                f"edges.canny_low/canny_high: expected 0 <= low <= high, got {self.canny_low}, "
                f"{self.canny_high}"
            )
        if self.bridge_gap < 1 or self.prune_length < 0 or self.mask_margin < 0:
            raise DoorbenchError(
                "edges: bridge_gap must be >= 1, prune_length and mask_margin >= 0"
            )


@dataclass(frozen=True)
class EdgeStage:
    """Every image of the stage (uint8; binary images are 0/255), for Fig. 2 a-b.

    The binary images after each morphological step are kept as their pixel lists
    (``steps``: rows and columns after thinning, bridging, pruning, cleaning; the last in
    raster order, as edge linking reads it) and drawn when asked for."""

    grey: np.ndarray
    equalised: np.ndarray
    canny: np.ndarray
    steps: tuple[tuple[np.ndarray, np.ndarray], ...]
    codes: np.ndarray  # of the last step, padded by one pixel (see codes), for edge linking

    def _draw(self, step: int) -> np.ndarray:
        img = np.zeros_like(self.grey)
        img[self.steps[step]] = 255
        return img

    @cached_property
    def thinned(self) -> np.ndarray:
        return self._draw(0)

    @cached_property
    def bridged(self) -> np.ndarray:
        return self._draw(1)

    @cached_property
    def pruned(self) -> np.ndarray:
        return self._draw(2)

    @cached_property
    def cleaned(self) -> np.ndarray:
        return self._draw(3)


# ---- 3x3 neighbourhood codes and hit-or-miss tables ----------------------------------------
# Bit k of a code is the pixel at (dy, dx) = divmod(k, 3) - 1, so the centre is bit 4 (16).
# Ring order x1..x8 of Lam, Lee & Suen (1992): E, NE, N, NW, W, SW, S, SE (v grows downwards).
_RING = ((0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0), (1, 1))
CENTRE = 16  # the code bit of the pixel itself


def code_bit(dy: int, dx: int) -> int:
    """The bit of the neighbour at (dy, dx) in a code."""
    return 1 << ((dy + 1) * 3 + (dx + 1))


def _ring_bits(code: int) -> list[int]:
    return [1 if code & code_bit(dy, dx) else 0 for dy, dx in _RING]


def _thin_deletes(code: int, first: bool) -> bool:
    """Lam, Lee & Suen's parallel thinning (bwmorph 'thin'): is the centre deleted?"""
    if not code & CENTRE:
        return False
    x = _ring_bits(code)
    x = [0, *x, x[0]]  # 1-based, x[9] = x[1]
    xh = sum(1 for i in range(1, 5) if not x[2 * i - 1] and (x[2 * i] or x[2 * i + 1]))
    n1 = sum(1 for k in range(1, 5) if x[2 * k - 1] or x[2 * k])
    n2 = sum(1 for k in range(1, 5) if x[2 * k] or x[2 * k + 1])
    g3 = (x[2] or x[3] or not x[8]) and x[1] if first else (x[6] or x[7] or not x[4]) and x[5]
    return xh == 1 and 2 <= min(n1, n2) <= 3 and not g3


def _ring_components(code: int) -> int:
    """Number of 8-connected groups among the foreground neighbours (centre excluded)."""
    on = [(dy, dx) for dy, dx in _RING if code & code_bit(dy, dx)]
    seen: set[tuple[int, int]] = set()
    groups = 0
    for p in on:
        if p in seen:
            continue
        groups += 1
        stack = [p]
        while stack:
            q = stack.pop()
            if q in seen:
                continue
            seen.add(q)
            stack.extend(r for r in on if max(abs(r[0] - q[0]), abs(r[1] - q[1])) == 1)
    return groups


def _transitions(code: int) -> int:
    """0 -> 1 transitions around the ring (the crossing number / 2)."""
    x = _ring_bits(code)
    return sum(1 for i in range(8) if not x[i] and x[(i + 1) % 8])


THIN_LUT_1 = np.array([_thin_deletes(c, True) for c in range(512)], dtype=np.uint8)
THIN_LUT_2 = np.array([_thin_deletes(c, False) for c in range(512)], dtype=np.uint8)


def _bridges(code: int) -> bool:
    """bwmorph 'bridge': a background pixel is set when its neighbours form unconnected
    groups, except for two lone corners on one side (the side's middle pixel bridges them)."""
    if code & CENTRE or _ring_components(code) < 2:
        return False
    on = [(dy, dx) for dy, dx in _RING if code & code_bit(dy, dx)]
    lone_corners = len(on) == 2 and all(dy and dx for dy, dx in on)
    return not (lone_corners and (on[0][0] == on[1][0] or on[0][1] == on[1][1]))


BRIDGE_LUT = np.array([_bridges(c) for c in range(512)], np.uint8)
# Kovesi's findendsjunctions: an end has one transition around it, a junction three or more.
END_LUT = np.array([bool(c & CENTRE) and _transitions(c) == 1 for c in range(512)], np.uint8)
JUNCTION_LUT = np.array([bool(c & CENTRE) and _transitions(c) >= 3 for c in range(512)], np.uint8)


def first_neighbour_table(order: Sequence[tuple[int, int]]) -> np.ndarray:
    """For each code, the index in ``order`` (of (dy, dx)) of its first neighbour that is
    set, or -1 (int8): a walk's next step in one look-up."""
    bits = [code_bit(int(dy), int(dx)) for dy, dx in order]
    return np.array(
        [next((k for k, b in enumerate(bits) if c & b), -1) for c in range(512)], np.int8
    )


# pruning walks to the 4-neighbours first, each group in raster order
_WALK = ((-1, 0), (0, -1), (0, 1), (1, 0), (-1, -1), (-1, 1), (1, -1), (1, 1))
_WALK_DY = np.array([dy for dy, _ in _WALK], np.int32)
_WALK_DX = np.array([dx for _, dx in _WALK], np.int32)
_WALK_FIRST = first_neighbour_table(_WALK)
_MARK = 512  # bit 9, spare in the int16 codes: "listed already in this pass" (cleared after)


@njit(cache=True, inline="always")
def flip(code: np.ndarray, y: int, x: int) -> None:
    """Toggle pixel (y, x) in the codes of its 9-neighbourhood (its own centre bit too)."""
    k = 0
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            code[y - dy, x - dx] ^= 1 << k  # (y, x) is at offset (dy, dx) from that pixel
            k += 1


@njit(cache=True, inline="always")
def _set(code: np.ndarray, y: int, x: int, value: int) -> None:
    """Set pixel (y, x) to ``value`` (0/1), keeping the codes of its neighbours in step."""
    if (code[y, x] & CENTRE != 0) != (value != 0):
        flip(code, y, x)


@njit(cache=True)
def _keep(code: np.ndarray, ys: np.ndarray, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The listed pixels that are still foreground."""
    m = 0
    oy = np.empty_like(ys)
    ox = np.empty_like(xs)
    for i in range(ys.size):
        if code[ys[i] + 1, xs[i] + 1] & CENTRE:
            oy[m] = ys[i]
            ox[m] = xs[i]
            m += 1
    return oy[:m].copy(), ox[:m].copy()


@njit(cache=True)
def _thin(
    code: np.ndarray, ys: np.ndarray, xs: np.ndarray, lut1: np.ndarray, lut2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Lam-Lee-Suen: two parallel sub-iterations, repeated until nothing is deleted.

    After the first round only pixels next to a deletion can change their verdict, so later
    rounds visit those alone (the mark bit de-duplicates them). Returns the remaining pixels.
    """
    n = ys.size
    cand_y = np.empty(n + 9, dtype=np.int32)  # in the padded image, as the codes
    cand_x = np.empty(n + 9, dtype=np.int32)
    cand_y[:n] = ys + 1
    cand_x[:n] = xs + 1
    nxt_y = np.empty(n + 9, dtype=np.int32)  # candidates are distinct edge pixels: n
    nxt_x = np.empty(n + 9, dtype=np.int32)
    dele_y = np.empty(n + 1, dtype=np.int32)
    dele_x = np.empty(n + 1, dtype=np.int32)
    nc = n
    while nc:
        m_all = 0
        for sub in range(2):
            lut = lut1 if sub == 0 else lut2
            m0 = m_all
            for i in range(nc):  # (written whatever the verdict, counted if deleted)
                y, x = cand_y[i], cand_x[i]
                dele_y[m_all] = y
                dele_x[m_all] = x
                # (the tables are 0 on background pixels; int: a uint8 count would wrap in
                # plain Python, where numpy keeps the table's type)
                m_all += int(lut[code[y, x]])
            for j in range(m0, m_all):
                flip(code, dele_y[j], dele_x[j])
        # next candidates: foreground neighbours of this round's deletions, not listed yet
        k = 0
        for j in range(m_all):
            for dy in range(-1, 2):
                for dx in range(-1, 2):
                    y, x = dele_y[j] + dy, dele_x[j] + dx
                    c = code[y, x]
                    new = (c >> 4) & ~(c >> 9) & 1  # centre bit set, _MARK (bit 9) not
                    code[y, x] = c | (new << 9)
                    nxt_y[k] = y
                    nxt_x[k] = x
                    k += int(new)  # (an int16 count would wrap in plain Python)
        for i in range(k):
            code[nxt_y[i], nxt_x[i]] ^= _MARK
        cand_y, nxt_y = nxt_y, cand_y
        cand_x, nxt_x = nxt_x, cand_x
        nc = k
    return _keep(code, ys, xs)


@njit(cache=True)
def _bridge(
    code: np.ndarray, ys: np.ndarray, xs: np.ndarray, lut: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Set background pixels whose neighbours are unconnected; repeat until no change.

    Each pass is parallel; after the first, only the neighbours of the pixels just set can
    change, so a pass visits those alone. Returns the foreground pixels, the new ones last.
    """
    h, w = code.shape
    n = ys.size
    out_y = np.empty(h * w + 9, dtype=np.int32)  # room for every pixel: no growing
    out_x = np.empty(h * w + 9, dtype=np.int32)
    out_y[:n] = ys
    out_x[:n] = xs
    start, stop = 0, n  # the pixels set in the last pass (all of them at first)
    while stop > start:
        m = stop
        for i in range(start, stop):
            yi, xi = out_y[i] + 1, out_x[i] + 1
            inside = 2 <= yi < h - 2 and 2 <= xi < w - 2  # no neighbour on the padding
            for dy in range(-1, 2):
                for dx in range(-1, 2):
                    y, x = yi + dy, xi + dx
                    if not inside and (y < 1 or y >= h - 1 or x < 1 or x >= w - 1):
                        continue
                    # listed (and marked) if the table says so and not listed yet; written
                    # whatever the verdict, the count advancing only on a new pixel
                    c = code[y, x]
                    new = lut[c & 511] & ~(c >> 9) & 1  # (the table is 0 on edge pixels)
                    code[y, x] = c | (new << 9)
                    out_y[m] = y - 1
                    out_x[m] = x - 1
                    m += int(new)  # (an int16 count would wrap in plain Python)
        for j in range(stop, m):
            code[out_y[j] + 1, out_x[j] + 1] ^= _MARK
            flip(code, out_y[j] + 1, out_x[j] + 1)
        start, stop = stop, m
    return out_y[:stop].copy(), out_x[:stop].copy()


@njit(cache=True)
def _bridge_ends(
    code: np.ndarray,
    ys: np.ndarray,
    xs: np.ndarray,
    end_lut: np.ndarray,
    gap: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Join an end point to the first edge pixel up to ``gap`` px straight ahead of it."""
    h, w = code.shape
    out_y = [ys[i] for i in range(ys.size)]
    out_x = [xs[i] for i in range(xs.size)]
    for i in range(ys.size):
        y, x = ys[i] + 1, xs[i] + 1
        if not end_lut[code[y, x]]:
            continue
        # direction: away from the mean of the neighbours
        sy = 0
        sx = 0
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                if (dy or dx) and code[y + dy, x + dx] & CENTRE:
                    sy -= dy
                    sx -= dx
        ny = 0 if sy == 0 else (1 if sy > 0 else -1)
        nx = 0 if sx == 0 else (1 if sx > 0 else -1)
        if ny == 0 and nx == 0:
            continue
        for k in range(2, gap + 2):
            ty, tx = y + k * ny, x + k * nx
            if not (1 <= ty < h - 1 and 1 <= tx < w - 1):
                break
            if code[ty, tx] & CENTRE:
                for j in range(1, k):
                    _set(code, y + j * ny, x + j * nx, 1)
                    out_y.append(y + j * ny - 1)
                    out_x.append(x + j * nx - 1)
                break
    return np.array(out_y, dtype=np.int32), np.array(out_x, dtype=np.int32)


@njit(cache=True)
def _prune(
    code: np.ndarray,
    ys: np.ndarray,
    xs: np.ndarray,
    end_lut: np.ndarray,
    junction_lut: np.ndarray,
    max_len: int,
) -> None:
    """Remove branches of at most ``max_len`` px that run from an end point to a junction."""
    path_y = np.empty(max_len + 2, dtype=np.int32)
    path_x = np.empty(max_len + 2, dtype=np.int32)
    for i in range(ys.size):
        y, x = ys[i] + 1, xs[i] + 1
        if not end_lut[code[y, x]]:
            continue
        n = 0
        cy, cx = y, x
        spur = False
        while n <= max_len:
            path_y[n] = cy
            path_x[n] = cx
            n += 1
            # next pixel: a neighbour not on the path yet, 4-neighbours first
            on_path = 0
            for j in range(n):
                dy, dx = path_y[j] - cy, path_x[j] - cx
                if -1 <= dy <= 1 and -1 <= dx <= 1:
                    on_path |= 1 << ((dy + 1) * 3 + dx + 1)
            k = _WALK_FIRST[code[cy, cx] & ~on_path & 511]
            by, bx = (cy + _WALK_DY[k], cx + _WALK_DX[k]) if k >= 0 else (-1, -1)
            if by < 0:
                break  # an isolated short line: not a spur
            if junction_lut[code[by, bx]]:
                spur = True
                break
            cy, cx = by, bx
        if spur and n <= max_len:
            for j in range(n):
                _set(code, path_y[j], path_x[j], 0)


@njit(cache=True)
def _clean(
    code: np.ndarray, ys: np.ndarray, xs: np.ndarray, ordered: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Isolated pixel removal (``bwmorph 'clean'``) on the listed pixels, of which the first
    ``ordered`` are in raster order. Returns the pixels still set before it (in list order)
    and after it (in raster order, as edge linking reads them). Removing an isolated pixel
    changes the code of no other edge pixel, so one pass decides them all."""
    n = ys.size
    kept_y = np.empty(n, dtype=np.int32)
    kept_x = np.empty(n, dtype=np.int32)
    left_y = np.empty(n, dtype=np.int32)
    left_x = np.empty(n, dtype=np.int32)
    m = 0
    k = 0
    split = 0  # left[:split] are in raster order
    for i in range(n):
        y, x = ys[i], xs[i]
        c = code[y + 1, x + 1]
        if not c & CENTRE:
            continue
        kept_y[m] = y
        kept_x[m] = x
        m += 1
        if c == CENTRE:
            flip(code, y + 1, x + 1)
            continue
        left_y[k] = y
        left_x[k] = x
        k += 1
        if i < ordered:
            split = k
    # the others (added by bridging) are sorted, then merged in
    w = code.shape[1]
    tail = np.empty(k - split, dtype=np.int64)
    for j in range(split, k):
        tail[j - split] = left_y[j] * w + left_x[j]
    tail.sort()
    out_y = np.empty(k, dtype=np.int32)
    out_x = np.empty(k, dtype=np.int32)
    a = 0
    b = 0
    for j in range(k):
        if b == tail.size or (a < split and left_y[a] * w + left_x[a] < tail[b]):
            out_y[j] = left_y[a]
            out_x[j] = left_x[a]
            a += 1
        else:
            out_y[j] = tail[b] // w
            out_x[j] = tail[b] - out_y[j] * w
            b += 1
    return kept_y[:m].copy(), kept_x[:m].copy(), out_y, out_x


@njit(cache=True)
def codes(ys: np.ndarray, xs: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """The 9-bit neighbourhood codes (int16) of an image of ``shape`` with the foreground
    pixels ``ys, xs``, padded by one background pixel all round (pixel (y, x) is at
    (y + 1, x + 1)): each pixel sets its bit in its 9 neighbours."""
    code = np.zeros((shape[0] + 2, shape[1] + 2), dtype=np.int16)
    for i in range(ys.size):
        flip(code, ys[i] + 1, xs[i] + 1)
    return code


@njit(cache=True)
def _pixels(flat: np.ndarray, n: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the ``n`` nonzero bytes of a flattened image ``w`` wide. Eight
    bytes are tested at once (edges are sparse) and inside a nonzero word the pixel is
    written whatever its value, the count advancing only on edges (no branch to mispredict);
    the row and column of each word's first byte are carried along (no division)."""
    ys = np.empty(n + 8, dtype=np.int32)
    xs = np.empty(n + 8, dtype=np.int32)
    words = flat.size // 8
    packed = flat[: words * 8].view(np.uint64)
    k = 0
    y0, x0 = 0, 0  # of byte 8 j
    for j in range(words):
        if packed[j]:
            y, x = y0, x0
            for t in range(8):
                if x >= w:  # (at most once a word in images 8 or more wide)
                    x -= w
                    y += 1
                ys[k] = y
                xs[k] = x
                k += flat[j * 8 + t] != 0
                x += 1
        x0 += 8
        while x0 >= w:
            x0 -= w
            y0 += 1
    for i in range(words * 8, flat.size):
        ys[k] = i // w
        xs[k] = i - ys[k] * w
        k += flat[i] != 0
    return ys[:n], xs[:n]


def pixels(binary: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows, columns) int32 of the nonzero pixels of a uint8 image, in raster order."""
    img = np.ascontiguousarray(binary, dtype=np.uint8)
    return _pixels(img.ravel(), cv2.countNonZero(img), img.shape[1])


@lru_cache(maxsize=8)
def _masks(camera: Camera, margin: int) -> tuple[np.ndarray, np.ndarray]:
    """(usable mask for the histogram, 0/1; usable mask shrunk by ``margin`` for edges, 0/255)."""
    usable = camera.usable_mask().astype(np.uint8)
    inner = camera.usable_mask()
    if margin:
        r = camera.radius_of(camera.pixel_grid())
        inner = (r >= camera.blind_radius + margin) & (r <= camera.radius - margin)
    return usable, inner.astype(np.uint8) * np.uint8(255)


def equalise(grey: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """Histogram equalisation (``cv2.equalizeHist``'s mapping) over the ``mask`` pixels only."""
    if mask is None:
        return cv2.equalizeHist(grey)
    hist = cv2.calcHist([grey], [0], mask, [256], [0, 256]).ravel()
    cdf = np.cumsum(hist)
    total = cdf[-1]
    first = cdf[np.flatnonzero(hist)[0]] if total else 0.0
    if total - first <= 0:
        return grey.copy()
    lut = np.clip(np.rint((cdf - first) * (255.0 / (total - first))), 0, 255).astype(np.uint8)
    return cv2.LUT(grey, lut)


def canny(equalised: np.ndarray, params: EdgeParams) -> np.ndarray:
    """Gaussian smoothing (explicit, 9 px, sigma 1.85) then OpenCV's Canny (see module doc)."""
    k = params.gaussian_size
    blurred = cv2.GaussianBlur(equalised, (k, k), params.canny_sigma)
    if params.threshold_scale == "opencv":
        return cv2.Canny(
            blurred, params.canny_low, params.canny_high, L2gradient=params.l2_gradient
        )
    dx = cv2.Sobel(blurred, cv2.CV_16S, 1, 0, ksize=3)
    dy = cv2.Sobel(blurred, cv2.CV_16S, 0, 1, ksize=3)
    if params.l2_gradient:
        top = float(np.sqrt((dx.astype(np.float32) ** 2 + dy.astype(np.float32) ** 2).max()))
    else:
        top = float((np.abs(dx.astype(np.int32)) + np.abs(dy.astype(np.int32))).max())
    scale = top / 100.0
    return cv2.Canny(
        dx, dy, params.canny_low * scale, params.canny_high * scale, L2gradient=params.l2_gradient
    )


def to_grey(image: np.ndarray) -> np.ndarray:
    if image.ndim == 2:
        return np.ascontiguousarray(image, dtype=np.uint8)
    if image.ndim == 3 and image.shape[2] == 3:
        return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    raise DoorbenchError(f"image: expected a grey (H, W) or BGR (H, W, 3) array, got {image.shape}")


def morphology_steps(
    edges: np.ndarray, params: EdgeParams
) -> tuple[tuple[tuple[np.ndarray, np.ndarray], ...], np.ndarray]:
    """Thinning, bridging, pruning, isolated-pixel removal on a binary image (nonzero = edge).

    Returns the (rows, columns) of the edge pixels after each step, the last in raster
    order, and the final image's neighbourhood codes (padded by one pixel, see :func:`codes`).
    """
    ys, xs = pixels(edges)
    code = codes(ys, xs, edges.shape)  # the kernels' image
    steps = []
    ys, xs = _thin(code, ys, xs, THIN_LUT_1, THIN_LUT_2)
    steps.append((ys, xs))
    ordered = ys.size  # thinning keeps the raster order; bridging appends
    ys, xs = _bridge(code, ys, xs, BRIDGE_LUT)
    if params.bridge_gap > 1:
        ys, xs = _bridge_ends(code, ys, xs, END_LUT, params.bridge_gap)
    steps.append((ys, xs))
    if params.prune_length:
        _prune(code, ys, xs, END_LUT, JUNCTION_LUT, params.prune_length)
    kept_y, kept_x, ys, xs = _clean(code, ys, xs, ordered)
    steps += [(kept_y, kept_x), (ys, xs)]
    return tuple(steps), code


def morphology(edges: np.ndarray, params: EdgeParams) -> tuple[np.ndarray, ...]:
    """The four images (0/1 uint8) of :func:`morphology_steps`."""
    out = []
    for step in morphology_steps(edges, params)[0]:
        img = np.zeros(edges.shape, np.uint8)
        img[step] = 1
        out.append(img)
    return tuple(out)


def edge_stage(image: np.ndarray, camera: Camera, params: EdgeParams) -> EdgeStage:
    """Posada §2.1 on one frame; edges are kept only inside the usable mirror ring."""
    grey = to_grey(image)
    if grey.shape != (camera.height, camera.width):
        raise DoorbenchError(
            f"image: size {grey.shape[1]}x{grey.shape[0]} does not match the camera "
            f"({camera.width}x{camera.height})"
        )
    usable, inner = _masks(camera, params.mask_margin)
    if params.equalize == "none":
        equalised = grey
    else:
        equalised = equalise(grey, usable if params.equalize == "mask" else None)
    edges = canny(equalised, params)
    np.bitwise_and(edges, inner, out=edges)
    steps, code = morphology_steps(edges, params)
    return EdgeStage(grey, equalised, edges, steps, code)
