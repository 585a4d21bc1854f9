"""Damaged recordings never change a figure silently.

Seeded bit flips over every region of a small MCAP file (chunk headers, chunk data, metadata,
message indexes, the summary, header and footer; the regions found by the mcap library's
record reader), truncations at many points and the crafted stamp cases. Each case must end
in one of two ways: a clear one-line DoorbenchError, or frames identical to the clean
run's (by stamp: image, labels, side messages; each stamp once) with whatever is missing
reported in ``Recording.damage``. Anything else is *silent* and fails the suite.

``python tests/data/test_data_fuzz.py`` prints the counts (cases, clear errors,
identical-with-loss-reported, identical-with-nothing-lost, silent).
"""

from __future__ import annotations

import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np
from data_recordings import write_recording
from mcap_regions import regions

from doorbench.data import messages as m
from doorbench.data.reader import open_recording
from doorbench.data.streams import STREAMS
from doorbench.data.writer import RecordingWriter
from doorbench.errors import DoorbenchError
from doorbench.records import Frame

FLIPS, CUTS, FRAMES, SEED = 60, 20, 12, 18


SIDES = {
    "labels": "no-labels-for-stamp",
    "odom": "no-odom-within-tolerance",
    "scan": "no-scan-within-tolerance",
    "ground_truth": "no-ground-truth-within-tolerance",
}


def _faithful(f: Frame, clean: Frame, same_index: bool) -> bool:
    """The clean run's frame, except that what was lost with a chunk is missing, unknown and
    flagged (labels None is unknown, not "no door"): never a different value."""
    if (same_index and f.index != clean.index) or not np.array_equal(f.image, clean.image):
        return False
    flags = set(clean.flags)
    for field, flag in SIDES.items():
        got, want = getattr(f, field), getattr(clean, field)
        if got is None and want is not None:  # flagged, or its whole stream is gone
            flags.add(flag)
        elif field == "scan" and got is not None:
            if not np.array_equal(got.ranges, want.ranges, equal_nan=True):
                return False
        elif got != want:
            return False
    return set(f.flags) <= flags and set(clean.flags) <= set(f.flags)


def _outcome(
    path: Path, clean: dict[int, Frame], camera: object, description: dict, same_index: bool
) -> str:
    """``error``, ``reported`` (identical frames, loss reported), ``intact`` (identical,
    nothing lost) or ``silent: why``."""
    try:
        rec = open_recording(path)
        frames = list(rec.frames())
        try:
            cam = rec.camera
        except DoorbenchError as exc:  # the frames are still read with --camera
            assert "\n" not in str(exc), str(exc)
            cam = camera
    except DoorbenchError as exc:
        assert "\n" not in str(exc) and str(exc), repr(exc)
        return "error"
    stamps = [f.stamp_ns for f in frames]
    if len(set(stamps)) != len(stamps):
        return "silent: a frame counted twice"
    for f in frames:
        if f.stamp_ns not in clean or not _faithful(f, clean[f.stamp_ns], same_index):
            return f"silent: frame {f.index} differs from the clean run"
    changed = cam != camera or rec.description != description
    if changed and not rec.damage.damaged:
        return "silent: the camera or dataset metadata changed"
    if len(frames) < len(clean) or changed or rec.damage.damaged:
        return "reported" if rec.damage.damaged else "silent: frames lost, nothing reported"
    return "intact"


def _stamp_cases(folder: Path) -> list[tuple[str, Path, dict[int, Frame], object]]:
    """The crafted stamp cases, each with its clean twin's frames by stamp."""
    base = write_recording(folder / "base.mcap", 6)
    clean_rec = open_recording(base.path)
    clean = {f.stamp_ns: f for f in clean_rec.frames()}
    cases = []
    for name in ("neighbours-stamp", "exact-duplicate", "swapped-stamps"):
        path = folder / f"{name}.mcap"
        description = {"seed": "7", "schema": "1"}
        with RecordingWriter(path, clean_rec.camera, description, image_format="png") as w:
            order = [f for f in base.frames]
            for i, f in enumerate(order):
                stamp = f.stamp_ns
                if name == "neighbours-stamp" and i == 2:
                    stamp = order[3].stamp_ns
                if name == "swapped-stamps" and i in (2, 3):
                    stamp = order[5 - i].stamp_ns
                msg = m.compressed_image_msg(stamp, w.encode_image(f.image), "png")
                for _ in range(2 if name == "exact-duplicate" and i == 2 else 1):
                    w.write_message(w.topics.image, STREAMS["image"].type, f.stamp_ns, msg)
                w.write_message(
                    w.topics.labels, STREAMS["labels"].type, f.stamp_ns,
                    m.labels_msg(f.stamp_ns, f.labels))  # fmt: skip
                for s in ("odom", "scan", "ground_truth"):
                    w.write(s, f.stamp_ns, getattr(f, s))
        cases.append((name, path, clean, clean_rec.camera))
    return cases


def run_cases(folder: Path) -> tuple[Counter[str], list[str]]:
    """Every case's outcome: counts by kind, and the silent ones named."""
    written = write_recording(folder / "clean.mcap", FRAMES, chunk_size=4096)
    rec = open_recording(written.path)
    clean = {f.stamp_ns: f for f in rec.frames()}
    assert len(clean) == FRAMES and not rec.damage.damaged
    camera, description = rec.camera, rec.description
    data = written.path.read_bytes()
    spans = regions(written.path)
    kinds = sorted({r.kind for r in spans})
    rng = np.random.default_rng(SEED)
    cases: list[tuple[str, bytes]] = []
    for i in range(FLIPS):  # every kind of region in turn, a random bit of a random record
        of_kind = [r for r in spans if r.kind == kinds[i % len(kinds)]]
        region = of_kind[rng.integers(len(of_kind))]
        at = int(rng.integers(region.start, region.end))
        flipped = bytearray(data)
        flipped[at] ^= 1 << int(rng.integers(8))
        cases.append((f"flip {region.kind} byte {at}", bytes(flipped)))
    for k in range(1, CUTS + 1):
        cut = len(data) * k // (CUTS + 1)
        cases.append((f"truncated at byte {cut}", data[:cut]))
    counts: Counter[str] = Counter()
    silent = []
    path = folder / "case.mcap"
    for name, content in cases:
        path.write_bytes(content)
        outcome = _outcome(path, clean, camera, description, True)
        counts[outcome.split(":")[0]] += 1
        if outcome.startswith("silent"):
            silent.append(f"{name}: {outcome}")
    for name, crafted, stamp_clean, cam in _stamp_cases(folder):
        outcome = _outcome(crafted, stamp_clean, cam, {"seed": "7", "schema": "1"}, False)
        counts[outcome.split(":")[0]] += 1
        if outcome != "reported":  # each crafted case loses frames, and must say so
            silent.append(f"{name}: {outcome}")
    return counts, silent


def test_no_damage_changes_a_frame_silently(tmp_path: Path) -> None:
    counts, silent = run_cases(tmp_path)
    print(_summary(counts))
    assert not silent, silent
    assert sum(counts.values()) == FLIPS + CUTS + 3
    assert counts["error"] and counts["reported"]  # both ways out are exercised


def _summary(counts: Counter[str]) -> str:
    return (
        f"fuzz: {sum(counts.values())} cases, {counts['error']} clear errors, "
        f"{counts['reported']} identical with the loss reported, {counts['intact']} identical "
        f"with nothing lost, {counts['silent']} silent"
    )


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        counts, silent = run_cases(Path(tmp))
    print(_summary(counts))
    print("\n".join(silent))
    sys.exit(1 if silent else 0)
