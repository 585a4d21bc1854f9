"""Edge linking by contour following, after Kovesi's ``edgelink`` (Posada §2.1, Fig. 2c).

End points (one transition around the pixel) and junctions (three or more) are found from
the 8-neighbourhood with the tables of :mod:`doorbench.detect.edges`. Chains are then traced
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

from doorbench.detect.edges import END_LUT, JUNCTION_LUT, _code, pixels

# neighbour offsets: the four 4-neighbours first, then the diagonals
_DY = np.array([0, -1, 0, 1, -1, -1, 1, 1], dtype=np.int32)
_DX = np.array([1, 0, -1, 0, 1, -1, -1, 1], dtype=np.int32)


@njit(cache=True)
def _trace(img, kind, near, owner, chain_id, y0, x0, oy, ox, out_y, out_x, m):  # type: ignore[no-untyped-def]
    """Follow a chain from (y0, x0) (next to junction (oy, ox) or -1); append its pixels to
    out_* from index m; return the new m. ``near`` marks the pixels next to a junction."""
    owner[y0, x0] = chain_id
    out_y[m] = y0
    out_x[m] = x0
    m += 1
    n = 1
    y, x = y0, x0
    while True:
        # a neighbouring junction ends the chain (it joins the chain if nobody has it yet);
        # the junction the chain started from counts only once the chain has left it
        for k in range(8 if near[y, x] else 0):
            qy, qx = y + _DY[k], x + _DX[k]
            if kind[qy, qx] == 2 and not (qy == y0 and qx == x0):
                if qy == oy and qx == ox and n < 3:
                    continue
                if owner[qy, qx] < 0:
                    owner[qy, qx] = chain_id
                    out_y[m] = qy
                    out_x[m] = qx
                    m += 1
                return m
        ny, nx = -1, -1
        for k in range(8):  # 4-neighbours first
            qy, qx = y + _DY[k], x + _DX[k]
            if img[qy, qx] and owner[qy, qx] < 0:
                ny, nx = qy, qx
                break
        if ny < 0:
            return m
        owner[ny, nx] = chain_id
        out_y[m] = ny
        out_x[m] = nx
        m += 1
        n += 1
        if kind[ny, nx] == 1:
            return m
        y, x = ny, nx


@njit(cache=True)
def _link(img, ys, xs, end_lut, junction_lut):  # type: ignore[no-untyped-def]
    h, w = img.shape
    n = ys.size
    kind = np.zeros((h, w), dtype=np.uint8)  # 1 end, 2 junction
    for i in range(n):
        c = _code(img, ys[i], xs[i])
        if junction_lut[c]:
            kind[ys[i], xs[i]] = 2
        elif end_lut[c]:
            kind[ys[i], xs[i]] = 1
    near = np.zeros((h, w), dtype=np.uint8)
    for i in range(n):
        if kind[ys[i], xs[i]] == 2:
            near[ys[i] - 1 : ys[i] + 2, xs[i] - 1 : xs[i] + 2] = 1
    owner = np.full((h, w), -1, dtype=np.int32)
    out_y = np.empty(n, dtype=np.int32)
    out_x = np.empty(n, dtype=np.int32)
    starts = np.empty(n + 1, dtype=np.int64)
    m = 0
    chains = 0
    for phase in range(3):
        for i in range(n):
            y, x = ys[i], xs[i]
            if phase == 0:
                if kind[y, x] == 1 and owner[y, x] < 0:
                    starts[chains] = m
                    m = _trace(img, kind, near, owner, chains, y, x, -1, -1, out_y, out_x, m)
                    chains += 1
            elif phase == 1:
                if kind[y, x] == 2:
                    if owner[y, x] < 0:  # a junction nobody reached: a chain of its own
                        owner[y, x] = chains
                        starts[chains] = m
                        out_y[m] = y
                        out_x[m] = x
                        m += 1
                        chains += 1
                    for k in range(8):
                        qy, qx = y + _DY[k], x + _DX[k]
                        if img[qy, qx] and owner[qy, qx] < 0:
                            starts[chains] = m
                            m = _trace(
                                img, kind, near, owner, chains, qy, qx, y, x, out_y, out_x, m
                            )
                            chains += 1
            elif owner[y, x] < 0:
                starts[chains] = m
                m = _trace(img, kind, near, owner, chains, y, x, -1, -1, out_y, out_x, m)
                chains += 1
    starts[chains] = m
    return out_y, out_x, starts[: chains + 1]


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
    img = np.zeros((shape[0] + 2, shape[1] + 2), np.uint8)
    ys, xs = ys.astype(np.int32) + 1, xs.astype(np.int32) + 1
    img[ys, xs] = 1
    out_y, out_x, starts = _link(img, ys, xs, END_LUT, JUNCTION_LUT)
    pts = np.stack([out_x, out_y], axis=1).astype(np.float64) - 1.0
    return Contours(pts, starts)


def link_edges(binary: np.ndarray) -> list[np.ndarray]:
    """Contours (N, 2) float (u, v), ordered along the chain; every edge pixel in one of them."""
    return list(link_contours(binary))
