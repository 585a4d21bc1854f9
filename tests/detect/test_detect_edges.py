"""Image processing (Posada §2.1) on binary images the tests draw."""

import cv2
import numpy as np
import pytest

from doorbench.camera import OmniCamera
from doorbench.detect.edges import (
    BRIDGE_LUT,
    CENTRE,
    END_LUT,
    JUNCTION_LUT,
    THIN_LUT_1,
    THIN_LUT_2,
    EdgeParams,
    _bridge_ends,
    codes,
    edge_stage,
    equalise,
    morphology,
    morphology_steps,
    pixels,
)
from doorbench.errors import DoorbenchError

P = EdgeParams()


def _img(shape=(40, 60)) -> np.ndarray:
    return np.zeros(shape, dtype=np.uint8)


def _components(binary: np.ndarray) -> int:
    return cv2.connectedComponents((binary > 0).astype(np.uint8), connectivity=8)[0] - 1


def test_one_pixel_gap_is_bridged_straight_and_diagonal() -> None:
    img = _img()
    img[10, 5:20] = 1
    img[10, 21:35] = 1  # gap at column 20
    for k in range(10):  # a diagonal with a gap at k = 5
        if k != 5:
            img[20 + k, 5 + k] = 1
    *_, cleaned = morphology(img, P)
    assert cleaned[10, 20] == 1 and cleaned[25, 10] == 1
    assert _components(cleaned) == 2


def test_gap_of_a_few_pixels_is_bridged_when_allowed() -> None:
    img = _img()
    img[10, 5:20] = 1
    img[10, 23:40] = 1  # a 3-pixel gap: beyond a 3x3 hit-or-miss
    assert _components(morphology(img, P)[-1]) == 2
    cleaned = morphology(img, EdgeParams(bridge_gap=3))[-1]
    assert _components(cleaned) == 1
    assert cleaned[10, 5:40].all() and cleaned.sum() == 35


def test_parallel_lines_far_apart_are_not_bridged() -> None:
    img = _img()
    img[10, 5:40] = 1
    img[13, 5:40] = 1
    assert np.array_equal(morphology(img, P)[-1], img)


def test_spur_is_pruned_main_line_kept() -> None:
    img = _img()
    img[20, 5:50] = 1
    img[17:20, 30] = 1  # a 3-pixel spur standing on the line at column 30
    _, _, pruned, cleaned = morphology(img, P)
    assert not pruned[17:20, 30].any()
    assert pruned[20, 5:50].all() and pruned.sum() == 45
    long = _img()
    long[20, 5:50] = 1
    long[8:20, 30] = 1  # a 12-pixel branch is longer than prune_length: kept
    assert morphology(long, P)[2][8:20, 30].all()


def test_isolated_pixel_removed() -> None:
    img = _img()
    img[20, 5:50] = 1
    img[5, 5] = 1
    _, _, pruned, cleaned = morphology(img, P)
    assert pruned[5, 5] == 1 and cleaned[5, 5] == 0
    assert cleaned[20, 5:50].all() and cleaned.sum() == 45


def test_thinning_makes_a_thick_line_one_pixel_wide_and_keeps_it_connected() -> None:
    img = _img()
    img[18:22, 5:55] = 1
    thinned = morphology(img, P)[0]
    assert _components(thinned) == 1
    assert (thinned[:, 8:52].sum(axis=0) == 1).all()


def test_masked_equalisation_equals_opencv_on_a_full_mask() -> None:
    rng = np.random.default_rng(1)
    grey = rng.integers(30, 200, (50, 70)).astype(np.uint8)
    full = np.ones_like(grey)
    assert np.array_equal(equalise(grey, full), cv2.equalizeHist(grey))
    assert np.array_equal(equalise(grey, None), cv2.equalizeHist(grey))


def test_edges_stay_inside_the_usable_ring() -> None:
    cam = OmniCamera()
    rng = np.random.default_rng(2)
    img = cv2.GaussianBlur(rng.integers(0, 255, (388, 388)).astype(np.uint8), (0, 0), 3)
    stage = edge_stage(img, cam, P)
    g = cam.pixel_grid()
    r = np.hypot(g[..., 0] - cam.cx, g[..., 1] - cam.cy)
    on = stage.canny > 0
    assert on.any()
    assert r[on].min() >= cam.blind_radius + P.mask_margin
    assert r[on].max() <= cam.radius - P.mask_margin


