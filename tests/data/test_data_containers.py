"""Every container doorbench reads, written by the library that defines it (rosbags'
writers, OpenCV's VideoWriter; see repack.py): the same pixels, labels and side messages as
the original MCAP, and the same evaluation counts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import zstandard
from repack import to_folder, to_rosbag1, to_rosbag2, to_split_rosbag2, to_video

from doorbench import config
from doorbench.camera import OmniCamera
from doorbench.data.inspect import format_inspection, inspect
from doorbench.data.reader import open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.summary import summarise
from doorbench.sim.simulate import simulate

CAMERA = OmniCamera.fitted(240)
IMAGES = "/omni/image/compressed"


@pytest.fixture(scope="module")
def original(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small simulated recording (~24 frames, one approach to doors)."""
    path = tmp_path_factory.mktemp("sim") / "sim.mcap"
    simulate(path, scenarios=("approach",), frames=24, seed=3, camera=CAMERA, progress=False)
    return path


@pytest.fixture(scope="module")
def containers(original: Path, tmp_path_factory: pytest.TempPathFactory) -> dict:
    d = tmp_path_factory.mktemp("containers")
    folder, folder_labels = to_folder(original, d / "folder")
    video, video_labels = to_video(original, d / "sim.mkv")
    return {
        "rosbag2 directory (mcap storage)": (to_rosbag2(original, d / "b2mcap", "mcap"), None),
        "rosbag2 directory (sqlite3 storage)": (to_rosbag2(original, d / "b2sql", "sqlite3"), None),
        "rosbag2 directory (mcap storage, 2 files)": (to_split_rosbag2(original, d / "2"), None),
        "ROS 1 bag": (to_rosbag1(original, d / "sim.bag"), None),
        "folder of images": (folder, folder_labels),
        "video file": (video, video_labels),
    }  # fmt: skip


def test_each_container_gives_the_source_frames(original: Path, containers: dict) -> None:
    ref = list(open_recording(original).frames())
    assert len(ref) >= 20
    for kind, (path, labels) in containers.items():
        rec = open_recording(path, labels=labels)
        assert rec.kind.startswith(kind)
        got = list(rec.frames())
        assert len(got) == len(rec) == len(ref), kind
        for a, b in zip(ref, got, strict=True):
            image = b.image if a.image.ndim == b.image.ndim else b.image[:, :, 0]
            assert np.array_equal(a.image, image), kind  # lossless re-packing (FFV1 video)
            assert a.labels == b.labels, kind
        if "rosbag" in kind or "ROS" in kind:  # bags keep every topic
            assert rec.topic_counts() == open_recording(original).topic_counts()
            for a, b in zip(ref, got, strict=True):
                assert (a.stamp_ns, a.odom, a.ground_truth, a.flags) == (
                    b.stamp_ns, b.odom, b.ground_truth, b.flags)  # fmt: skip
                assert np.array_equal(a.scan.ranges, b.scan.ranges, equal_nan=True)  # no-return NaN
        part = list(rec.frames([17, 18, 19]))
        assert [f.index for f in part] == [17, 18, 19], kind
        assert np.array_equal(part[1].image.reshape(-1)[:50], got[18].image.reshape(-1)[:50])


def _counts(path: Path, labels: Path | None) -> dict:
    spec = RecordingSpec(path, labels=labels, camera=CAMERA)
    result = run_dataset(spec, config.Params(), workers=1, progress=False)
    ev = summarise(result)
    split = ev.metrics["frame_by_frame"]["split"]
    return {
        "frames": ev.metrics["frames"],
        "labelled": ev.metrics["labelled_frames"],
        "detections": len(ev.detections),
        "matches": int(ev.matches["matched"].sum()) if "matched" in ev.matches else len(ev.matches),
        "precision": split["precision"],
        "recall": split["recall"],
    }


def test_evaluation_counts_are_the_same_in_every_container(
    original: Path, containers: dict
) -> None:
    want = _counts(original, None)
    assert want["frames"] >= 20 and want["labelled"] == want["frames"] and want["detections"] > 0
    for kind, (path, labels) in containers.items():
        assert _counts(path, labels) == want, kind


