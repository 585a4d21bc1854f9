"""A folder of image files, one frame each, as one ``sensor_msgs/msg/CompressedImage`` topic.

The time of each image comes, in this order of precedence, from ``--rate HZ`` (frame ``i``
at ``i / HZ`` s, files in natural name order), from a ``stamps.csv`` beside the images
(columns ``file,stamp_ns``; every image listed), or from the file names themselves when every
name is an integer number of nanoseconds (``1700000000123456789.png``). Anything OpenCV
decodes is read; a file that does not decode is a skipped frame, named.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from doorbench.data import messages as m
from doorbench.data.containers.base import Lost, OneImageTopic, time_runs
from doorbench.data.damage import Damage
from doorbench.errors import DoorbenchError

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm")
TOPIC = "/images"
TYPE = "sensor_msgs/msg/CompressedImage"
STAMPS_FILE = "stamps.csv"


def image_files(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES]


def _natural(path: Path) -> list[Any]:
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", path.name)]


def _from_csv(folder: Path, files: list[Path]) -> list[tuple[int, Path]]:
    table = folder / STAMPS_FILE
    by_name = {p.name: p for p in files}
    out = []
    with table.open(newline="") as f:
        rows = csv.DictReader(f)
        if not rows.fieldnames or not {"file", "stamp_ns"} <= set(rows.fieldnames):
            raise DoorbenchError(f"{table}: expected the columns file,stamp_ns")
        for line, row in enumerate(rows, start=2):
            name, stamp = row["file"].strip(), row["stamp_ns"].strip()
            if name not in by_name:
                raise DoorbenchError(f"{table} line {line}: no image file {name!r} in {folder}")
            if not stamp.isdigit():
                raise DoorbenchError(
                    f"{table} line {line}: stamp_ns {stamp!r} is not an integer of nanoseconds"
                )
            out.append((int(stamp), by_name.pop(name)))
    if by_name:
        some = ", ".join(sorted(by_name)[:3])
        raise DoorbenchError(f"{table}: {len(by_name)} images have no stamp (e.g. {some})")
    return out


def stamped_files(folder: Path, rate_hz: float | None) -> list[tuple[int, Path]]:
    """(stamp ns, file) of every image, in time order."""
    files = image_files(folder)
    if not files:
        raise DoorbenchError(
            f"{folder}: no image files ({', '.join(IMAGE_SUFFIXES)}) in this folder"
        )
    if rate_hz is not None:
        if not rate_hz > 0:
            raise DoorbenchError(f"--rate: expected a positive frame rate, got {rate_hz}")
        ordered = sorted(files, key=_natural)
        return [(round(i * 1e9 / rate_hz), p) for i, p in enumerate(ordered)]
    if (folder / STAMPS_FILE).exists():
        stamped = _from_csv(folder, files)
    elif all(p.stem.isdigit() for p in files):
        stamped = [(int(p.stem), p) for p in files]
    else:
        raise DoorbenchError(
            f"{folder}: cannot tell when each image was taken: name the files by their "
            f"integer-nanosecond stamps, add {STAMPS_FILE} (columns file,stamp_ns), or pass "
            "--rate HZ"
        )
    stamped.sort()
    dup = [s for (s, _), (t, _) in zip(stamped, stamped[1:], strict=False) if s == t]
    if dup:
        raise DoorbenchError(f"{folder}: two images have the same stamp {dup[0]} ns")
    return stamped


@dataclass
class FolderContainer(OneImageTopic):
    TOPIC = TOPIC
    TYPE = TYPE

    path: Path
    files: list[tuple[int, Path]]
    kind: str = field(init=False)
    damage: Damage = field(init=False)

    def __post_init__(self) -> None:
        self.damage = Damage(path=str(self.path))
        self.kind = f"folder of images ({len(self.files)} files)"

    @classmethod
    def open(cls, path: Path, rate_hz: float | None = None) -> FolderContainer:
        return cls(path, stamped_files(path, rate_hz))

    def images(self) -> int:
        return len(self.files)

    def read(
        self, topics: Collection[str], window: Any = None, on_lost: Lost | None = None
    ) -> Iterator[tuple[str, int, Any]]:
        if TOPIC not in topics:
            return
        start, stop = window if window is not None else (None, None)
        for stamp, file in self.files:
            if (start is None or stamp >= start) and (stop is None or stamp < stop):
                yield TOPIC, stamp, (stamp, file)

    def decode(self, topic: str, payload: Any) -> Any:
        stamp, file = payload
        fmt = Path(file).suffix.lower().lstrip(".").replace("jpg", "jpeg")
        return m.compressed_image_msg(stamp, Path(file).read_bytes(), fmt)

    def runs(self, image_topic: str, wanted: set[int], margin_ns: int) -> list[tuple[Any, int]]:
        return time_runs([s for s, _ in self.files], wanted, margin_ns)
