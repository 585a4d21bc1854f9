"""``doorbench compare``: figures side by side and paired bootstrap intervals that call a
large difference significant and no difference not significant."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from doorbench.cli import main
from doorbench.evaluate.compare import frame_counts, paired_differences

SHA = "0" * 64


def _folder(root: Path, name: str, outcomes: list[str]) -> Path:
    """A report folder with one match row per frame, as ``doorbench eval`` writes them."""
    out = root / name
    out.mkdir()
    rows = [{"extractor": "split", "run": "configured", "frame": i, "outcome": o}
            for i, o in enumerate(outcomes)]  # fmt: skip
    pd.DataFrame(rows).to_csv(out / "matches.csv", index=False)
    tp = outcomes.count("tp")
    recall = tp / (tp + outcomes.count("fn"))
    metrics = {
        "schema": "eval-metrics-1",
        "inputs": {"recording": {"path": "r.mcap", "bytes": 1, "sha256": SHA}, "labels": None},
        "frame_by_frame": {"split": {"recall": {"value": recall, "k": tp, "n": len(outcomes)}}},
    }
    (out / "metrics.json").write_text(json.dumps(metrics))
    return out


def test_a_large_difference_is_significant_and_none_is_not(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a = _folder(tmp_path, "a", ["tp"] * 60)
    b = _folder(tmp_path, "b", ["tp", "fn"] * 30)  # recall 1.0 -> 0.5
    c = _folder(tmp_path, "c", ["tp"] * 60)
    out = tmp_path / "cmp"
    assert main(["compare", str(a), str(b), str(c), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    diffs = pd.read_csv(out / "differences.csv")
    recall = diffs[diffs.figure == "recall"].set_index("run")
    assert recall.loc[str(b), "difference"] == pytest.approx(-0.5)
    assert bool(recall.loc[str(b), "significant"]) and not bool(recall.loc[str(c), "significant"])
    assert recall.loc[str(b), "high"] < 0
    assert "significant" in printed and (out / "compare.html").exists()
    side = pd.read_csv(out / "compare.csv", index_col=0)
    assert side.loc["split recall"].tolist() == [1.0, 0.5, 1.0]


def test_the_interval_is_a_paired_percentile_bootstrap() -> None:
    rng = np.random.default_rng(0)
    a = pd.DataFrame({"tp": rng.integers(0, 3, 200), "fp": rng.integers(0, 2, 200),
                      "fn": rng.integers(0, 2, 200)})  # fmt: skip
    same = paired_differences(a, a.copy())
    assert all(d.low == d.high == 0.0 and not d.significant for d in same)
    m = pd.DataFrame({"extractor": "split", "run": "configured", "frame": [0, 0, 1],
                      "outcome": ["tp", "fp", "fn"]})  # fmt: skip
    assert frame_counts(m, "split").to_dict("index") == {0: {"tp": 1, "fp": 1, "fn": 0},
                                                          1: {"tp": 0, "fp": 0, "fn": 1}}


def test_folders_that_are_no_eval_reports_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["compare", str(tmp_path), str(tmp_path)]) == 2
    assert "is it an eval folder" in capsys.readouterr().err
