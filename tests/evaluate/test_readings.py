"""The papers' readings measured both ways (issue 19), the paper-literal preset, and the README's
quoted parameter values against the code's defaults."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from eval_recording import write_recording

from doorbench import config
from doorbench.cli import build_parser
from doorbench.config import Params
from doorbench.data.reader import open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.detect.pipeline import detect
from doorbench.errors import DoorbenchError
from doorbench.evaluate.dataset import run_dataset
from doorbench.evaluate.multiframe import evaluate_tracks
from doorbench.evaluate.readings import READINGS, bootstrap_ratio, variant_id
from doorbench.evaluate.summary import summarise
from doorbench.params import to_mapping
from doorbench.records import PATTERNS
from doorbench.report.readings import sections

README = Path(__file__).resolve().parents[2] / "README.md"


# ---- the paper-literal preset ---------------------------------------------------------------
def test_the_preset_sets_every_reading_to_the_papers_words() -> None:
    literal = config.load(preset="paper-literal")
    assert literal != Params()
    for r in READINGS:
        for o in r.options:
            if o.is_paper:
                assert o.apply(literal) == literal, (r.key, o.name)


def test_a_parameter_file_overrides_the_preset(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text("ekf:\n  baseline: widest_parallax\n")
    p = config.load(path, preset="paper-literal")
    assert p.ekf.baseline == "widest_parallax"
    assert p.ekf.min_parallax_deg == 0.0  # the preset's, kept
    assert p.detector.patterns.order == "doubles_first"
    with pytest.raises(DoorbenchError, match="unknown preset 'paper'"):
        config.load(preset="paper")
    path.write_text("ekf:\n  baseline: widest\n")
    with pytest.raises(DoorbenchError, match=r"p\.yaml.*ekf\.baseline"):
        config.load(path, preset="paper-literal")


# ---- bootstrap ------------------------------------------------------------------------------
def test_bootstrap_of_a_ratio() -> None:
    # every cluster has the ratio 0.5: every resample has it too
    assert bootstrap_ratio(np.array([1.0, 2.0, 3.0]), np.array([2.0, 4.0, 6.0]), 0.95) == (
        pytest.approx(0.5),
        pytest.approx(0.5),
    )
    assert bootstrap_ratio(np.array([1.0]), np.array([2.0]), 0.95) is None
    lo, hi = bootstrap_ratio(np.array([0.0, 4.0]), np.array([1.0, 1.0]), 0.95, root=True)
    assert lo == 0.0 and hi == 2.0  # all-first, all-second resamples: sqrt(0), sqrt(4)


# ---- on a small recording -------------------------------------------------------------------
@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("rec") / "small.mcap", frames=8)


def test_every_reading_is_measured_or_says_why(recording: Path) -> None:
    params = Params()
    result = run_dataset(RecordingSpec(recording), params, workers=1, progress=False)
    ev = summarise(result)
    assert ev.readings is not None
    got = ev.metrics["readings"]
    assert list(got) == [r.key for r in READINGS]
    # no scans, no wall-area truth: Lee's readings say so
    assert "wall-area truth" in got["bayes.pose_source"]["skipped"]
    # the evaluated option reuses the evaluation's own figures
    order = {o["name"]: o for o in got["detector.patterns.order"]["options"]}
    used = order[params.detector.patterns.order]
    assert used["evaluated"] and used["default"]
    split = ev.metrics["frame_by_frame"]["split"]
    assert used["precision"]["k"] == split["precision"]["k"]
    assert used["recall"]["n"] == split["recall"]["n"]
    # a recognition option's detections are the detector's, run afresh with that option
    reading = next(r for r in READINGS if r.key == "detector.patterns.max_overlap")
    off = reading.options[0]
    variant = off.apply(params)
    every = dataclasses.replace(variant.detector.patterns, patterns_enabled=PATTERNS)
    with_all = dataclasses.replace(variant.detector, patterns=every)
    rec = open_recording(recording)
    for f, frame in zip(result.frames, rec.frames(), strict=True):
        assert f.readings[variant_id(reading, off)] == tuple(
            detect(frame.image, rec.camera, with_all)
        )
    # a tracking option's RMSE is the tracker's, run afresh with that option
    baseline = next(r for r in READINGS if r.key == "ekf.baseline")
    consecutive = baseline.options[0]
    est = evaluate_tracks(result.frames, consecutive.apply(params)).estimates
    row = {o["name"]: o for o in got["ekf.baseline"]["options"]}["consecutive"]
    assert row["rmse_m"]["n"] == len(est)
    if len(est):
        rmse = math.sqrt(float(np.mean(est.position_error_m**2)))
        assert row["rmse_m"]["value"] == pytest.approx(rmse, abs=1e-6)
    (section,) = sections(ev.readings)
    assert section.id == "readings" and len(section.tables) == 2  # detections, EKF
    assert "Lee" in " ".join(section.paragraphs)  # the skipped readings are named


# ---- README -------------------------------------------------------------------------------
QUOTED = re.compile(r"`([a-z_]+(?:\.[a-z_0-9]+)+): ([^`]+)`")


def _section(text: str) -> str:
    start = text.index("## Paper readings chosen")
    end = text.find("\n## ", start + 1)
    return text[start : end if end >= 0 else len(text)]


def _default(params: Params, dotted: str) -> object:
    obj: object = params
    for name in dotted.split("."):
        obj = getattr(obj, name)
    return to_mapping(obj)


def readme_mismatches(text: str, params: Params) -> list[str]:
    """Every `name: value` the README's "Paper readings chosen" quotes whose value is not
    the code's default (values read as YAML, as a parameter file would give them)."""
    out = []
    for name, value in QUOTED.findall(_section(text)):
        try:
            code = _default(params, name)
        except AttributeError:
            out.append(f"{name}: no such parameter")
            continue
        quoted = yaml.safe_load(value)
        same = (
            quoted == pytest.approx(code)
            if isinstance(code, float | int | list) and not isinstance(code, bool)
            else quoted == code
        )
        if not same:
            out.append(f"{name}: README {quoted!r}, code {code!r}")
    return out


def test_readme_quotes_the_code_defaults() -> None:
    text = README.read_text()
    quoted = {name for name, _ in QUOTED.findall(_section(text))}
    for r in READINGS:  # every reading's parameter is quoted with its default
        assert r.key in quoted, r.key
    assert readme_mismatches(text, Params()) == []


def test_the_readme_check_fails_when_one_side_changes() -> None:
    text = README.read_text()
    name, value = QUOTED.findall(_section(text))[0]
    changed = text.replace(f"`{name}: {value}`", f"`{name}: 12345`", 1)
    assert readme_mismatches(changed, Params()) != []  # the README side
    other = "consecutive" if Params().ekf.baseline == "widest_parallax" else "widest_parallax"
    code = dataclasses.replace(Params(), ekf=dataclasses.replace(Params().ekf, baseline=other))
    assert [m for m in readme_mismatches(text, code) if m.startswith("ekf.baseline")]


def test_eval_takes_the_preset(tmp_path: Path) -> None:
    args = build_parser().parse_args(
        ["eval", "rec.mcap", "--out", str(tmp_path), "--preset", "paper-literal"]
    )
    assert config.load(args.params, args.preset) == config.load(preset="paper-literal")
    with pytest.raises(SystemExit):  # argparse names the choices
        build_parser().parse_args(["eval", "rec.mcap", "--out", "x", "--preset", "literal"])
