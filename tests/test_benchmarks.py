"""Each part of ``doorbench bench`` (the tuning part: tests/tune/test_bench.py) run on a tiny
recording with tiny sizes: every figure comes out, as a finite number, and the ones that
are checks rather than timings hold (no timing is asserted: speed figures come from the
benchmark itself, never from tests)."""

from __future__ import annotations

import math
import sys
from functools import partial
from pathlib import Path

import pytest

from doorbench import evaluation
from doorbench.benchmarks import data, detect, evaluate, sim
from doorbench.commands.bench import format_rows
from doorbench.data.spec import RecordingSpec
from doorbench.report.evaluation import PROVIDERS, papers_choices
from doorbench.sim.domains import DOMAINS

sys.path.insert(0, str(Path(__file__).parent / "evaluate"))
from eval_recording import write_recording  # noqa: E402


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> RecordingSpec:
    return RecordingSpec(write_recording(tmp_path_factory.mktemp("bench") / "tiny.mcap", frames=3))


def _figures(rows: list) -> dict[str, float]:  # type: ignore[type-arg]
    values = {r.what: r.value for r in rows}
    assert len(values) == len(rows)  # no figure printed twice under one name
    for what, v in values.items():
        assert isinstance(v, float) and math.isfinite(v), (what, v)
    text = format_rows(rows)
    assert all(r.what in text for r in rows)
    return values


def test_data_bench(recording: RecordingSpec) -> None:
    v = _figures(data.run(recording, frames=3))
    assert set(v) == {
        "open: scan + CRC of every chunk",
        "open trusting the summary (worker) / verified open, time",
        "read + decode all frames",
        "contiguous half (a worker's share) / full read, time",
        "20 scattered frames, time per frame / full read's",
    }
    assert all(x > 0 for x in v.values())


def test_sim_bench() -> None:
    v = _figures(sim.run(None, frames=4))
    for where in ("corridor", "rooms"):
        render, all_ = (
            f"render 388x388, one core, {where}",
            f"render + labels + scan, one core, {where}",
        )
        share = f"labels + scan share of the time, {where}"
        assert {render, all_, share} <= set(v)
        assert v[render] >= v[all_] > 0
        assert 0.0 < v[share] < 1.0
    domains = {f"{d}: render + labels + scan, one core" for d in DOMAINS}
    assert domains <= set(v)
    assert all(v[d] > 0 for d in domains)
    assert len(v) == 6 + len(DOMAINS)


def test_detect_bench(recording: RecordingSpec) -> None:
    v = _figures(detect.run(recording, frames=2, repeats=1))
    for ex in ("split", "lsd", "hough", "split, geometry: rig", "posada+geometry"):
        t = v[f"detector ({ex}): time"]
        assert t > 0
        assert v[f"detector ({ex}): frames/s, one core"] == pytest.approx(1e3 / t)
        floor = v["floor: equalise + Gaussian + Canny"]
        assert v[f"detector ({ex}): ratio to floor"] == pytest.approx(t / floor)
    stages = [w for w in v if w.startswith("stage: ")]
    assert len(stages) == 14 and all(v[w] > 0 for w in stages)
    assert v["doors per frame"] == 1.0  # one door in view, found in both frames
    assert v["Canny edge pixels per frame"] > 100


def test_evaluate_bench(recording: RecordingSpec, monkeypatch: pytest.MonkeyPatch) -> None:
    # the whole eval but the papers' choices, whose reduced sweep (tests/test_cli.py runs it)
    # would take most of this test's time
    providers = [p for p in PROVIDERS if p is not papers_choices]
    monkeypatch.setattr(evaluate, "evaluate", partial(evaluation.evaluate, providers=providers))
    v = _figures(evaluate.run(recording, frames=2))
    assert v["metrics.json identical, 1 and 2 workers"] == 1.0
    one, two = v["eval 2 frames, 1 worker(s)"], v["eval 2 frames, 2 worker(s)"]
    assert v["speed-up 2 workers vs 1"] == pytest.approx(one / two)
    assert v["projected 1000 frames, 2 workers"] > 0
    for workers in (1, 2):
        assert v[f"  detection and metrics, {workers} worker(s)"] > 0
