"""A dataset of many recordings: each evaluated on its own, then pooled. The pooled counts
are the sums of the recordings' (each recording also evaluated alone, as `doorbench eval
REC` does), the figures do not depend on where the recordings ran (one process, two, a Dask
LocalCluster), and bad dataset files name the file and the entry."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from doorbench import config
from doorbench.cli import main
from doorbench.data.dataset_file import is_dataset, load_dataset
from doorbench.data.spec import RecordingSpec
from doorbench.detect.registry import detector_names
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.precision_recall import pr_curve, scored_matches
from doorbench.evaluate.summary import summarise
from doorbench.evaluation import evaluate_dataset
from doorbench.provenance import validate
from doorbench.report.evaluation import dataset as dataset_provider

sys.path.insert(0, str(Path(__file__).parent))
from eval_recording import write_recording  # noqa: E402

RECORDINGS = (("near <b>", 5, 0), ("mid", 4, 1), ("late", 3, 2))  # name, frames, seed


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("ds")
    entries = []
    for name, frames, seed in RECORDINGS:
        write_recording(folder / "recs" / f"{seed}.mcap", frames=frames, seed=seed)
        entries.append({"path": f"recs/{seed}.mcap", "name": name})
    path = folder / "dataset.yaml"
    path.write_text(yaml.safe_dump({"defaults": {"tolerance": 0.05}, "recordings": entries}))
    return path


def _run(dataset: Path, out: Path, **kw: object) -> dict:
    entries = load_dataset(dataset, RecordingSpec(dataset))
    evaluate_dataset(
        dataset, entries, out, config.Params(), progress=False, providers=(dataset_provider,),
        **kw,  # type: ignore[arg-type]
    )  # fmt: skip
    return json.loads((out / "metrics.json").read_text())


def _comparable(m: dict) -> dict:
    """What must not depend on where the recordings ran (provenance and sections aside)."""
    return {k: m[k] for k in ("dataset", "frame_by_frame", "multiframe", "frames", "unknown")}


@pytest.mark.xdist_group("dask")
def test_pooled_counts_are_the_sums_whatever_the_workers(
    dataset: Path, tmp_path: Path, dask_scheduler: str
) -> None:
    one = _run(dataset, tmp_path / "one", workers=1)
    two = _run(dataset, tmp_path / "two", workers=2)
    dask = _run(dataset, tmp_path / "dask", scheduler=dask_scheduler)
    assert _comparable(one) == _comparable(two) == _comparable(dask)

    # each recording alone, as `doorbench eval REC` evaluates it: the independent truth
    alone = {
        name: summarise(run_dataset(RecordingSpec(dataset.parent / f"recs/{seed}.mcap"),
                                    config.Params(), workers=1, progress=False))
        for name, _frames, seed in RECORDINGS
    }  # fmt: skip
    block = one["dataset"]
    assert [r["recording"] for r in block["recordings"]] == [n for n, _f, _s in RECORDINGS]
    assert one["frames"] == sum(f for _n, f, _s in RECORDINGS) == block["pooled"]["frames"]
    pooled_matches = pd.read_csv(tmp_path / "one" / "matches.csv", keep_default_na=False)
    for e in detector_names():
        for outcome in ("tp", "fp", "fn"):
            each = [
                int(((ev.matches.extractor == e) & (ev.matches.run == "configured")
                     & (ev.matches.outcome == outcome)).sum())
                for ev in alone.values()
            ]  # fmt: skip
            assert [r[e][outcome] for r in block["recordings"]] == each
            assert block["pooled"][e][outcome] == sum(each)
        pooled, fbf = block["pooled"][e], one["frame_by_frame"][e]
        assert fbf["precision"]["k"] == pooled["tp"] == sum(r[e]["tp"] for r in block["recordings"])
        assert fbf["precision"]["n"] == pooled["tp"] + pooled["fp"]
        assert fbf["recall"]["n"] == pooled["tp"] + pooled["fn"]
        # AP from every recording's detections ranked together, not a mean of the APs
        scored = pd.concat(
            [scored_matches(ev.matches, ev.detections) for ev in alone.values()],
            ignore_index=True,
        )
        scored = scored[scored.extractor == e]
        curve = pr_curve(
            scored.score[scored.outcome != "fn"].to_numpy(),
            (scored.outcome[scored.outcome != "fn"] == "tp").to_numpy(),
            int(scored.outcome.isin(["tp", "fn"]).sum()),
        )
        ap = fbf["average_precision"]["all"]["ap"]
        assert (ap is None and np.isnan(curve.ap)) or ap == pytest.approx(curve.ap, abs=1e-6)
        # the pooled table keeps each recording's rows, with its own frame numbers
        for name, ev in alone.items():
            pm = pooled_matches
            mine = pm[(pm.recording == name) & (pm.extractor == e)]
            theirs = ev.matches[ev.matches.extractor == e]
            assert sorted(mine.recording_frame) == sorted(theirs.frame)
    assert one["multiframe"]["tracks"] == sum(len(ev.multiframe.tracks) for ev in alone.values())
    table = pd.read_csv(tmp_path / "one" / "recordings.csv")
    assert list(table.recording) == [*(n for n, _f, _s in RECORDINGS), "COMBINED"]


def test_eval_command_on_a_dataset_writes_the_report(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "rep"
    argv = ["eval", str(dataset), "--out", str(out), "--workers", "1", "--no-progress"]
    assert main(argv) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    validate(metrics)  # the shipped schema, eval-metrics-1, with its dataset block
    assert metrics["sections"][0]["id"] == "dataset"
    assert not {"papers-choices", "bayes"} & {s["id"] for s in metrics["sections"]}
    html = (out / "report.html").read_text()
    assert "near &lt;b&gt;" in html and "near <b>" not in html
    for name in ("recordings.csv", "matches.csv", "report.pdf"):
        assert (out / name).is_file()


def test_a_folder_of_recordings_is_a_dataset_unless_it_is_a_recording(tmp_path: Path) -> None:
    for seed in (0, 1):
        write_recording(tmp_path / "many" / f"r{seed}.mcap", frames=2, seed=seed)
    (tmp_path / "many" / "notes.txt").write_text("not a recording")
    entries = load_dataset(tmp_path / "many", RecordingSpec(tmp_path / "many"))
    assert [e.name for e in entries] == ["r0.mcap", "r1.mcap"]
    assert is_dataset(tmp_path / "many")
    images = tmp_path / "images"
    images.mkdir()
    (images / "0.png").write_bytes(b"")
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}")
    assert not is_dataset(images) and not is_dataset(bag)
    assert not is_dataset(tmp_path / "many" / "r0.mcap")


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        ({"recordings": [{"path": "r.mcap"}, {"path": "gone.mcap", "name": "x"}]},
         r"recording 2 \(x\): no such recording .*gone\.mcap"),
        ({"recordings": [{"path": "r.mcap", "lables": "l.jsonl"}]},
         r"recording 1 \(r\.mcap\): unknown key\(s\) lables"),
        ({"recordings": [{"path": "r.mcap", "topics": {"imgae": "/x"}}]},
         r"recording 1 \(r\.mcap\): topics: unknown stream\(s\) imgae"),
        ({"recordings": [{"path": "r.mcap", "rate": 0}]}, r"recording 1 .*rate: expected a "
         "positive number"),
        ({"recordings": ["r.mcap", {"path": "r.mcap"}]}, r"recordings 1 and 2 are both named"),
        ({"recording": ["r.mcap"]}, r"needs a 'recordings' list"),
        ({"recordings": ["r.mcap"], "default": {}}, r"unknown key\(s\) default"),
        ({"recordings": []}, r"lists no recording"),
    ],
)  # fmt: skip
def test_bad_dataset_files_name_the_file_and_the_entry(
    tmp_path: Path, doc: dict, message: str
) -> None:
    write_recording(tmp_path / "r.mcap", frames=1)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(DoorbenchError, match=rf"bad\.yaml: .*{message}"):
        load_dataset(path, RecordingSpec(path))


def test_entries_read_their_own_options_relative_to_the_file(tmp_path: Path) -> None:
    write_recording(tmp_path / "r.mcap", frames=1)
    (tmp_path / "l.jsonl").write_text("")
    path = tmp_path / "d.yml"
    path.write_text(yaml.safe_dump({
        "defaults": {"max_delay": 2},
        "recordings": [{"path": "r.mcap", "labels": "l.jsonl", "rate": 10,
                        "topics": {"image": "/cam"}}, "r.mcap"],
    }))  # fmt: skip
    with pytest.raises(DoorbenchError, match="both named"):
        load_dataset(path, RecordingSpec(path))
    doc = yaml.safe_load(path.read_text())
    doc["recordings"][1] = {"path": "r.mcap", "name": "again"}
    path.write_text(yaml.safe_dump(doc))
    first, second = load_dataset(path, RecordingSpec(path, tolerance_s=0.2))
    assert first.spec.labels == tmp_path / "l.jsonl" and first.spec.rate_hz == 10.0
    assert first.spec.topics.image == "/cam" and second.spec.topics.image != "/cam"
    assert first.spec.max_delay_s == second.spec.max_delay_s == 2.0  # the defaults
    assert second.spec.tolerance_s == 0.2 and second.spec.labels is None  # the command line
