"""A dataset of many recordings: a YAML file listing them, or a folder holding them.

The file (``doorbench eval DATASET.yaml``)::

    defaults:                 # optional: every recording's options unless it gives its own
      tolerance: 0.05
    recordings:
      - path: corridor.mcap   # paths are relative to the dataset file's folder
        labels: corridor.jsonl
        camera: omni.yaml     # FILE#cam1 picks a camchain's camera
        rig: rig.yaml
      - path: lab_bag/        # a rosbag2 directory
        name: lab             # how tables name it (default: the path's name)
        domain: home          # its group in the per-domain table (the kind of building)
        topics: {image: /cam/image_raw/compressed, odom: /odom}
        rate: 10              # a folder of images or a video: frame i at i/rate s

Each entry has the fields of the shared recording options (:mod:`doorbench.data.arguments`),
spelt as the options are without ``--`` (``max_delay`` for ``--max-delay``), and ``topics``
mapping stream names to topics; an entry given as a plain string is its path. Options not
given come from ``defaults``, then from the command line. Unknown keys, a missing recording
and repeated names are errors that name the file and the entry.

A folder (``doorbench eval FOLDER``) is a dataset when it is not itself one recording, that
is when it has no ``metadata.yaml`` (a rosbag2 directory) and no image files (a folder of
images): then its recordings are its MCAP files, ROS 1 bags and videos, and its subfolders
that are rosbag2 directories or folders of images, in name order.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from doorbench.data.arguments import camera_and_rig
from doorbench.data.containers.folder import image_files
from doorbench.data.containers.video import VIDEO_SUFFIXES
from doorbench.data.spec import RecordingSpec
from doorbench.data.streams import STREAMS
from doorbench.data.topics import CORE_NAMES, Topics
from doorbench.errors import DoorbenchError

DATASET_SUFFIXES = (".yaml", ".yml")
FILE_KEYS = ("defaults", "recordings")
# entry key -> RecordingSpec field, for the numbers (all in seconds or hertz, none negative)
NUMBERS = {
    "tolerance": "tolerance_s",
    "max_delay": "max_delay_s",
    "rate": "rate_hz",
    "label_tolerance": "label_tolerance_s",
}
ENTRY_KEYS = ("path", "name", "domain", "labels", "camera", "rig", "topics", *NUMBERS)
RECORDING_SUFFIXES = (".mcap", ".bag", *VIDEO_SUFFIXES)


@dataclass(frozen=True)
class DatasetEntry:
    """One recording of a dataset: the name its tables use, how to read it, and its group
    in the per-domain table ('' when the dataset file gives none)."""

    name: str
    spec: RecordingSpec
    domain: str = ""


def is_dataset(path: Path) -> bool:
    """A dataset file, or a folder that is not itself a recording (module docstring)."""
    if path.suffix.lower() in DATASET_SUFFIXES:
        return True
    return path.is_dir() and not _is_recording_folder(path)


def load_dataset(path: Path, base: RecordingSpec) -> tuple[DatasetEntry, ...]:
    """The recordings of the dataset file or folder ``path``, each read as ``base`` says
    unless its entry says otherwise."""
    if path.is_dir():
        return _from_folder(path, base)
    if not path.is_file():
        raise DoorbenchError(f"{path}: no such dataset file")
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DoorbenchError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(doc, dict) or not isinstance(doc.get("recordings"), list):
        raise DoorbenchError(f"{path}: a dataset file needs a 'recordings' list")
    unknown = sorted(set(doc) - set(FILE_KEYS))
    if unknown:
        raise DoorbenchError(
            f"{path}: unknown key(s) {', '.join(map(str, unknown))}; "
            f"expected {', '.join(FILE_KEYS)}"
        )
    defaults = doc.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise DoorbenchError(f"{path}: 'defaults' must be a mapping of recording options")
    if {"path", "name", "domain"} & set(defaults):
        raise DoorbenchError(f"{path}: 'defaults' cannot give a path, a name or a domain")
    folder = path.parent
    base = _apply(base, defaults, folder, f"{path}: defaults")
    entries = []
    for i, raw in enumerate(doc["recordings"], start=1):
        where = f"{path}: recording {i}"
        item = {"path": raw} if isinstance(raw, str) else raw
        if not isinstance(item, dict) or "path" not in item:
            raise DoorbenchError(f"{where}: expected a path, or a mapping with a 'path' key")
        rec = _resolve(folder, item["path"])
        name = str(item.get("name") or rec.name)
        where = f"{path}: recording {i} ({name})"
        if not rec.exists():
            raise DoorbenchError(f"{where}: no such recording {rec}")
        spec = dataclasses.replace(base, path=rec)
        domain = item.get("domain", "")
        if not isinstance(domain, str):
            raise DoorbenchError(f"{where}: domain: expected a name, got {domain!r}")
        entries.append(DatasetEntry(name, _apply(spec, item, folder, where), domain))
    return _checked(path, entries)


def _apply(spec: RecordingSpec, item: dict[str, Any], folder: Path, where: str) -> RecordingSpec:
    unknown = sorted(set(item) - set(ENTRY_KEYS))
    if unknown:
        raise DoorbenchError(
            f"{where}: unknown key(s) {', '.join(map(str, unknown))}; expected "
            f"{', '.join(ENTRY_KEYS)}"
        )
    changes: dict[str, Any] = {}
    for key, field in NUMBERS.items():
        if key in item:
            changes[field] = _number(item[key], f"{where}: {key}", positive=key == "rate")
    if "labels" in item:
        labels = _resolve(folder, item["labels"])
        if not labels.is_file():
            raise DoorbenchError(f"{where}: no such labels file {labels}")
        changes["labels"] = labels
    if "topics" in item:
        changes["topics"] = _topics(spec.topics, item["topics"], where)
    if "camera" in item or "rig" in item:
        camera = item.get("camera")
        if camera is not None:
            text, hash_, choice = str(camera).partition("#")
            camera = f"{_resolve(folder, text)}{hash_}{choice}"
        rig = _resolve(folder, item["rig"]) if item.get("rig") is not None else None
        try:
            changes["camera"], changes["rig"] = camera_and_rig(camera, rig)
        except DoorbenchError as exc:
            raise DoorbenchError(f"{where}: {exc}") from exc
    return dataclasses.replace(spec, **changes)


def _topics(base: Topics, given: Any, where: str) -> Topics:
    if not isinstance(given, dict):
        raise DoorbenchError(f"{where}: 'topics' must map stream names to topics")
    unknown = sorted(set(given) - set(STREAMS))
    if unknown:
        raise DoorbenchError(
            f"{where}: topics: unknown stream(s) {', '.join(map(str, unknown))}; expected "
            f"{', '.join(STREAMS)}"
        )
    core = {k: str(v) for k, v in given.items() if k in CORE_NAMES}
    extra = dict(base.extra) | {k: str(v) for k, v in given.items() if k not in CORE_NAMES}
    return dataclasses.replace(base, **core, extra=tuple(sorted(extra.items())))


def _number(value: Any, where: str, positive: bool) -> float:
    kind = "a positive" if positive else "a non-negative"
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (positive and value == 0):
        raise DoorbenchError(f"{where}: expected {kind} number, got {value!r}")
    return float(value)


def _resolve(folder: Path, given: Any) -> Path:
    p = Path(str(given)).expanduser()
    return p if p.is_absolute() else folder / p


def _checked(where: Path, entries: list[DatasetEntry]) -> tuple[DatasetEntry, ...]:
    if not entries:
        raise DoorbenchError(f"{where}: the dataset lists no recording")
    seen: dict[str, int] = {}
    for i, e in enumerate(entries, start=1):
        if e.name in seen:
            raise DoorbenchError(
                f"{where}: recordings {seen[e.name]} and {i} are both named {e.name!r}; give "
                "one of them a 'name'"
            )
        seen[e.name] = i
    return tuple(entries)


def _is_recording_folder(folder: Path) -> bool:
    return (folder / "metadata.yaml").exists() or bool(image_files(folder))


def _from_folder(folder: Path, base: RecordingSpec) -> tuple[DatasetEntry, ...]:
    found = [
        p
        for p in sorted(folder.iterdir())
        if (p.is_file() and p.suffix.lower() in RECORDING_SUFFIXES)
        or (p.is_dir() and _is_recording_folder(p))
    ]
    entries = [DatasetEntry(p.name, dataclasses.replace(base, path=p)) for p in found]
    if not entries:
        raise DoorbenchError(
            f"{folder}: no recording in this folder (MCAP files, ROS 1 bags, videos, rosbag2 "
            "directories or folders of images)"
        )
    return _checked(folder, entries)
