"""Running sweeps: figures against closed form, worker processes, a real Dask cluster on
loopback, stores that survive a kill, and resuming without recomputation."""

from __future__ import annotations

import gc
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from tune_standins import ToyEvaluator, ToyParams, expected_score, toy_frames

from doorbench.errors import DoorbenchError
from doorbench.tune.store import JsonlStore
from doorbench.tune.sweep import (
    Execution,
    MemoryStore,
    SearchSpace,
    StageCache,
    apply,
    config_hash,
    evaluate,
    release_worker_state,
    run_sweep,
    sweep_context,
)

SPACE = SearchSpace.from_mapping(
    {"edges.gain": {"grid": [1.0, 2.0, 3.0]}, "lines.weight": {"grid": [0.5, 1.0]}}
)
CONFIGS = [apply(ToyParams(), g) for g in SPACE.grid()]
QUIET = Execution(progress=False)


def test_figures_match_the_closed_form_and_upstream_is_shared() -> None:
    source = toy_frames(5)
    release_worker_state()
    figures = run_sweep(CONFIGS, source, ToyEvaluator(), MemoryStore(), QUIET)
    assert [f["score"] for f in figures] == pytest.approx(
        [expected_score(p, source) for p in CONFIGS]
    )
    from doorbench.tune.sweep import _LOADED

    cache: StageCache = _LOADED[source.key][1]
    # 3 distinct upstream settings x 5 frames computed; the other weight reuses them.
    assert cache.misses == 15 and cache.hits == 15
    release_worker_state()


def test_duplicates_and_stored_configurations_are_not_recomputed(tmp_path: Path) -> None:
    log = tmp_path / "calls.log"
    source, ev, store = toy_frames(3), ToyEvaluator(log=str(log)), MemoryStore()
    run_sweep(CONFIGS[:2] + CONFIGS[:2], source, ev, store, QUIET)
    assert len(log.read_text().split()) == 2
    run_sweep(CONFIGS, source, ev, store, QUIET)
    assert sorted(log.read_text().split()) == sorted(config_hash(p) for p in CONFIGS)


def test_worker_processes_give_identical_figures() -> None:
    source = toy_frames(4)
    one = run_sweep(CONFIGS, source, ToyEvaluator(), MemoryStore(), QUIET)
    two = run_sweep(
        CONFIGS,
        source,
        ToyEvaluator(),
        MemoryStore(),
        Execution(workers=2, batch_size=2, progress=False),
    )
    assert one == two


def test_dask_local_cluster_gives_identical_figures() -> None:
    distributed = pytest.importorskip("distributed")
    source = toy_frames(4)
    local = run_sweep(CONFIGS, source, ToyEvaluator(), MemoryStore(), QUIET)
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=2,
        processes=True,
        host="127.0.0.1",
        protocol="tcp",
        dashboard_address=":0",  # any free port: no clash, no warning
    ) as cluster:
        on_dask = run_sweep(
            CONFIGS,
            source,
            ToyEvaluator(),
            MemoryStore(),
            Execution(scheduler=cluster.scheduler_address, batch_size=1, progress=False),
        )
    assert on_dask == local


def test_store_round_trip_and_half_written_line(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    store = JsonlStore(path)
    store.put("ctx", "abc", ToyParams(), {"f1": 0.5}, 1.25)
    with path.open("a") as f:
        f.write('{"context": "ctx", "config": "def", "figu')  # killed mid-write
    again = JsonlStore(path)
    assert again.dropped_partial_line and len(again) == 1
    assert again.get("ctx", "abc") == {"f1": 0.5}
    assert again.params("ctx", "abc") == {
        "edges": {"gain": 1.0},
        "lines": {"weight": 1.0, "mode": "split"},
    }
    assert path.read_text().endswith("}\n")  # cut back, so the next line starts clean
    again.put("ctx", "def", ToyParams(), {"f1": 0.7}, 0.1)
    assert JsonlStore(path).get("ctx", "def") == {"f1": 0.7}


def test_corrupt_store_line_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"context": "c", "config": "a", "figures": {"f1": 1}}\nnot json\n')
    with pytest.raises(DoorbenchError, match=r"results.jsonl: line 2"):
        JsonlStore(path)


