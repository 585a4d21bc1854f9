"""What every container of a recording offers the reader: its topics and their types and
counts, messages of chosen topics in log-time order, a decoder for them, and what was lost.

A container knows nothing of frames: :class:`doorbench.data.reader.Recording` assembles
frames from any container by the same code. Payloads are opaque to the reader (CDR bytes,
a file name, a video frame); ``decode`` turns one into a ROS message object, so the stream
decoders of :mod:`doorbench.data.streams` read every container alike.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Callable, Collection, Iterator
from pathlib import Path
from typing import Any, Protocol

from doorbench.data.damage import Damage

Lost = Callable[[dict[str, int]], None]
"""Called, at the place in time they would have come, with the messages per topic of a
piece that turned out unreadable while reading."""


class Container(Protocol):
    path: Path
    kind: str  # e.g. "MCAP file", "rosbag2 directory (sqlite3 storage, 2 files)"

    @property
    def damage(self) -> Damage:
        """What could not be read (filled while opening and reading)."""
        ...

    @property
    def metadata(self) -> dict[str, dict[str, str]]:
        """Named key/value records (doorbench's ``camera`` and ``dataset``), where kept."""
        ...

    def topic_types(self) -> dict[str, str]:
        """Topic -> ROS type name of every topic the container defines."""
        ...

    def topic_counts(self) -> dict[str, int]:
        """Messages per topic that can be read."""
        ...

    def image_count(self, topic: str) -> int:
        """Frame indices of ``topic``: its readable images plus those lost whose place in
        the order is known (so indices of later frames stay where they were)."""
        ...

    def read(
        self, topics: Collection[str], window: Any = None, on_lost: Lost | None = None
    ) -> Iterator[tuple[str, int, Any]]:
        """(topic, log time ns, payload) of ``topics`` in log-time order (``window``: one of
        :meth:`runs`' pieces; None: everything)."""
        ...

    def decode(self, topic: str, payload: Any) -> Any:
        """The ROS message of one payload; raises on bytes that do not parse."""
        ...

    def runs(self, image_topic: str, wanted: set[int], margin_ns: int) -> list[tuple[Any, int]]:
        """Pieces to read for the images ``wanted`` (with neighbours ``margin_ns`` around
        them), each with the index of its first image."""
        ...


def time_runs(times: list[int], wanted: set[int], margin_ns: int) -> list[tuple[Any, int]]:
    """One log-time window ``(start, stop)`` covering the images ``wanted`` (``times``: log
    time of every image, sorted) and ``margin_ns`` around them, with its first image index:
    for containers that can read from a time on."""
    if not wanted or not times:
        return []
    lo = times[min(wanted)] - margin_ns
    hi = times[min(max(wanted), len(times) - 1)] + margin_ns + 1
    return [((lo, hi), bisect_left(times, lo))]


class OneImageTopic:
    """What a container of one image stream and nothing else (a folder of images, a video)
    tells the reader: its one topic, its type and count, no metadata."""

    TOPIC: str
    TYPE: str

    def images(self) -> int:
        raise NotImplementedError

    @property
    def metadata(self) -> dict[str, dict[str, str]]:
        return {}

    def topic_types(self) -> dict[str, str]:
        return {self.TOPIC: self.TYPE}

    def topic_counts(self) -> dict[str, int]:
        return {self.TOPIC: self.images()}

    def image_count(self, topic: str) -> int:
        return self.images() if topic == self.TOPIC else 0
