"""Edge linking (Kovesi's contour following) on drawn binary images."""

import cv2
import numpy as np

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
