"""The reader streams: peak memory while reading does not grow with the recording's length."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

from data_recordings import write_recording

from doorbench.data.reader import open_recording


def peak_bytes(path: Path) -> tuple[int, int]:
    """(frames read, peak traced bytes) of opening ``path`` and reading every frame."""
    tracemalloc.start()
    try:
        n = 0
        for frame in open_recording(path).frames():
            n += frame.image.shape[0] > 0
        return n, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_peak_memory_independent_of_length(tmp_path: Path) -> None:
    # 96x96 noise PNGs (~27 kB each, incompressible) in 64 kB chunks: the long recording
    # holds 4x the frames, ~4x the bytes and chunks of the short one
    short = write_recording(tmp_path / "short.mcap", 40, chunk_size=64 * 1024, noise=True, size=96)
    long = write_recording(tmp_path / "long.mcap", 160, chunk_size=64 * 1024, noise=True, size=96)
    assert long.path.stat().st_size > 3.5 * short.path.stat().st_size
    n_short, peak_short = peak_bytes(short.path)
    n_long, peak_long = peak_bytes(long.path)
    assert (n_short, n_long) == (40, 160)
    # everything held at once would be > 4 MB for the long file; streaming stays flat
    assert peak_long < 1.25 * peak_short + 100_000, (peak_short, peak_long)
    assert peak_long < 0.5 * long.path.stat().st_size
