"""``doorbench bayes``: Lee et al.'s Bayesian door/wall classifier on a recording (§4.3)."""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
from pathlib import Path

from doorbench import config
from doorbench.argtypes import non_negative_float
from doorbench.bayes.experiment import evaluate_recording
from doorbench.bayes.params import Tables
from doorbench.data.arguments import add_recording_arguments, spec_from_args
from doorbench.params import load_yaml
from doorbench.provenance import provenance
from doorbench.report.bayes import sections
from doorbench.report.folder import check_output_folder, report_folder
from doorbench.report.html import write_html
from doorbench.report.outputs import write_metrics
from doorbench.report.pdf import write_pdf
from doorbench.report.section import Section

DESCRIPTION = """\
Divide the walls into areas by vertical lines (the omni detector's, or the truth areas'
ends with --vertical-lines truth), measure Lee's five features (width, door frames, depth
difference, door knob, open/close change) per area and pass, and compute p(door), entropy
and the door / wall / possible-door decision. Writes to --out: metrics.json, areas.csv (one
row per area and pass, with its truth), comparison.csv (first vs second pass), threshold.csv
(accuracy and coverage against the entropy threshold), the figures as PNG, and report.html
and report.pdf of the same sections.

examples:
  doorbench bayes data/default.mcap --out reports/bayes
  doorbench bayes my.mcap --tables my_tables.yaml --entropy-threshold 0.3 --out reports/my
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_recording_arguments(p)
    p.add_argument("--params", type=Path, help="parameters (YAML; only the keys that change)")
    p.add_argument("--tables", type=Path, help="Tables 2-6 replacement (keys of tables.yaml)")
    p.add_argument("--vertical-lines", choices=("detector", "truth"), help="area boundaries")
    p.add_argument("--entropy-threshold", type=non_negative_float, help="decision threshold (bits)")
    p.add_argument("--out", type=Path, required=True, help="report folder, e.g. reports/NAME")


def _figures(secs: list[Section]) -> list[tuple[str, bytes]]:
    out = []
    for s in secs:
        for i, f in enumerate(s.figures, 1):
            out.append((f"{s.id}-{i}.png", f.png))
        out += _figures(list(s.subsections))
    return out


def run(args: argparse.Namespace) -> int:
    params = config.load(args.params) if args.params else config.Params()
    bayes = params.bayes
    if args.tables:
        bayes = dataclasses.replace(bayes, tables=load_yaml(Tables, args.tables))
    if args.vertical_lines:
        bayes = dataclasses.replace(bayes, vertical_lines=args.vertical_lines)
    if args.entropy_threshold is not None:
        bayes = dataclasses.replace(bayes, entropy_threshold=args.entropy_threshold)
    out: Path = args.out
    check_output_folder(out)
    recording = spec_from_args(args).open()
    result = evaluate_recording(recording, bayes, params.detector, progress=not args.no_progress)
    secs = sections(result)
    inputs = {"recording": args.recording, "labels": args.labels, "tables": args.tables}
    with report_folder(out) as staging:
        metrics = provenance("bayes", inputs) | {"bayes": result.to_json()}
        write_metrics(staging / "metrics.json", metrics)
        result.areas.to_csv(staging / "areas.csv", index=False)
        result.comparison.to_csv(staging / "comparison.csv", index=False)
        result.threshold_curve().to_csv(staging / "threshold.csv", index=False)
        for name, png in _figures(secs):
            (staging / re.sub(r"[^a-z0-9.-]", "-", name)).write_bytes(png)
        meta = [("recording", str(args.recording)), ("vertical lines", bayes.vertical_lines)]
        title = f"doorbench bayes: {args.recording.name}"
        write_html(staging / "report.html", title, secs, meta)
        write_pdf(staging / "report.pdf", title, secs, meta)
    acc, cov = result.accuracy_coverage()
    print(
        f"{len(result.areas)} areas; accuracy {acc}, coverage {cov} at entropy threshold "
        f"{bayes.entropy_threshold:g}; wrote {out}"
    )
    if recording.damage.damaged:
        print(f"damage: {'; '.join(recording.damage.lines()[:3])}", file=sys.stderr)
    return 1 if args.strict and recording.damage.damaged else 0
