"""Straight line segments from an image: the paper's split segmentation and two baselines.

``split`` (Posada §2.2, eq. 1-2) decomposes each linked contour. The baselines replace edge
linking and splitting: OpenCV's LSD line segment detector on the equalised image, and the
probabilistic Hough transform on the cleaned edge image. They hand their segments on as
two-point contours, so the rest of the pipeline (classification, selection, merging, double
lines, patterns) is the same for all three and the comparison is of the line stage alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numba import njit

from doorbench.detect.linking import Contours
from doorbench.errors import DoorbenchError
from doorbench.params import NonNegative, Positive, PositiveInt


@dataclass(frozen=True)
class ExtractorParams:
    """Parameters of the baselines (OpenCV's defaults unless said; not in the paper)."""

    lsd_refine: bool = True  # cv2.LSD_REFINE_STD
    lsd_scale: Positive = 0.8  # OpenCV's default
    hough_rho: Positive = 1.0  # px
    hough_theta_deg: Positive = 1.0
    hough_threshold: PositiveInt = 15  # votes
    hough_min_length: NonNegative = 6.0  # px, as the split's minimal segment length
    hough_max_gap: NonNegative = 2.0  # px

    def __post_init__(self) -> None:
        if self.hough_rho <= 0 or self.hough_theta_deg <= 0 or self.hough_threshold < 1:
            raise DoorbenchError(
                "baselines: hough_rho, hough_theta_deg > 0 and hough_threshold >= 1"
            )


@njit(cache=True)
def _split(pts: np.ndarray, starts: np.ndarray, tol: float) -> np.ndarray:
    """Segments of every chain split at its split points, (M, 4) rows (u0, v0, u1, v1)."""
    n = pts.shape[0]
    out = np.empty((max(n, 1), 4))
    stack = np.empty((max(n, 1), 2), dtype=np.int64)
    m = 0
    for c in range(starts.size - 1):
        a, b = starts[c], starts[c + 1] - 1
        if b <= a:
            continue
        top = 0
        stack[0, 0] = a
        stack[0, 1] = b
        top = 1
        while top:
            top -= 1
            i0, i1 = stack[top, 0], stack[top, 1]
            x1, y1 = pts[i0, 0], pts[i0, 1]
            x2, y2 = pts[i1, 0], pts[i1, 1]
            norm = np.sqrt((x1 - x2) ** 2 + (y1 - y2) ** 2)
            best, at = -1.0, -1
            for i in range(i0 + 1, i1):
                x, y = pts[i, 0], pts[i, 1]
                if norm > 1e-12:  # eq. (2)
                    d = abs(x * (y1 - y2) + y * (x2 - x1) + y2 * x1 - y1 * x2) / norm
                else:  # a closed contour: distance to the end point
                    d = np.sqrt((x - x1) ** 2 + (y - y1) ** 2)
                if d > best:
                    best, at = d, i
            if at >= 0 and best >= tol:  # "until all pixels are ... less than 2 pixels"
                # push the second half first so segments come out in chain order
                stack[top, 0] = at
                stack[top, 1] = i1
                stack[top + 1, 0] = i0
                stack[top + 1, 1] = at
                top += 2
            else:
                out[m, 0], out[m, 1] = pts[i0, 0], pts[i0, 1]
                out[m, 2], out[m, 3] = pts[i1, 0], pts[i1, 1]
                m += 1
    return out[:m].copy()


def split_segments(contours: Contours, tolerance: float) -> np.ndarray:
    """Posada §2.2: recursive split at the pixel of maximum orthogonal distance (eq. 2) until
    every pixel lies within ``tolerance`` of its segment. Returns (M, 4) rows (u0, v0, u1, v1)
    whose end points are contour pixels."""
    return _split(np.ascontiguousarray(contours.points), contours.starts, float(tolerance))


def segments_as_contours(segments: np.ndarray) -> Contours:
    """Two-point contours from (M, 4) segments, which splitting leaves as they are."""
    pts = np.asarray(segments, dtype=np.float64).reshape(-1, 2)
    return Contours(pts, np.arange(0, len(pts) + 1, 2, dtype=np.int64))


_LSD: dict[tuple[bool, float], cv2.LineSegmentDetector] = {}


def lsd_segments(equalised: np.ndarray, params: ExtractorParams) -> np.ndarray:
    """OpenCV's LSD (von Gioi et al. 2010) on the equalised grey image; (M, 4) rows."""
    key = (params.lsd_refine, params.lsd_scale)
    if key not in _LSD:
        refine = cv2.LSD_REFINE_STD if params.lsd_refine else cv2.LSD_REFINE_NONE
        _LSD[key] = cv2.createLineSegmentDetector(refine, params.lsd_scale)
    lines = _LSD[key].detect(equalised)[0]
    return np.zeros((0, 4)) if lines is None else lines.reshape(-1, 4).astype(np.float64)


def hough_segments(binary: np.ndarray, params: ExtractorParams) -> np.ndarray:
    """OpenCV's probabilistic Hough transform (Matas et al. 2000) on a binary edge image."""
    lines = cv2.HoughLinesP(
        binary,
        params.hough_rho,
        np.deg2rad(params.hough_theta_deg),
        params.hough_threshold,
        minLineLength=params.hough_min_length,
        maxLineGap=params.hough_max_gap,
    )
    return np.zeros((0, 4)) if lines is None else lines.reshape(-1, 4).astype(np.float64)
