"""A rosbag2 directory (``metadata.yaml`` with MCAP or sqlite3 storage, one file or split
into several) or a ROS 1 ``.bag``, read by rosbags' ``AnyReader``.

Opening reads every message once (raw, nothing deserialised): the counts, the log time of
each image, and damage. Where rosbags' reader stops on damage (a truncated sqlite3 file, a
corrupted ROS 1 chunk), what it yielded before is kept, and the messages the bag's own index
announces but that could not be read are counted as lost, per topic, in the same
:class:`~doorbench.data.damage.Damage` report the MCAP reader fills. Message definitions
come from the bag where it has them, else from doorbench's store (ROS 2 Humble plus
doorbench's own). A rosbag2 ``metadata.yaml`` whose ``custom_data`` has ``doorbench.camera``
or ``doorbench.dataset`` (JSON objects of strings) gives those metadata records.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import apsw
import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as Ros1Error
from rosbags.rosbag2 import ReaderError as Ros2Error
from rosbags.typesys.store import Typestore

from doorbench.data import messages as m
from doorbench.data.containers.base import Lost, time_runs
from doorbench.data.damage import Damage, LostBlock
from doorbench.data.streams import STREAMS
from doorbench.errors import DoorbenchError

# what rosbags' readers (and the storage under them) raise on a damaged bag
BAG_ERRORS = (AnyReaderError, Ros1Error, Ros2Error, apsw.Error, OSError, ValueError, KeyError)
CUSTOM_PREFIX = "doorbench."


@dataclass
class RosbagContainer:
    path: Path
    kind: str
    damage: Damage
    types: dict[str, str]
    counts: dict[str, int]
    times: dict[str, list[int]]  # log times of each image topic's messages
    custom: dict[str, dict[str, str]] = field(default_factory=dict)
    sources: list[Path] = field(default_factory=list)  # what rosbags opens: the bag, or its files
    _store: Typestore | None = field(default=None, repr=False, compare=False)
    _ros1: bool = False

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_store": None}  # rebuilt from the bag on first read

    @classmethod
    def open(cls, path: Path) -> RosbagContainer:
        """``path``: a ROS 1 bag, a rosbag2 directory, or a rosbag2 storage file. A rosbag2
        directory whose bag rosbags cannot open whole (a storage file damaged or missing, or
        no metadata.yaml, as when ``ros2 bag record`` was killed) is read file by file:
        each storage file that opens is kept, each that does not is reported lost."""
        info = _info(path)
        try:
            return cls._open([path], path, info, Damage(path=str(path)))
        except BAG_ERRORS as exc:
            files = _storage_files(path, info)
            if len(files) < 1 or (files == [path]):
                raise DoorbenchError(
                    f"{path}: cannot read the {_what(path)} ({exc}){_repair(path, exc)}"
                ) from exc
        damage = Damage(path=str(path))
        if not info:
            damage.notes.append(
                f"{path}: no metadata.yaml (the recorder never finished?): its storage files "
                "were read one by one; `ros2 bag reindex` rebuilds the metadata"
            )
        readable = []
        for file in files:
            try:
                with AnyReader([file], default_typestore=m.typestore()):
                    readable.append(file)
            except BAG_ERRORS as exc:
                damage.lost.append(
                    LostBlock(
                        0, f"rosbags cannot read it ({exc})", place=f"storage file {file.name}"
                    )
                )
        if not readable:
            raise DoorbenchError(
                f"{path}: no storage file of this rosbag2 directory can be read "
                f"({'; '.join(b.reason for b in damage.lost)})"
            )
        return cls._open(readable, path, info, damage)

    @classmethod
    def _open(
        cls, sources: list[Path], path: Path, info: dict[str, Any], damage: Damage
    ) -> RosbagContainer:
        ros1 = path.suffix == ".bag"
        with AnyReader(sources, default_typestore=m.typestore()) as reader:
            types = {c.topic: c.msgtype for c in reader.connections}
            announced = _announced(info) if len(sources) > 1 or sources != [path] else {}
            if not announced:
                for c in reader.connections:
                    announced[c.topic] = announced.get(c.topic, 0) + c.msgcount
            images = {t for t, v in types.items() if v in STREAMS["image"].types}
            counts = dict.fromkeys(types, 0)
            times: dict[str, list[int]] = {t: [] for t in images}
            failures: list[tuple[int | None, int | None, str]] = []
            for conn, log_time, _raw in resilient(reader, [], None, None, failures.append):
                counts[conn.topic] += 1
                if conn.topic in images:
                    times[conn.topic].append(log_time)
        for last, resumed, why in failures:
            span = f"after log time {last / 1e9:.3f} s" if last is not None else "at start"
            damage.lost.append(
                LostBlock(0, f"rosbags stopped reading ({why})", last, resumed, place=span)
            )
        lost = {t: n - counts.get(t, 0) for t, n in announced.items() if n > counts.get(t, 0)}
        damage.lost_messages.update(lost)
        if len(damage.lost) == 1:  # the one piece lost all of it
            damage.lost[0] = dataclasses.replace(damage.lost[0], counts=lost)
        for t in times.values():
            t.sort()
        kind = _kind(path, info, None if sources == [path] else len(sources))
        return cls(
            path, kind, damage, types, counts, times, _custom(path, info), sources, _ros1=ros1
        )

    @property
    def metadata(self) -> dict[str, dict[str, str]]:
        return self.custom

    def topic_types(self) -> dict[str, str]:
        return dict(self.types)

    def topic_counts(self) -> dict[str, int]:
        return dict(self.counts)

    def image_count(self, topic: str) -> int:
        return len(self.times.get(topic, ()))

    def read(
        self, topics: Collection[str], window: Any = None, on_lost: Lost | None = None
    ) -> Iterator[tuple[str, int, Any]]:
        start, stop = window if window is not None else (None, None)
        with AnyReader(self.sources, default_typestore=m.typestore()) as reader:
            self._store = reader.typestore
            conns = [c for c in reader.connections if c.topic in topics]
            if not conns:
                return
            for conn, log_time, raw in resilient(reader, conns, start, stop, lambda _f: None):
                yield conn.topic, log_time, raw  # what cannot be read was counted at open

    def decode(self, topic: str, payload: Any) -> Any:
        if self._store is None:
            with AnyReader(self.sources, default_typestore=m.typestore()) as reader:
                self._store = reader.typestore
        typename = self.types[topic]
        if self._ros1:
            return self._store.deserialize_ros1(payload, typename)
        return self._store.deserialize_cdr(payload, typename)

    def runs(self, image_topic: str, wanted: set[int], margin_ns: int) -> list[tuple[Any, int]]:
        return time_runs(self.times.get(image_topic, []), wanted, margin_ns)


def resilient(
    reader: AnyReader,
    conns: list[Any],
    start: int | None,
    stop: int | None,
    failed: Callable[[tuple[int | None, int | None, str]], None],
) -> Iterator[tuple[Any, int, bytes]]:
    """rosbags' messages, read on past damage: where the reader raises, the earliest later
    start time from which it reads again is found by bisection (to 1 µs) and reading goes
    on from there; ``failed((last good time, resumed at or None, why))`` for each stop."""
    last: int | None = None
    begin = start
    while True:
        try:
            for item in reader.messages(conns, start=begin, stop=stop):
                last = item[1]
                yield item
            return
        except BAG_ERRORS as exc:
            why = f"{type(exc).__name__}: {exc}"
            after = (last if last is not None else (begin or reader.start_time)) + 1
            resumed = _first_readable(reader, conns, after, stop or reader.end_time)
            failed((last, resumed, why))
            if resumed is None:
                return
            begin = resumed


def _readable(reader: AnyReader, conns: list[Any], start: int, stop: int) -> bool:
    try:
        next(iter(reader.messages(conns, start=start, stop=stop)), None)
    except BAG_ERRORS:
        return False
    return True


def _first_readable(reader: AnyReader, conns: list[Any], lo: int, stop: int) -> int | None:
    """Earliest start in [lo, stop) from which reading does not fail at once (None: none)."""
    step = 1_000
    bad, good = lo - 1, None
    while lo + step < stop:  # widen until a start reads
        if _readable(reader, conns, lo + step, stop):
            good = lo + step
            break
        bad, step = lo + step, step * 2
    if good is None:
        return None
    while good - bad > 1_000:  # narrow to the earliest such start
        mid = (bad + good) // 2
        bad, good = (bad, mid) if _readable(reader, conns, mid, stop) else (mid, good)
    return good


def _repair(path: Path, exc: BaseException) -> str:
    text = str(exc)
    if path.suffix == ".bag" and "index" in text.lower():
        return (
            "; its index (at the end of the file) is damaged or missing, as when a recording "
            "is cut short: `rosbag reindex` (ROS 1) rebuilds it"
        )
    if "malformed" in text or "not a database" in text:
        return (
            "; rosbags cannot open this sqlite3 file: `sqlite3 FILE.db3 .recover | sqlite3 "
            "fixed.db3` may save what is left"
        )
    return ""


def _what(path: Path) -> str:
    if path.is_dir():
        return "rosbag2 directory"
    return "ROS 1 bag" if path.suffix == ".bag" else "rosbag2 sqlite3 file"


def _info(path: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` of a rosbag2 directory's metadata.yaml."""
    if not (path / "metadata.yaml").is_file():
        return {}
    info = yaml.safe_load(path.joinpath("metadata.yaml").read_text())
    info = info.get("rosbag2_bagfile_information") if isinstance(info, dict) else None
    return info if isinstance(info, dict) else {}


