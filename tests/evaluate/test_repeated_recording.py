"""The memory benchmark's long recording: a short one repeated as new visits, each frame with
its own labels (benchmark issue, item 4)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from eval_recording import write_recording

from doorbench.benchmarks.memory import repeated
from doorbench.data.spec import RecordingSpec


def test_repeats_are_new_visits_with_the_frames_own_labels(tmp_path: Path) -> None:
    source = RecordingSpec(write_recording(tmp_path / "short.mcap", frames=3))
    long = repeated(source, 8, tmp_path / "long.mcap")
    src = list(source.open().frames())
    out = list(long.open().frames())
    assert len(out) == 8
    span = src[-1].stamp_ns - src[0].stamp_ns + (src[1].stamp_ns - src[0].stamp_ns)
    for i, f in enumerate(out):
        k, s = divmod(i, 3)
        assert f.stamp_ns == src[s].stamp_ns + k * span  # stamps run on
        assert f.odom is not None and src[s].odom is not None
        assert f.odom.stamp_ns == src[s].odom.stamp_ns + k * span
        assert f.odom.pose == src[s].odom.pose
        seq = src[s].labels.sequence if src[s].labels else ""
        assert f.labels == dataclasses.replace(
            src[s].labels, sequence=seq if k == 0 else f"{seq}~{k}"
        )
    assert [f.stamp_ns for f in out] == sorted({f.stamp_ns for f in out})
