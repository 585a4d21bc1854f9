"""Edge linking by contour following, after Kovesi's ``edgelink`` (Posada §2.1, Fig. 2c).

End points (one transition around the pixel) and junctions (three or more) are found from
the 8-neighbourhood codes with the tables of :mod:`doorbench.detect.edges` (the edge stage
hands over the codes it kept). A second code per pixel, of its neighbours no chain has
yet, gives the next step of a trace in one table look-up. Chains are then traced
(i) from every end point, (ii) from every unvisited neighbour of every junction, (iii) from
any pixel left over (closed loops). A trace steps to an unvisited neighbour (4-neighbours
first) and stops at an end point or next to a junction. Unlike
Kovesi's lists, where a junction may end several lists, every pixel here belongs to exactly
one chain: a junction belongs to the first chain that reaches it.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from doorbench.detect.edges import (
    CENTRE,
    END_LUT,
    JUNCTION_LUT,
    EdgeStage,
    code_bit,
    codes,
    first_neighbour_table,
    flip,
    pixels,
)

# neighbour offsets: the four 4-neighbours first, then the diagonals; their code bits
_DY = np.array([0, -1, 0, 1, -1, -1, 1, 1], dtype=np.int32)
_DX = np.array([1, 0, -1, 0, 1, -1, -1, 1], dtype=np.int32)
_BIT = np.array([code_bit(dy, dx) for dy, dx in zip(_DY, _DX, strict=True)], dtype=np.int16)
FIRST_LUT = first_neighbour_table(list(zip(_DY, _DX, strict=True)))


@njit(cache=True)
def _link(code, ys, xs, end_lut, junction_lut, first_lut):  # type: ignore[no-untyped-def]
    """Chains of the edge pixels ``ys, xs`` (raster order) of the padded image ``code``.

    ``free`` codes the edge pixels no chain has yet, ``near`` the junctions around each
    pixel (both in the layout of the codes). They are read only at edge pixels, which are
    all set first: no array the size of the image is cleared."""
    n = ys.size
    free = np.empty(code.shape, dtype=np.int16)
    near = np.empty(code.shape, dtype=np.int16)
    ends = np.empty(n, dtype=np.int32)
    junctions = np.empty(n, dtype=np.int32)
    n_ends = 0
    n_junctions = 0
    for i in range(n):
        y, x = ys[i] + 1, xs[i] + 1
        c = code[y, x]
        free[y, x] = c
        near[y, x] = 0
        if junction_lut[c]:
            junctions[n_junctions] = i
            n_junctions += 1
        elif end_lut[c]:
            ends[n_ends] = i
            n_ends += 1
    for j in range(n_junctions):
        flip(near, ys[junctions[j]] + 1, xs[junctions[j]] + 1)
    pts = np.empty((n, 2), dtype=np.float64)
    starts = np.empty(n + 1, dtype=np.int64)
    m = 0
    chains = 0
    # chains start (i) at the end points, (ii) at the junctions' free neighbours (after the
    # junction itself if no chain reached it), (iii) at whatever is left (closed loops)
    for phase in range(3):
        for j in range(n_ends if phase == 0 else n_junctions if phase == 1 else n):
            i = ends[j] if phase == 0 else junctions[j] if phase == 1 else j
            y, x = ys[i] + 1, xs[i] + 1
            if phase == 1 and free[y, x] & CENTRE:  # a junction nobody reached
                starts[chains] = m
                chains += 1
                flip(free, y, x)
                pts[m, 0] = x - 1.0
                pts[m, 1] = y - 1.0
                m += 1
            for k in range(8 if phase == 1 else 1):
                if phase == 1:
                    if not free[y, x] & _BIT[k]:
                        continue
                    y0, x0, oy, ox = y + _DY[k], x + _DX[k], y, x
                else:
                    if not free[y, x] & CENTRE:
                        continue
                    y0, x0, oy, ox = y, x, -1, -1
                starts[chains] = m
                chains += 1
                # trace the chain from (y0, x0) (next to junction (oy, ox) or -1): step
                # to a free neighbour, 4-neighbours first; stop at an end point or next to a
                # junction (which joins the chain if nobody has it yet); the junction the
                # chain started from counts only once the chain has left it
                cy, cx = y0, x0
                length = 0
                while True:
                    flip(free, cy, cx)
                    pts[m, 0] = cx - 1.0
                    pts[m, 1] = cy - 1.0
                    m += 1
                    length += 1
                    if length > 1 and end_lut[code[cy, cx]]:
                        break
                    ny = -1
                    if near[cy, cx]:
                        for q in range(8):
                            if near[cy, cx] & _BIT[q]:
                                qy, qx = cy + _DY[q], cx + _DX[q]
                                if qy == y0 and qx == x0:
                                    continue
                                if qy == oy and qx == ox and length < 3:
                                    continue
                                ny, nx = qy, qx
                                break
                        if ny >= 0:
                            if free[cy, cx] & _BIT[q]:
                                flip(free, ny, nx)
                                pts[m, 0] = nx - 1.0
                                pts[m, 1] = ny - 1.0
                                m += 1
                            break
                    q = first_lut[free[cy, cx]]
                    if q < 0:
                        break
                    cy, cx = cy + _DY[q], cx + _DX[q]
    starts[chains] = m
    return pts, starts[: chains + 1].copy()


@dataclass(frozen=True)
class Contours:
    """Chains of pixels packed in one array: chain i is ``points[starts[i]:starts[i + 1]]``.

    Iterating gives each chain as an (n, 2) float array of (u, v), in order along the chain.
    """

    points: np.ndarray  # (N, 2) float64, (u, v)
    starts: np.ndarray  # (C + 1,) int64

    def __len__(self) -> int:
        return len(self.starts) - 1

    def __iter__(self) -> Iterator[np.ndarray]:
        for a, b in zip(self.starts[:-1], self.starts[1:], strict=True):
            yield self.points[a:b]

    @classmethod
    def from_list(cls, chains: Sequence[np.ndarray]) -> Contours:
        lengths = [len(c) for c in chains]
        starts = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        pts = np.concatenate(chains).astype(np.float64) if chains else np.zeros((0, 2))
        return cls(pts.reshape(-1, 2), starts)


def link_contours(binary: np.ndarray) -> Contours:
    """Link the edge pixels of a binary image (nonzero = edge) into chains."""
    return link_pixels(*pixels(binary), binary.shape)


def link_pixels(ys: np.ndarray, xs: np.ndarray, shape: tuple[int, ...]) -> Contours:
    """Link edge pixels given as rows and columns in raster order (as
    :func:`doorbench.detect.edges.pixels` lists them) in an image of ``shape``."""
    ys, xs = ys.astype(np.int32), xs.astype(np.int32)
    return Contours(*_link(codes(ys, xs, shape), ys, xs, END_LUT, JUNCTION_LUT, FIRST_LUT))


def link_stage(edges: EdgeStage) -> Contours:
    """Link the edge stage's last step, with the neighbourhood codes it keeps."""
    ys, xs = edges.steps[-1]
    return Contours(*_link(edges.codes, ys, xs, END_LUT, JUNCTION_LUT, FIRST_LUT))


def link_edges(binary: np.ndarray) -> list[np.ndarray]:
    """Contours (N, 2) float (u, v), ordered along the chain; every edge pixel in one of them."""
    return list(link_contours(binary))