def _storage_files(path: Path, info: dict[str, Any]) -> list[Path]:
    """The storage files of a rosbag2 directory: those metadata.yaml lists that exist, or,
    without metadata.yaml, every .db3 and .mcap file in name order."""
    if not path.is_dir():
        return [path]
    listed = [path / str(f) for f in info.get("relative_file_paths", ())]
    if listed:
        return [f for f in listed if f.exists()]
    return sorted(p for p in path.iterdir() if p.suffix in (".db3", ".mcap"))


def _announced(info: dict[str, Any]) -> dict[str, int]:
    """Messages per topic that a rosbag2 metadata.yaml says the bag holds."""
    out: dict[str, int] = {}
    for entry in info.get("topics_with_message_count", ()) or ():
        name = entry.get("topic_metadata", {}).get("name")
        if name:
            out[name] = out.get(name, 0) + int(entry.get("message_count", 0))
    return out


def _kind(path: Path, info: dict[str, Any], sources: int | None) -> str:
    """What the container is; ``sources``: storage files read one by one (None: the bag
    was read whole)."""
    if not path.is_dir():
        return _what(path)
    if not info:
        return f"rosbag2 directory without metadata.yaml ({sources} storage files read)"
    store = info.get("storage_identifier", "sqlite3")
    files = len(info.get("relative_file_paths", ())) or 1
    read = "" if sources is None else f", {sources} readable"
    return f"rosbag2 directory ({store} storage" + (f", {files} files{read})" if files > 1 else ")")


def _custom(path: Path, info: dict[str, Any]) -> dict[str, dict[str, str]]:
    """doorbench's metadata records kept in a rosbag2 ``custom_data``."""
    custom = info.get("custom_data") or {}
    out = {}
    for key, value in custom.items():
        if str(key).startswith(CUSTOM_PREFIX):
            try:
                record = json.loads(value)
            except (TypeError, ValueError) as exc:
                raise DoorbenchError(f"{path}: custom_data {key} is not JSON ({exc})") from exc
            out[str(key).removeprefix(CUSTOM_PREFIX)] = {str(k): str(v) for k, v in record.items()}
    return out