SCRIPT = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    from tune_standins import ToyEvaluator, ToyParams, toy_frames
    from doorbench.tune.store import JsonlStore
    from doorbench.tune.sweep import Execution, SearchSpace, apply, run_sweep
    space = SearchSpace.from_mapping({{"edges.gain": {{"grid": [1.0, 2.0, 3.0, 4.0]}},
                                      "lines.weight": {{"grid": [0.5, 1.0, 1.5]}}}})
    configs = [apply(ToyParams(), g) for g in space.grid()]
    run_sweep(configs, toy_frames(3), ToyEvaluator(log={log!r}, delay_s={delay}),
              JsonlStore({store!r}), Execution(workers={workers}, batch_size=1, progress=False))
    """
)


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


@pytest.mark.parametrize("workers", [1, 2])
def test_killed_sweep_resumes_without_loss_or_recomputation(tmp_path: Path, workers: int) -> None:
    store, log = tmp_path / "results.jsonl", tmp_path / "calls.log"
    script = SCRIPT.format(
        tests=str(Path(__file__).parent), log=str(log), store=str(store), delay=0.3, workers=workers
    )
    # Its own session, so the kill reaches the worker processes it spawns and nothing else.
    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True)
    deadline = time.monotonic() + 60
    while len(_lines(store)) < 3 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # no clean-up of any kind
    proc.wait()
    finished = {json.loads(line)["config"] for line in _lines(store) if line.endswith("}")}
    assert 3 <= len(finished) < 12, "the sweep should have been killed partway"
    calls_before = _lines(log)

    resumed = subprocess.run(
        [sys.executable, "-c", script.replace("delay_s=0.3", "delay_s=0.0")], check=True
    )
    assert resumed.returncode == 0
    all_calls = _lines(log)
    after = all_calls[len(calls_before) :]
    space_configs = {
        config_hash(apply(ToyParams(), {"edges.gain": g, "lines.weight": w}))
        for g in (1.0, 2.0, 3.0, 4.0)
        for w in (0.5, 1.0, 1.5)
    }
    final = JsonlStore(store)
    stored = {cfg for (_, cfg) in final.records}
    assert stored == space_configs  # nothing lost
    assert len(_lines(store)) == 12  # each configuration stored once
    assert not finished & set(after)  # no finished configuration computed again
    assert sorted(after) == sorted(space_configs - finished)  # each remaining one exactly once
    context = sweep_context(toy_frames(3), ToyEvaluator())
    for p in (apply(ToyParams(), {"edges.gain": 4.0, "lines.weight": 1.5}),):
        assert final.get(context, config_hash(p))["score"] == pytest.approx(
            expected_score(p, toy_frames(3))
        )


def test_results_of_other_code_are_not_reused(monkeypatch: pytest.MonkeyPatch) -> None:
    import doorbench.tune.sweep as sweep

    source, evaluator = toy_frames(3), ToyEvaluator()
    here = sweep_context(source, evaluator)
    assert sweep_context(source, evaluator) == here  # stable for the same code
    monkeypatch.setattr(sweep, "code_digest", lambda: "an older detector")
    assert sweep_context(source, evaluator) != here


def test_code_digest_follows_the_code_that_computes_figures(tmp_path: Path) -> None:
    import doorbench.tune.sweep as sweep

    root = tmp_path / "doorbench"
    package = Path(sweep.__file__).resolve().parents[1]
    shutil.copytree(package, root, ignore=shutil.ignore_patterns("__pycache__"))
    before = sweep.tree_digest(root)
    assert before == sweep.code_digest()  # the copy is the code that runs

    def edit(rel: str) -> str:
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("a") as f:
            f.write("\n# edited\n")
        return sweep.tree_digest(root)

    # drawing, parsing, simulating: stored figures stay valid
    assert edit("report/html.py") == edit("commands/tune.py") == edit("sim/render.py") == before
    digests = [before]
    for rel in ("detect/lines.py", "bayes/tables.yaml", "newpart/model.py"):  # they do not
        digests.append(edit(rel))  # the detector, the classifier's data, a module added later
    assert len(set(digests)) == len(digests)


def test_a_configuration_is_evaluated_with_the_collector_paused_and_restored() -> None:
    seen: list[bool] = []

    class Probe(ToyEvaluator):
        def __call__(self, params, data, cache):  # type: ignore[no-untyped-def]
            seen.append(gc.isenabled())
            return super().__call__(params, data, cache)

    data, params = toy_frames(2).load(), CONFIGS[0]
    want = ToyEvaluator()(params, data, StageCache())
    assert gc.isenabled()
    assert evaluate(Probe(), params, data, StageCache()) == want
    assert gc.isenabled() and seen == [False]
    gc.disable()
    try:
        evaluate(Probe(), params, data, StageCache())
        assert not gc.isenabled()  # a collector paused by the caller stays paused
    finally:
        gc.enable()
