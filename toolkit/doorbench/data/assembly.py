"""Assemble frames from a time-ordered message stream: each image with its labels (same
stamp) and the nearest message of every side stream (odometry, scan, ground truth, and any
registered in :mod:`doorbench.data.streams`) within the tolerance.

An image waits until the stream has moved past its stamp by the tolerance plus the largest
expected logging delay, so a side message stamped just after the image (but logged later)
is still seen; then the image is decoded and released. Only that short window is held. The
same code assembles frames from every container.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from doorbench.data.images import image_pixels
from doorbench.data.pairing import NearestWindow
from doorbench.data.streams import FRAME_FIELDS, side_streams
from doorbench.records import Frame, FrameLabels


@dataclass
class PendingImage:
    index: int
    stamp_ns: int
    log_time: int
    message: Any  # the image message, pixels still encoded


class FrameAssembler:
    """Feed it messages in log-time order; it yields finished frames.

    ``sides``: the side streams the recording has (only those are flagged when missing).
    ``has_labels``: frames without a label for their stamp are flagged.
    ``external``: labels by stamp that win over in-file ones.
    ``wanted``: image indices to decode and yield (None: all).
    ``skip(image, stream, reason)``: called for each frame that cannot be yielded.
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
            s.name: NearestWindow(tolerance_ns) for s in side_streams()
        }
        self.labels: dict[int, FrameLabels | str] = {}
        self.pending: deque[PendingImage] = deque()

    def add_image(self, image: PendingImage) -> None:
        self.pending.append(image)

    def add_labels(self, stamp_ns: int, labels: FrameLabels | str) -> None:
        """Labels of the image stamped ``stamp_ns``, or why that label record is unusable."""
        self.labels[stamp_ns] = labels

    def add_side(self, name: str, stamp_ns: int, value: Any) -> None:
        self.windows[name].add(stamp_ns, value)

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
        found = {k: w.nearest(p.stamp_ns) for k, w in self.windows.items()}
        flags = tuple(
            f"no-{k.replace('_', '-')}-within-tolerance"
            for k in self.windows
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
        image = image_pixels(p.message)
        if isinstance(image, str):
            self.skip(p, "image", image)
            return
        core = {k: v for k, v in found.items() if k in FRAME_FIELDS}
        extra = {k: v for k, v in found.items() if k not in FRAME_FIELDS and v is not None}
        yield Frame(
            index=p.index,
            stamp_ns=p.stamp_ns,
            image=image,
            labels=label,
            flags=flags,
            extra=extra,
            **core,
        )
