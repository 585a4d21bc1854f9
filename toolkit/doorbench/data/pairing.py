"""Nearest-in-time pairing of a side stream (odometry, scan, ground truth) with images.

A frame gets the side message whose stamp is nearest to the image's, but only within the
tolerance; beyond it the frame gets nothing and a flag, never a silently stale pose. The
window is kept short (messages older than the oldest waiting image minus the tolerance are
dropped), so memory does not grow with the recording.
"""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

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
