"""Assemble frames from a time-ordered message stream: each image with its labels (same
stamp) and the nearest odometry, scan and ground truth within the tolerance.

An image waits until the stream has moved past its stamp by the tolerance plus the largest
expected logging delay, so a side message stamped just after the image (but logged later)
is still seen; then the image is decoded and released. Only that short window is held.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from doorbench.data.pairing import NearestWindow
from doorbench.records import Frame, FrameLabels

SIDE_STREAMS = ("odom", "scan", "ground_truth")


@dataclass
class PendingImage:
    index: int
    stamp_ns: int
    log_time: int
    fmt: str
    data: np.ndarray  # still compressed


def decode_image(data: np.ndarray) -> np.ndarray | str:
    """Grey or BGR uint8 image as stored, or why it cannot be used."""
    image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    if image is None:
        return "does not decode"
    if image.dtype != np.uint8:
        return f"is {image.dtype}, not 8-bit"
    if image.ndim == 3 and image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    return image


class FrameAssembler:
    """Feed it messages in log-time order; it yields finished frames.

    ``sides``: the side streams the recording has (only those are flagged when missing).
    ``has_labels``: frames without a label for their stamp are flagged.
    ``external``: labels by stamp that win over in-file ones.
    ``wanted``: image indices to decode and yield (None: all).
    ``skip(image, topic, reason)``: called for each frame that cannot be yielded.
    """

    def __init__(
        self,
        tolerance_ns: int,
        max_delay_ns: int,
        sides: set[str],
        has_labels: bool,
        external: dict[int, FrameLabels] | None,
        wanted: set[int] | None,
        skip: Callable[[PendingImage, str, str], None],
    ) -> None:
        self.tol, self.delay = tolerance_ns, max_delay_ns
        self.sides, self.has_labels, self.external = sides, has_labels, external
        self.wanted, self.skip = wanted, skip
        self.windows: dict[str, NearestWindow[Any]] = {
            k: NearestWindow(tolerance_ns) for k in SIDE_STREAMS
        }
        self.labels: dict[int, FrameLabels | str] = {}
        self.pending: deque[PendingImage] = deque()

    def add_image(self, image: PendingImage) -> None:
        self.pending.append(image)

    def add_labels(self, stamp_ns: int, labels: FrameLabels | str) -> None:
        """Labels of the image stamped ``stamp_ns``, or why that label record is unusable."""
        self.labels[stamp_ns] = labels

    def add_side(self, kind: str, stamp_ns: int, value: Any) -> None:
        self.windows[kind].add(stamp_ns, value)

    def ready(self, log_time: int) -> Iterator[Frame]:
        """Frames that nothing logged at or after ``log_time`` can still change."""
        horizon = log_time - self.delay
        while self.pending and self.pending[0].stamp_ns + self.tol < horizon:
            yield from self._release(self.pending.popleft())
        oldest = self.pending[0].stamp_ns if self.pending else horizon
        for window in self.windows.values():
            window.prune(oldest)
        for stamp in [s for s in self.labels if s < oldest - self.tol]:
            del self.labels[stamp]

    def finish(self) -> Iterator[Frame]:
        while self.pending:
            yield from self._release(self.pending.popleft())

    def _release(self, p: PendingImage) -> Iterator[Frame]:
        if self.wanted is not None and p.index not in self.wanted:
            return
        found = {k: self.windows[k].nearest(p.stamp_ns) for k in SIDE_STREAMS}
        flags = tuple(
            f"no-{k.replace('_', '-')}-within-tolerance"
            for k in SIDE_STREAMS
            if k in self.sides and found[k] is None
        )
        label = self.external.get(p.stamp_ns) if self.external else None
        if label is None and self.has_labels:
            infile = self.labels.get(p.stamp_ns)
            if isinstance(infile, str):
                self.skip(p, "labels", infile)
                return
            label = infile
            flags += ("no-labels-for-stamp",) if label is None else ()
        image = decode_image(p.data)
        if isinstance(image, str):
            self.skip(p, "image", f"{p.fmt or 'compressed'} image {image}")
            return
        yield Frame(
            index=p.index,
            stamp_ns=p.stamp_ns,
            image=image,
            labels=label,
            odom=found["odom"],
            scan=found["scan"],
            ground_truth=found["ground_truth"],
            flags=flags,
        )
