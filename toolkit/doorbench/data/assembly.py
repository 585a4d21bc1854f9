"""Assemble frames from a time-ordered message stream: each image with its labels (same
stamp) and the nearest message of every side stream (odometry, scan, ground truth, and any
registered in :mod:`doorbench.data.streams`) within the tolerance.

An image waits until the stream has moved past its stamp by the tolerance plus the largest
expected logging delay, so a side message stamped just after the image (but logged later)
is still seen; then the image is decoded and released. Only that short window is held. The
same code assembles frames from every container.

Labels and side messages are found by stamp, so an image whose stamp is in doubt would be
paired silently with another image's labels. Stamp conflicts are therefore caught as the
images arrive (:data:`STAMP_POLICIES` says what is done with them): an exact duplicate
message (same stamp, same bytes) is dropped, as it carries nothing new; two different
images with one stamp (one was given its neighbour's), or a stamp that goes back in time
from the image logged before (swapped stamps), cannot be told apart from the stamps alone.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from doorbench.data.damage import STAMP_CAUSES
from doorbench.data.images import image_pixels
from doorbench.data.pairing import NearestWindow
from doorbench.data.streams import FRAME_FIELDS, side_streams
from doorbench.errors import DoorbenchError
from doorbench.records import Frame, FrameLabels

STAMP_POLICIES = {
    "skip": "every image in a conflict is skipped and named (both images of a duplicate "
    "stamp, both sides of a stamp going back)",
    "keep-first": "the image logged first is kept, the later one skipped and named",
    "error": "the first conflict stops the run with an error",
}


class StampConflict(DoorbenchError):
    """Two images whose stamps cannot both be right, under ``--on-stamp-conflict error``."""


@dataclass(eq=False)
class PendingImage:
    index: int
    stamp_ns: int
    log_time: int
    message: Any  # the image message, pixels still encoded
    digest: bytes = b""  # of the raw record: tells an exact duplicate message


class FrameAssembler:
    """Feed it messages in log-time order; it yields finished frames.

    ``sides``: the side streams the recording has (only those are flagged when missing).
    ``has_labels``: frames without a label for their stamp are flagged.
    ``external``: labels by stamp that win over in-file ones.
    ``wanted``: image indices to decode and yield (None: all).
    ``skip(image, stream, reason)``: called for each frame that cannot be yielded.
    ``on_stamp_conflict``: one of :data:`STAMP_POLICIES`.
    ``size``: (height, width) every image must have (the camera's), or None.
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
        on_stamp_conflict: str = "skip",
        size: tuple[int, int] | None = None,
    ) -> None:
        self.tol, self.delay = tolerance_ns, max_delay_ns
        self.sides, self.has_labels, self.external = sides, has_labels, external
        self.wanted, self.skip = wanted, skip
        self.windows: dict[str, NearestWindow[Any]] = {
            s.name: NearestWindow(tolerance_ns) for s in side_streams()
        }
        self.labels: dict[int, FrameLabels | str] = {}
        self.pending: deque[PendingImage] = deque()
        self.policy, self.size = on_stamp_conflict, size
        self.seen: dict[int, PendingImage] = {}  # recent images by stamp
        self.last: PendingImage | None = None  # the image logged last
        self.conflicts: dict[int, str] = {}  # image index -> why its stamp is in doubt

    def add_image(self, image: PendingImage) -> None:
        """Queue an image, after checking its stamp against the images logged before it."""
        same, last = self.seen.get(image.stamp_ns), self.last
        if same is not None and same.digest == image.digest:
            self.conflicts[image.index] = (
                f"{STAMP_CAUSES['exact_duplicate_messages']} {same.index} (same stamp "
                f"{image.stamp_ns} ns and bytes): counted once"
            )
        elif same is not None:
            self._conflict(
                image,
                same,
                f"{STAMP_CAUSES['duplicate_stamps']} {image.stamp_ns} ns: frames {same.index} "
                f"and {image.index} have it; it cannot be told which labels are whose",
            )
        elif last is not None and image.stamp_ns < last.stamp_ns:
            self._conflict(
                image,
                last,
                f"{STAMP_CAUSES['non_monotonic_stamps']}: frame {image.index} (stamp "
                f"{image.stamp_ns} ns) is logged after frame {last.index} (stamp "
                f"{last.stamp_ns} ns); swapped or wrong stamps cannot be paired with labels",
            )
        self.seen.setdefault(image.stamp_ns, image)
        self.last = image
        self.pending.append(image)

    def _conflict(self, image: PendingImage, earlier: PendingImage, reason: str) -> None:
        if self.policy == "error":
            raise StampConflict(reason)
        self.conflicts[image.index] = reason
        if self.policy == "skip" and any(q is earlier for q in self.pending):
            self.conflicts.setdefault(earlier.index, reason)

    def add_labels(self, stamp_ns: int, labels: FrameLabels | str) -> None:
        """Labels of the image stamped ``stamp_ns``, or why that label record is unusable
        (two different label records for one stamp are: neither can be trusted)."""
        had = self.labels.get(stamp_ns)
        if had is not None and not isinstance(had, str) and had != labels:
            labels = f"two different label records have stamp {stamp_ns} ns"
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
        for stamp in [s for s in self.seen if s < oldest - self.tol]:
            del self.seen[stamp]

    def finish(self) -> Iterator[Frame]:
        while self.pending:
            yield from self._release(self.pending.popleft())

    def _release(self, p: PendingImage) -> Iterator[Frame]:
        conflict = self.conflicts.pop(p.index, None)
        if self.wanted is not None and p.index not in self.wanted:
            return
        if conflict is not None:
            self.skip(p, "image", conflict)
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
        if self.size is not None and image.shape[:2] != self.size:
            h, w = image.shape[:2]
            self.skip(
                p, "image", f"the image is {w}x{h}, the camera's {self.size[1]}x{self.size[0]}"
            )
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
