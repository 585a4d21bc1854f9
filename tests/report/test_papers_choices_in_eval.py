"""The eval report's papers' choices: scored against the eval's external labels, the reduced
sweep kept in the eval's own output folder (nothing written relative to the working folder),
the same figures whatever the number of workers."""

from __future__ import annotations

import json
import os
from pathlib import Path

from eval_recording import labels, stamp, write_recording

from doorbench.config import Params
from doorbench.data.jsonl import write_labels
from doorbench.data.spec import RecordingSpec
from doorbench.evaluation import evaluate
from doorbench.report.evaluation import papers_choices


def test_reduced_sweep_uses_external_labels_and_the_out_folder(
    tmp_path: Path, monkeypatch
) -> None:
    rec = write_recording(tmp_path / "images.mcap", frames=4, labelled=False)
    jsonl = tmp_path / "labels.jsonl"
    write_labels(jsonl, [(stamp(i), labels(i)) for i in range(4)])
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    metrics = []
    for workers in (1, 2):
        out = tmp_path / f"out{workers}"
        evaluate(RecordingSpec(rec, labels=jsonl), out, Params(), workers=workers,
                 reduced_sweep=True, progress=False, providers=[papers_choices])  # fmt: skip
        (section,) = json.loads((out / "metrics.json").read_text())["sections"]
        assert section["id"] == "papers-choices" and section["skipped"] == ""
        stored = (out / "papers-choices.jsonl").read_text().splitlines()
        # every configuration scored the 4 labelled doors of the external labels (the
        # recording itself has none)
        figures = [json.loads(line)["figures"] for line in stored]
        assert figures and all(f["tp"] + f["fn"] == 4 for f in figures)
        metrics.append((out / "metrics.json").read_bytes())
    assert os.listdir(cwd) == []
    assert metrics[0] == metrics[1]