def test_relative_thresholds_scale_with_the_frame() -> None:
    """Percent-of-maximum thresholds find the same edges at any contrast; OpenCV's do not."""
    cam = OmniCamera()
    img = np.full((388, 388), 100, np.uint8)
    cv2.rectangle(img, (200, 150), (300, 250), 104, -1)  # a 4-grey-level step
    rel = EdgeParams(equalize="none", threshold_scale="relative")
    absolute = EdgeParams(equalize="none")
    # Gaussian-smoothed 4-level step: L1 Sobel peak about 8 * 4 / (sqrt(2 pi) 1.85) ~ 7 < 15
    assert not edge_stage(img, cam, absolute).canny.any()
    assert edge_stage(img, cam, rel).canny.any()


def test_bad_parameters_and_images_are_refused() -> None:
    with pytest.raises(DoorbenchError, match="gaussian_size"):
        EdgeParams(gaussian_size=8)
    with pytest.raises(DoorbenchError, match="canny_low"):
        EdgeParams(canny_low=40, canny_high=30)
    with pytest.raises(DoorbenchError, match="does not match the camera"):
        edge_stage(np.zeros((100, 100), np.uint8), OmniCamera(), P)


def _bridge_once(grid: list[list[int]]) -> np.ndarray:
    img = _img((7, 7))
    img[2:5, 2:5] = np.array(grid)
    return morphology(img, EdgeParams(prune_length=0))[1][2:5, 2:5]


def test_bridge_follows_bwmorph_examples() -> None:
    """MATLAB's documented examples of bwmorph 'bridge' (after thinning leaves them alone)."""
    assert _bridge_once([[1, 0, 0], [1, 0, 1], [0, 0, 1]]).tolist() == [
        [1, 1, 0],
        [1, 1, 1],
        [0, 1, 1],
    ]
    # two corners on one side are bridged by that side's middle pixel, not by the centre
    assert _bridge_once([[1, 0, 1], [0, 0, 0], [0, 0, 0]]).tolist() == [
        [1, 1, 1],
        [0, 0, 0],
        [0, 0, 0],
    ]


def test_neighbourhood_codes_pack_the_3x3_neighbourhood() -> None:
    """Bit k of a pixel's code is its neighbour at (dy, dx) = divmod(k, 3) - 1, built here by
    shifting the image, independently of the kernel's scatter; the codes cover the image
    padded by one pixel (edges may touch the border)."""
    rng = np.random.default_rng(5)
    img = (rng.random((40, 50)) < 0.3).astype(np.uint8)
    shape = (img.shape[0] + 2, img.shape[1] + 2)
    truth = np.zeros(shape, np.int32)
    padded = np.pad(img, 2)
    for k in range(9):
        dy, dx = divmod(k, 3)
        truth += padded[dy : dy + shape[0], dx : dx + shape[1]].astype(np.int32) << k
    assert np.array_equal(codes(*pixels(img), img.shape), truth)


# ---- plain-numpy references of the morphology kernels, on the whole image --------------------


def _codes_reference(img: np.ndarray) -> np.ndarray:
    """Each pixel's 3x3 neighbourhood code (bit k: the neighbour at divmod(k, 3) - 1), by
    shifting the image (unpadded: the image's own size)."""
    padded = np.pad(img.astype(np.int32) != 0, 1).astype(np.int32)
    h, w = img.shape
    out = np.zeros((h, w), np.int32)
    for k in range(9):
        dy, dx = divmod(k, 3)
        out += padded[dy : dy + h, dx : dx + w] << k
    return out


