"""Nearest-in-time pairing with images: of a side stream (odometry, scan, ground truth), and of
external label records (:func:`match_labels`).

A frame gets the side message whose stamp is nearest to the image's, but only within the
tolerance; beyond it the frame gets nothing and a flag, never a silently stale pose. The
window is kept short (messages older than the oldest waiting image minus the tolerance are
dropped), so memory does not grow with the recording.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from doorbench.errors import DoorbenchError

T = TypeVar("T")


class NearestWindow(Generic[T]):
    """Recent (stamp, value) pairs of one stream."""

    def __init__(self, tolerance_ns: int) -> None:
        self.tolerance_ns = tolerance_ns
        self.items: deque[tuple[int, T]] = deque()

    def add(self, stamp_ns: int, value: T) -> None:
        self.items.append((stamp_ns, value))

    def nearest(self, stamp_ns: int) -> T | None:
        """Value nearest to ``stamp_ns`` within the tolerance; the earlier one on a tie."""
        best: tuple[int, int, T] | None = None
        for stamp, value in self.items:
            gap = abs(stamp - stamp_ns)
            if gap <= self.tolerance_ns and (best is None or (gap, stamp) < best[:2]):
                best = (gap, stamp, value)
        return None if best is None else best[2]

    def prune(self, before_ns: int) -> None:
        """Forget values that no image at or after ``before_ns`` can be paired with."""
        limit = before_ns - self.tolerance_ns
        self.items = deque(item for item in self.items if item[0] >= limit)


# ---- external labels to images --------------------------------------------------------------
@dataclass(frozen=True)
class LabelMatch:
    """Which image each external label record went to (stamps in ns)."""

    tolerance_ns: int
    records: int
    by_image: dict[int, int]  # image stamp -> label stamp
    unmatched: tuple[int, ...] = ()  # label stamps within the tolerance of no image
    nearer_of_two: tuple[int, ...] = ()  # label stamps within it of two images: the nearer won


def frame_period_ns(image_stamps: Sequence[int]) -> int | None:
    """The recording's frame period: the median gap between distinct image stamps."""
    stamps = np.unique(np.asarray(image_stamps, dtype=np.int64))
    return int(np.median(np.diff(stamps))) if len(stamps) > 1 else None


def default_label_tolerance_ns(image_stamps: Sequence[int]) -> int:
    """Half a frame period: a label then lies nearer its own image than any other (0, an
    exact match, when the recording has a single image)."""
    period = frame_period_ns(image_stamps)
    return 0 if period is None else period // 2


def match_labels(
    label_stamps: Sequence[int],
    image_stamps: Sequence[int],
    tolerance_ns: int,
    where: Callable[[int], str],
) -> LabelMatch:
    """Each label record to the image nearest its stamp, within ``tolerance_ns``.

    A record within the tolerance of two images goes to the nearer (and is counted); one
    exactly as near to both, or two records whose nearest image is the same, cannot be told
    apart and are a DoorbenchError naming the records (``where(stamp)`` gives file:line). A
    labels file none of whose records is near an image is an error too, never "0 labelled".
    """
    images = np.unique(np.asarray(image_stamps, dtype=np.int64))
    by_image: dict[int, int] = {}
    unmatched: list[int] = []
    nearer: list[int] = []
    for stamp in sorted(label_stamps):
        i = int(np.searchsorted(images, stamp))
        near = [
            (abs(int(images[j]) - stamp), int(images[j]))
            for j in (i - 1, i)
            if 0 <= j < len(images) and abs(int(images[j]) - stamp) <= tolerance_ns
        ]
        if not near:
            unmatched.append(stamp)
            continue
        near.sort()
        if len(near) == 2 and near[0][0] == near[1][0]:
            raise DoorbenchError(
                f"LABELS: {where(stamp)}: stamp_ns {stamp} is as near to the image stamped "
                f"{near[0][1]} as to the one stamped {near[1][1]} ({near[0][0]} ns); "
                "it cannot be told which image it labels"
            )
        nearer += [stamp] if len(near) == 2 else []
        image = near[0][1]
        if image in by_image:
            other = by_image[image]
            raise DoorbenchError(
                f"LABELS: {where(stamp)}: stamp_ns {stamp} and {where(other)}: stamp_ns {other} "
                f"both label the image stamped {image} (within {_seconds(tolerance_ns)}); keep "
                "one, or give a smaller --label-tolerance"
            )
        by_image[image] = stamp
    if not by_image:
        span = f"{images[0]}..{images[-1]} ns" if len(images) else "nothing (no image)"
        raise DoorbenchError(
            f"LABELS: none of {len(label_stamps)} records is within {_seconds(tolerance_ns)} "
            f"of an image stamp; the recording's images span {span}"
        )
    return LabelMatch(tolerance_ns, len(label_stamps), by_image, tuple(unmatched), tuple(nearer))


def _seconds(ns: int) -> str:
    return f"{ns / 1e9:.6g} s"
