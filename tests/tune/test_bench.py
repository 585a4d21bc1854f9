"""``doorbench bench --only tune`` end to end on a tiny recording: every figure is there and
is a positive number, and the real sweep runs the asked-for configurations (no timings are
asserted: figures come from the benchmark, not from tests)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import pytest

from doorbench.commands import bench

sys.path.insert(0, str(Path(__file__).parent))
from test_command import _recording  # noqa: E402


def test_tune_bench_prints_every_figure(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    rec = _recording(tmp_path / "tiny.mcap", seed=4, n=4)
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    args = parser.parse_args([str(rec), "--only", "tune", "--frames", "4", "--sweep-configs", "3"])
    assert bench.run(args) == 0
    out = capsys.readouterr().out
    rows = dict(re.findall(r"^  (\S.*?)\s{2,}(-?[\d.]+) ", out, flags=re.M))
    for what in (
        "upstream (edges, contours) per frame",
        "cached: one configuration on one frame",
        "speed-up of reuse",
        "sweep of 3 configurations x 4 frames, 2 processes",
        "1000 configs x 1000 frames at that sweep's rate",
        "projected 1000 configs x 1000 frames, 2 cores",
    ):
        assert float(rows[what]) > 0, what
    assert "measure it directly with --frames 1000 --sweep-configs 1000" in out