def _until_stable(step, img: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    while True:
        nxt = step(img)
        if np.array_equal(nxt, img):
            return img
        img = nxt


def _thin_reference(img: np.ndarray) -> np.ndarray:
    """Both parallel sub-iterations over the whole image, until nothing changes."""

    def round_(a: np.ndarray) -> np.ndarray:
        for lut in (THIN_LUT_1, THIN_LUT_2):
            a = a & (lut[_codes_reference(a)] == 0)
        return a

    return _until_stable(round_, img != 0)


def _bridge_reference(img: np.ndarray) -> np.ndarray:
    return _until_stable(lambda a: a | (BRIDGE_LUT[_codes_reference(a)] != 0), img != 0)


def _prune_reference(img: np.ndarray, order: list[tuple[int, int]], max_len: int) -> np.ndarray:
    """From each end point in ``order``: walk to the first neighbour not on the path
    (4-neighbours first, each group in raster order); a walk that meets a junction within
    ``max_len`` pixels is a spur and removed."""
    img = img != 0
    h, w = img.shape
    walk = [(-1, 0), (0, -1), (0, 1), (1, 0), (-1, -1), (-1, 1), (1, -1), (1, 1)]

    def code(y: int, x: int) -> int:
        return int(_codes_reference(img[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2])[
            min(y, 1), min(x, 1)
        ])  # fmt: skip

    for y, x in order:
        if not img[y, x] or not END_LUT[code(y, x)]:
            continue
        path, spur = [(y, x)], False
        while len(path) <= max_len:
            cy, cx = path[-1]
            ahead = [
                (cy + dy, cx + dx) for dy, dx in walk
                if 0 <= cy + dy < h and 0 <= cx + dx < w and img[cy + dy, cx + dx]
                and (cy + dy, cx + dx) not in path
            ]  # fmt: skip
            if not ahead:
                break
            if JUNCTION_LUT[code(*ahead[0])]:
                spur = True
                break
            path.append(ahead[0])
        if spur and len(path) <= max_len:
            for p in path:
                img[p] = False
    return img


def _clean_reference(img: np.ndarray) -> np.ndarray:
    return (img != 0) & (_codes_reference(img) != CENTRE)


def _drawn(seed: int) -> np.ndarray:
    """A small binary image of thick strokes, blobs, spurs, gaps and lone pixels."""
    rng = np.random.default_rng(seed)
    img = np.zeros((48, 64), np.uint8)
    for _ in range(8):
        p, q = rng.integers(2, 46, 2), rng.integers(2, 46, 2)
        width = int(rng.integers(1, 4))
        cv2.line(img, (int(p[0] * 1.3), int(p[1])), (int(q[0] * 1.3), int(q[1])), 1, width)
    img[rng.random(img.shape) < 0.02] = 1
    img[rng.random(img.shape) < 0.05] = 0
    img[:, [0, -1]] = rng.random((48, 2)) < 0.3  # edges touching the border
    return img


@pytest.mark.parametrize("seed", range(6))
def test_morphology_kernels_equal_whole_image_references(seed: int) -> None:
    """Each step of the morphology (kernels visiting edge pixels only, with codes kept in
    step) equals its plain-numpy formulation over the whole image."""
    img = _drawn(seed)
    ys, xs = pixels(img)
    assert [ys.tolist(), xs.tolist()] == [a.tolist() for a in np.nonzero(img)]
    (thin, bridge, prune, clean), _ = morphology_steps(img, P)
    drawn = [np.zeros(img.shape, bool) for _ in range(4)]
    for d, (y, x) in zip(drawn, (thin, bridge, prune, clean), strict=True):
        d[y, x] = True
    assert np.array_equal(drawn[0], _thin_reference(img))
    assert np.array_equal(drawn[1], _bridge_reference(drawn[0]))
    order = list(zip(bridge[0].tolist(), bridge[1].tolist(), strict=True))
    assert np.array_equal(drawn[2], _prune_reference(drawn[1], order, P.prune_length))
    assert np.array_equal(drawn[3], _clean_reference(drawn[2]))
    assert [a.tolist() for a in clean] == [a.tolist() for a in np.nonzero(drawn[3])]


# ---- the end-point bridge (bridge_gap > 1) against a plain-Python reference -----------------

_RING = ((-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1))  # around


def _is_end(img: np.ndarray, y: int, x: int) -> bool:
    """Kovesi's end point: set, with one 0 -> 1 transition going round its 8 neighbours."""
    h, w = img.shape
    ring = [bool(0 <= y + dy < h and 0 <= x + dx < w and img[y + dy, x + dx]) for dy, dx in _RING]
    return (
        bool(img[y, x])
        and sum(not a and b for a, b in zip(ring, ring[1:] + ring[:1], strict=True)) == 1
    )


def _bridge_ends_reference(
    img: np.ndarray, order: list[tuple[int, int]], gap: int
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Each end point in ``order``, as the image stands when it is reached, looks straight
    ahead (away from the sum of its neighbours' offsets, one step in each axis) up to ``gap``
    background pixels; if the next pixel after them is set, the gap between is filled."""
    img = img.astype(bool).copy()
    out = list(order)
    h, w = img.shape
    for y, x in order:
        if not _is_end(img, y, x):
            continue
        sy = -sum(
            dy for dy, dx in _RING if 0 <= y + dy < h and 0 <= x + dx < w and img[y + dy, x + dx]
        )
        sx = -sum(
            dx for dy, dx in _RING if 0 <= y + dy < h and 0 <= x + dx < w and img[y + dy, x + dx]
        )
        ny, nx = (sy > 0) - (sy < 0), (sx > 0) - (sx < 0)
        if ny == 0 and nx == 0:
            continue
        for k in range(2, gap + 2):
            ty, tx = y + k * ny, x + k * nx
            if not (0 <= ty < h and 0 <= tx < w):
                break
            if img[ty, tx]:
                for j in range(1, k):
                    img[y + j * ny, x + j * nx] = True
                    out.append((y + j * ny, x + j * nx))
                break
    return img, out


def _bridge_ends_kernel(img: np.ndarray, gap: int) -> tuple[np.ndarray, list[tuple[int, int]]]:
    ys, xs = pixels(img)
    code = codes(ys, xs, img.shape)
    by, bx = _bridge_ends(code, ys, xs, END_LUT, gap)
    return (code[1:-1, 1:-1] & CENTRE) != 0, list(zip(by.tolist(), bx.tolist(), strict=True))


def _segments(*runs: tuple[int, int, int, int, int]) -> np.ndarray:
    """Thin lines: (y, x, dy, dx, n) is n pixels from (y, x) in steps of (dy, dx)."""
    img = _img((24, 30))
    for y, x, dy, dx, n in runs:
        for k in range(n):
            img[y + k * dy, x + k * dx] = 1
    return img


GAP = 3
BRIDGE_CASES = {
    # name: (image, the pixels the bridge adds)
    "collinear, gap at the tolerance": (
        _segments((10, 3, 0, 1, 6), (10, 12, 0, 1, 6)), [(10, 9), (10, 10), (10, 11)],
    ),
    "collinear, gap one beyond the tolerance": (_segments((10, 3, 0, 1, 6), (10, 13, 0, 1, 6)), []),
    "parallel but offset one row": (_segments((10, 3, 0, 1, 6), (11, 11, 0, 1, 6)), []),
    "diagonal, gap of two": (_segments((2, 2, 1, 1, 5), (9, 9, 1, 1, 5)), [(7, 7), (8, 8)]),
    "pointing at the side of a line (a T)": (
        _segments((3, 10, 1, 0, 5), (10, 4, 0, 1, 13)), [(8, 10), (9, 10)],
    ),
    "pointing out of the image": (_segments((10, 25, 0, 1, 5)), []),
    "a lone pixel (no direction)": (_segments((5, 5, 0, 1, 1)), []),
}  # fmt: skip


@pytest.mark.parametrize("name", BRIDGE_CASES)
def test_end_point_bridge_equals_its_reference(name: str) -> None:
    img, added = BRIDGE_CASES[name]
    got_img, got_order = _bridge_ends_kernel(img, GAP)
    ref_img, ref_order = _bridge_ends_reference(img, list(zip(*np.nonzero(img), strict=True)), GAP)
    assert np.array_equal(got_img, ref_img)
    assert got_order == [(int(y), int(x)) for y, x in ref_order]
    truth = img.astype(bool)
    truth[tuple(np.array(added, int).reshape(-1, 2).T)] = True
    assert np.array_equal(got_img, truth)  # the case's own truth: exactly these pixels added


@pytest.mark.parametrize("seed", range(4))
def test_end_point_bridge_equals_its_reference_on_thinned_drawings(seed: int) -> None:
    thin = morphology(_drawn(seed), EdgeParams(prune_length=0))[0]
    for gap in (2, 4):
        got_img, got_order = _bridge_ends_kernel(thin, gap)
        ref_img, ref_order = _bridge_ends_reference(
            thin, list(zip(*np.nonzero(thin), strict=True)), gap
        )
        assert np.array_equal(got_img, ref_img)
        assert got_order == [(int(y), int(x)) for y, x in ref_order]
