"""Any detector's output is scored by the same protocol: detections written by
``doorbench detect --out`` (or JSON Lines) and scored by ``doorbench eval --detections`` give
the built-in run's figures exactly, and a detector installed as a package (entry point group
``doorbench.detectors``) is listed, run and scored."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest

from doorbench.cli import main
from doorbench.data.spec import RecordingSpec
from doorbench.detect import registry

sys.path.insert(0, str(Path(__file__).parent))
from eval_recording import write_recording  # noqa: E402


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_recording(tmp_path_factory.mktemp("rec") / "door.mcap", frames=6)


def _fbf(out: Path) -> dict:
    return json.loads((out / "metrics.json").read_text())["frame_by_frame"]


def test_detect_then_eval_detections_gives_the_built_in_figures(
    recording: Path, tmp_path: Path
) -> None:
    results = tmp_path / "D.mcap"
    assert main(["detect", str(recording), "--out", str(results)]) == 0
    out = tmp_path / "out"
    argv = ["eval", str(recording), "--detections", str(results), "--out", str(out),
            "--workers", "1", "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    fbf = _fbf(out)
    assert "posada-split" in fbf
    assert fbf["posada-split"] == fbf["split"]
    assert fbf["split"]["recall"]["n"] > 0
    assert "posada-split" not in registry.DETECTORS  # registered for that run only


def test_json_lines_detections_are_scored_like_the_same_detections(
    recording: Path, tmp_path: Path
) -> None:
    from doorbench.detect.pipeline import detect

    rec = RecordingSpec(recording).open()
    path = tmp_path / "mine.jsonl"
    with path.open("w") as f:
        for frame in rec.frames():
            doors = [
                {
                    "post_bearing_deg": [
                        math.degrees(b) if p else None
                        for b, p in zip(d.post_bearing, d.post_present, strict=True)
                    ],
                    "score": d.score,
                    "pattern": d.pattern,
                }
                for d in detect(frame.image, rec.camera)
            ]
            f.write(json.dumps({"stamp_ns": frame.stamp_ns, "detector": "mine", "doors": doors}))
            f.write("\n")
    out = tmp_path / "out"
    argv = ["eval", str(recording), "--detections", str(path), "--out", str(out),
            "--workers", "1", "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    fbf = _fbf(out)
    for key in ("precision", "recall"):
        assert fbf["mine"][key] == fbf["split"][key]


def test_detections_stamped_like_no_image_are_refused(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "off.jsonl"
    path.write_text(json.dumps({"stamp_ns": 1, "doors": []}) + "\n")
    argv = ["eval", str(recording), "--detections", str(path), "--out", str(tmp_path / "o"),
            "--workers", "1", "--no-progress"]  # fmt: skip
    assert main(argv) == 2
    assert "none of its 1 records is stamped like an image" in capsys.readouterr().err


PLUGIN = '''
from doorbench.detect.registry import Detector, DetectorOutput
from doorbench.detect.pipeline import detect


def _detect(frame, camera, params, shared):
    return DetectorOutput(tuple(d for d in detect(frame.image, camera) if all(d.post_present)))


detector = Detector("toy-plugin", "Posada's doors with both posts", _detect)
'''


def test_an_installed_plugin_is_listed_run_and_scored(
    recording: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:  # fmt: skip
    site = tmp_path / "site"
    (site / "toyplug").mkdir(parents=True)
    (site / "toyplug" / "__init__.py").write_text(PLUGIN)
    info = site / "toyplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toyplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[doorbench.detectors]\ntoy = toyplug:detector\n")
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setattr(registry, "_plugins_loaded", False)
    try:
        with pytest.raises(SystemExit):
            main(["eval", "--help"])
        assert "toy-plugin" in capsys.readouterr().out
        out = tmp_path / "out"
        argv = ["eval", str(recording), "--out", str(out), "--workers", "1", "--no-progress"]
        assert main(argv) == 0
        fbf = _fbf(out)
        assert fbf["toy-plugin"]["precision"]["n"] <= fbf["split"]["precision"]["n"]
        assert fbf["toy-plugin"]["recall"]["n"] == fbf["split"]["recall"]["n"]
    finally:
        registry.DETECTORS.pop("toy-plugin", None)
