"""Containers of a recording, one module per kind, chosen from the path by
:func:`open_container`: an MCAP file (doorbench's damage-surviving reader), a rosbag2
directory or a ROS 1 bag (rosbags), a folder of image files, a video file (OpenCV)."""

from __future__ import annotations

from pathlib import Path

from doorbench.data.containers.base import Container
from doorbench.data.containers.folder import FolderContainer, image_files
from doorbench.data.containers.mcap import McapContainer
from doorbench.data.containers.rosbag import RosbagContainer
from doorbench.data.containers.video import VIDEO_SUFFIXES, VideoContainer
from doorbench.data.mcaprecords import MAGIC
from doorbench.errors import DoorbenchError

ACCEPTED = (
    "an MCAP file (.mcap), a rosbag2 directory (with metadata.yaml; mcap or sqlite3 storage), "
    "a ROS 1 bag (.bag), a folder of image files, or a video file "
    f"({', '.join(VIDEO_SUFFIXES)})"
)
ROS1_MAGIC = b"#ROSBAG V2.0"
SQLITE_MAGIC = b"SQLite format 3\x00"
# compressed wrappers: (magic, what it is, how to undo it)
COMPRESSED = (
    (b"\x28\xb5\x2f\xfd", "zstd-compressed", "zstd -d {name}"),
    (b"\x1f\x8b", "gzip-compressed", "gunzip -k {name}"),
    (b"BZh", "bzip2-compressed", "bunzip2 -k {name}"),
    (b"\x04\x22\x4d\x18", "lz4-compressed", "lz4 -d {name}"),
    (b"\xfd7zXZ\x00", "xz-compressed", "unxz -k {name}"),
    (b"PK\x03\x04", "a zip archive", "unzip {name}"),
)


def open_container(path: Path, verify: bool = True, rate_hz: float | None = None) -> Container:
    """The container at ``path``; a DoorbenchError says what the path is when doorbench
    cannot read it, and what it accepts."""
    if path.is_dir():
        if (path / "metadata.yaml").exists():
            return RosbagContainer.open(path)
        if image_files(path):
            return FolderContainer.open(path, rate_hz)
        if any(p.suffix in (".db3", ".mcap") for p in path.iterdir()):
            return RosbagContainer.open(path)  # a rosbag2 directory without metadata.yaml
        raise DoorbenchError(f"{path}: this folder holds no recording; doorbench reads {ACCEPTED}")
    try:
        with path.open("rb") as f:
            head = f.read(16)
    except OSError as exc:
        raise DoorbenchError(f"{path}: cannot open recording ({exc.strerror})") from exc
    if head.startswith(MAGIC) or (path.suffix == ".mcap" and not _known(head)):
        return McapContainer.open(path, verify=verify)  # says why when it is not MCAP
    if head.startswith(ROS1_MAGIC):
        return RosbagContainer.open(path)
    if path.suffix.lower() in VIDEO_SUFFIXES:
        return VideoContainer.open(path, rate_hz)
    if head.startswith(SQLITE_MAGIC):
        if (path.parent / "metadata.yaml").exists():
            raise DoorbenchError(
                f"{path}: one storage file of the rosbag2 directory {path.parent}: open the "
                "directory, which has the bag's metadata.yaml"
            )
        return RosbagContainer.open(path)  # a lone rosbag2 sqlite3 file
    for magic, what, undo in COMPRESSED:
        if head.startswith(magic):
            raise DoorbenchError(
                f"{path}: the file is {what}; decompress it first "
                f"(`{undo.format(name=path.name)}`), then open what that gives"
            )
    raise DoorbenchError(f"{path}: unknown recording format; doorbench reads {ACCEPTED}")


def _known(head: bytes) -> bool:
    """A known non-MCAP format, whatever the suffix says."""
    magics = (ROS1_MAGIC, SQLITE_MAGIC, *(m for m, _w, _u in COMPRESSED))
    return any(head.startswith(m) for m in magics)


__all__ = ["Container", "open_container"]
