"""Edge linking (Kovesi's contour following) on drawn binary images."""

import cv2
import numpy as np
import pytest

from doorbench.detect.edges import END_LUT, JUNCTION_LUT, EdgeParams, morphology
from doorbench.detect.linking import Contours, link_contours, link_edges


def _check_partition(binary: np.ndarray, chains: list[np.ndarray]) -> None:
    pix = {(int(u), int(v)) for c in chains for u, v in c}
    assert sum(len(c) for c in chains) == len(pix), "a pixel is in two chains"
    ys, xs = np.nonzero(binary)
    assert pix == set(zip(xs.tolist(), ys.tolist(), strict=True))
    for c in chains:  # consecutive pixels are 8-neighbours
        assert (np.abs(np.diff(c, axis=0)).max(initial=0)) <= 1


def test_t_junction_gives_three_chains_each_pixel_once() -> None:
    img = np.zeros((40, 60), np.uint8)
    img[10, 5:55] = 1
    img[11:35, 30] = 1
    chains = link_edges(img)
    _check_partition(img, chains)
    assert len(chains) == 3
    assert sorted(len(c) for c in chains) == [24, 24, 26]  # the junction joins one chain


def test_closed_loop_is_one_chain_and_open_curve_runs_end_to_end() -> None:
    img = np.zeros((80, 80), np.uint8)
    cv2.circle(img, (40, 40), 25, 1, 1)
    chains = link_edges(img)
    _check_partition(img, chains)
    assert len(chains) == 1
    arc = np.zeros((80, 80), np.uint8)
    cv2.ellipse(arc, (40, 40), (25, 25), 0, 0, 120, 1, 1)
    (chain,) = link_edges(arc)
    ends = {(int(u), int(v)) for u, v in chain[[0, -1]]}
    ys, xs = np.nonzero(arc)
    degree = {
        (x, y): arc[y - 1 : y + 2, x - 1 : x + 2].sum() - 1
        for x, y in zip(xs.tolist(), ys.tolist(), strict=True)
    }
    assert all(degree[e] == 1 for e in ends)


def test_contours_pack_and_unpack() -> None:
    chains = [np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[5.0, 5.0], [6.0, 5.0], [7.0, 5.0]])]
    packed = Contours.from_list(chains)
    assert len(packed) == 2
    assert all(np.array_equal(a, b) for a, b in zip(packed, chains, strict=True))
    img = np.zeros((10, 10), np.uint8)
    assert len(link_contours(img)) == 0


# neighbour order of a trace: the 4-neighbours, then the diagonals, as (dy, dx)
_STEPS = [(0, 1), (-1, 0), (0, -1), (1, 0), (-1, 1), (-1, -1), (1, -1), (1, 1)]


def _link_reference(img: np.ndarray) -> list[list[tuple[float, float]]]:
    """Plain-Python contour following with sets: chains from the end points, then from each
    junction (a chain of its own if nobody reached it) through each free neighbour, then
    from whatever is left, all in raster order; a trace takes the first free neighbour and
    stops at an end point or next to a junction (taking it if free), the junction it
    started from counting only from its third pixel on."""
    h, w = img.shape
    on = [(int(y), int(x)) for y, x in zip(*np.nonzero(img), strict=True)]
    edge = set(on)

    def code(y: int, x: int) -> int:
        return sum(1 << k for k in range(9) if (y + k // 3 - 1, x + k % 3 - 1) in edge)

    junction = {p for p in on if JUNCTION_LUT[code(*p)]}
    end = {p for p in on if END_LUT[code(*p)]}
    free = set(on)
    chains: list[list[tuple[int, int]]] = []

    def trace(start: tuple[int, int], origin: tuple[int, int] | None) -> None:
        chain, cur = [], start
        while True:
            free.discard(cur)
            chain.append(cur)
            if len(chain) > 1 and cur in end:
                break
            near = [
                q for dy, dx in _STEPS
                if (q := (cur[0] + dy, cur[1] + dx)) in junction and q != start
                and not (q == origin and len(chain) < 3)
            ]  # fmt: skip
            if near:
                if near[0] in free:
                    free.discard(near[0])
                    chain.append(near[0])
                break
            ahead = [q for dy, dx in _STEPS if (q := (cur[0] + dy, cur[1] + dx)) in free]
            if not ahead:
                break
            cur = ahead[0]
        chains.append(chain)

    for p in on:
        if p in end and p not in junction and p in free:
            trace(p, None)
    for p in on:
        if p not in junction:
            continue
        if p in free:
            free.discard(p)
            chains.append([p])
        for dy, dx in _STEPS:
            q = (p[0] + dy, p[1] + dx)
            if q in free:
                trace(q, p)
    for p in on:
        if p in free:
            trace(p, None)
    return [[(float(x), float(y)) for y, x in c] for c in chains]


@pytest.mark.parametrize("seed", range(8))
def test_linking_equals_the_plain_python_trace(seed: int) -> None:
    """Thinned drawings with ends, junctions and loops (the edge stage's morphology)."""
    rng = np.random.default_rng(seed)
    img = np.zeros((50, 70), np.uint8)
    for _ in range(7):
        p, q = rng.integers(0, 50, 2), rng.integers(0, 50, 2)
        cv2.line(img, (int(p[0] * 1.4), int(p[1])), (int(q[0] * 1.4), int(q[1])), 1, 2)
    cv2.circle(img, (int(rng.integers(15, 55)), int(rng.integers(15, 35))), 9, 1, 1)
    binary = morphology(img, EdgeParams())[-1]
    chains = [c.tolist() for c in link_contours(binary)]
    assert chains == [[list(p) for p in c] for c in _link_reference(binary)]
    assert len(chains) > 5
