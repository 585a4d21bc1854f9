"""The per-domain table: a suite simulated by ``write_suite`` is a dataset ``doorbench eval``
reads, whose domains' counts sum to the pooled ones; F1's interval by hand; the cause of a
false door on a broad line (a wall-ceiling edge) comes after narrower ones and doors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from statsmodels.stats.proportion import proportion_confint

from doorbench import config
from doorbench.data.dataset_file import load_dataset
from doorbench.data.spec import RecordingSpec
from doorbench.detect.registry import detector_names
from doorbench.errors import DoorbenchError
from doorbench.evaluate.domains import f1_json
from doorbench.evaluate.matching import MatchParams
from doorbench.evaluate.metrics import fp_cause
from doorbench.evaluation import evaluate_dataset
from doorbench.provenance import validate
from doorbench.records import Detection, DistractorLabel, DoorLabel
from doorbench.report.evaluation import dataset as dataset_provider
from doorbench.sim.suite import RIGS, SUITE_FILE, suite_plan, write_suite

R = math.radians


def test_f1_and_its_interval_by_hand() -> None:
    got = f1_json(8, 2, 2, 0.95)
    assert got["value"] == pytest.approx(2 * 8 / (2 * 8 + 2 + 2))
    lo, hi = proportion_confint(8, 12, alpha=0.05, method="wilson")  # J = 8 / 12
    assert got["ci"] == pytest.approx([2 * lo / (1 + lo), 2 * hi / (1 + hi)], abs=1e-6)
    assert f1_json(0, 0, 0, 0.95)["value"] is None


def test_a_false_door_is_blamed_on_a_broad_line_last() -> None:
    det = Detection(pattern="d", post_present=(True, True), post_bearing=(R(20), R(30)))
    ceiling = DistractorLabel("c", "wall-ceiling", (R(0), R(60)), 1.5)
    door = DoorLabel(id="D", post_bearing=(R(22), R(34)), pattern="d", distance=2.0)
    corner = DistractorLabel("k", "room-corner", (R(25), R(25)), 4.0)
    p = MatchParams()
    assert fp_cause(det, [ceiling], [], p) == "wall-ceiling"
    assert fp_cause(det, [ceiling], [door], p) == "door-offset"
    assert fp_cause(det, [ceiling, corner], [door], p) == "room-corner"  # farther, but narrow


def test_the_suite_plan_gives_every_domain_every_rig() -> None:
    plan = suite_plan(seeds=4)
    assert len({name for name, *_ in plan}) == len(plan)
    for domain in ("office", "home", "lab"):
        assert {rig for _n, d, _s, rig in plan if d == domain} == set(RIGS)
        assert len({s for _n, d, s, _r in plan if d == domain}) == 4


def test_a_dataset_file_gives_each_recording_a_domain(tmp_path: Path) -> None:
    (tmp_path / "r.mcap").write_bytes(b"")
    path = tmp_path / "d.yaml"
    path.write_text(yaml.safe_dump({"recordings": [{"path": "r.mcap", "domain": "home"},
                                                   {"path": "r.mcap", "name": "x"}]}))  # fmt: skip
    first, second = load_dataset(path, RecordingSpec(path))
    assert (first.domain, second.domain) == ("home", "")
    for doc, message in (
        ({"recordings": [{"path": "r.mcap", "domain": 3}]}, "domain: expected a name"),
        ({"defaults": {"domain": "home"}, "recordings": ["r.mcap"]}, "cannot give a path"),
    ):
        path.write_text(yaml.safe_dump(doc))
        with pytest.raises(DoorbenchError, match=message):
            load_dataset(path, RecordingSpec(path))


def test_the_suite_is_a_dataset_whose_domains_sum_to_the_pooled_counts(tmp_path: Path) -> None:
    written = write_suite(tmp_path / "suite", domains=("home", "lab"), seeds=1, frames=3,
                          progress=False)  # fmt: skip
    dataset = tmp_path / "suite" / SUITE_FILE
    entries = load_dataset(dataset, RecordingSpec(dataset))
    assert [(e.name, e.domain) for e in entries] == [(r.name, r.domain) for r in written]
    out = tmp_path / "report"
    evaluate_dataset(dataset, entries, out, config.Params(), workers=1, progress=False,
                     providers=(dataset_provider,))  # fmt: skip
    metrics = json.loads((out / "metrics.json").read_text())
    validate(metrics)
    block = metrics["dataset"]
    rows = {r["domain"]: r for r in block["domains"]}
    assert list(rows) == ["home", "lab"]
    for row in rows.values():
        (rec,) = (r for r in block["recordings"] if r["recording"] == row["recordings"][0])
        assert row["frames"] == rec["frames"] and row["labelled_frames"] == rec["labelled_frames"]
    for e in detector_names():
        for key in ("tp", "fp", "fn"):
            assert sum(r[e][key] for r in rows.values()) == block["pooled"][e][key]
        causes = sum(sum(r[e]["fp_causes"].values()) for r in rows.values())
        assert causes == block["pooled"][e]["fp"]
        pooled_false = metrics["frame_by_frame"][e]["paper_rates"]["images_with_false_door"]
        assert sum(r[e]["images_with_false_door"]["k"] for r in rows.values()) == pooled_false["k"]
    assert (out / "domains.csv").read_text().startswith("domain,")
    assert "Per domain" in (out / "report.html").read_text()