# ---- damage and hints -----------------------------------------------------------------------
def test_corrupt_ros1_chunk_keeps_the_rest_and_counts_the_loss(
    containers: dict, tmp_path: Path
) -> None:
    bag, _ = containers["ROS 1 bag"]
    data = bytearray(bag.read_bytes())
    record = data.find(b"op=\x02", len(data) // 2)  # a message record's header, mid-file
    data[record - 8 : record + 8] = b"\xff" * 16
    damaged = tmp_path / "damaged.bag"
    damaged.write_bytes(bytes(data))
    rec = open_recording(damaged)
    whole = open_recording(bag).topic_counts()
    kept = rec.topic_counts()
    lost = rec.damage.lost_messages
    assert rec.damage.damaged and lost
    assert all(kept[t] + lost.get(t, 0) == whole[t] for t in whole)  # every message accounted
    assert 0 < sum(lost.values()) <= 5  # one message record lost, and what rosbags skips with it
    assert len(list(rec.frames())) == kept[IMAGES] >= whole[IMAGES] - 1
    assert any("rosbags stopped reading" in line for line in rec.damage.lines())


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_split_bag_with_a_damaged_file_keeps_the_other(
    original: Path, tmp_path: Path, storage: str
) -> None:
    """The second storage file cut to a third: the first file's messages are all read, the
    second file's are counted lost per topic (from metadata.yaml); without metadata.yaml (a
    recorder killed) the files are still read one by one."""
    bag = to_split_rosbag2(original, tmp_path / "split", storage)
    whole = open_recording(bag)
    first, second = sorted(p for p in bag.iterdir() if p.suffix != ".yaml")
    second.write_bytes(second.read_bytes()[: second.stat().st_size // 3])
    rec = open_recording(bag)
    assert rec.kind == f"rosbag2 directory ({storage} storage, 2 files, 1 readable)"
    kept, lost = rec.topic_counts(), rec.damage.lost_messages
    assert all(kept[t] + lost.get(t, 0) == n for t, n in whole.topic_counts().items())
    assert 0 < kept[IMAGES] < len(whole) and len(list(rec.frames())) == kept[IMAGES]
    assert f"storage file {second.name}" in rec.damage.lines()[0]
    (bag / "metadata.yaml").unlink()
    bare = open_recording(bag)
    assert bare.kind.startswith("rosbag2 directory without metadata.yaml")
    assert len(list(bare.frames())) == kept[IMAGES]
    assert any("ros2 bag reindex" in line for line in bare.damage.lines())


def test_truncated_ros1_bag_and_damaged_sqlite_say_what_to_do(
    containers: dict, tmp_path: Path
) -> None:
    bag, _ = containers["ROS 1 bag"]
    cut = tmp_path / "cut.bag"
    cut.write_bytes(bag.read_bytes()[: bag.stat().st_size // 2])
    with pytest.raises(
        DoorbenchError, match=r"cut\.bag: cannot read the ROS 1 bag.*rosbag reindex"
    ):
        open_recording(cut)
    db = next(containers["rosbag2 directory (sqlite3 storage)"][0].glob("*.db3"))
    lone = tmp_path / "lone.db3"
    lone.write_bytes(db.read_bytes()[: db.stat().st_size // 2])
    with pytest.raises(DoorbenchError, match=r"lone\.db3: cannot read.*\.recover"):
        open_recording(lone)
    with pytest.raises(DoorbenchError, match="open the directory"):
        open_recording(db)


def test_compressed_and_unknown_files_say_what_they_are(original: Path, tmp_path: Path) -> None:
    packed = tmp_path / "sim.mcap.zstd"
    packed.write_bytes(zstandard.ZstdCompressor().compress(original.read_bytes()))
    with pytest.raises(DoorbenchError, match=r"zstd-compressed.*zstd -d sim\.mcap\.zstd"):
        open_recording(packed)
    odd = tmp_path / "notes.txt"
    odd.write_text("hello")
    with pytest.raises(DoorbenchError, match=r"unknown recording format.*rosbag2 directory"):
        open_recording(odd)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(DoorbenchError, match="holds no recording"):
        open_recording(empty)


# ---- image folders ---------------------------------------------------------------------------
def test_folder_stamps_from_csv_or_rate(containers: dict, tmp_path: Path) -> None:
    folder, _ = containers["folder of images"]
    names = sorted(folder.iterdir(), key=lambda p: int(p.stem))[:3]
    plain = tmp_path / "plain"
    plain.mkdir()
    for i, p in enumerate(names):
        (plain / f"frame{i + 1}.jpg").write_bytes(p.read_bytes())
    with pytest.raises(DoorbenchError, match=r"stamps\.csv.*--rate HZ"):
        open_recording(plain)
    rec = open_recording(plain, rate_hz=4.0)
    assert [f.stamp_ns for f in rec.frames()] == [0, 250_000_000, 500_000_000]
    (plain / "stamps.csv").write_text(
        "file,stamp_ns\nframe1.jpg,30\nframe2.jpg,10\nframe3.jpg,20\n"
    )
    frames = list(open_recording(plain).frames())
    assert [f.stamp_ns for f in frames] == [10, 20, 30]
    assert np.array_equal(frames[0].image, list(open_recording(folder).frames())[1].image)
    (plain / "stamps.csv").write_text("file,stamp_ns\nframe1.jpg,30\n")
    with pytest.raises(DoorbenchError, match="2 images have no stamp"):
        open_recording(plain)


def test_inspect_names_the_container(containers: dict) -> None:
    for kind, (path, labels) in containers.items():
        text = format_inspection(inspect(open_recording(path, labels=labels), decode=False))
        assert f"container: {kind}" in text
