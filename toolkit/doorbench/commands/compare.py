"""``doorbench compare``: reports side by side, and which differences are significant."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import pandas as pd

from doorbench.errors import DoorbenchError
from doorbench.evaluate.compare import differences, side_by_side
from doorbench.report.folder import report_folder
from doorbench.report.html import write_html
from doorbench.report.section import Section, Table

DESCRIPTION = """\
Put the main figures of two or more `doorbench eval` report folders side by side (precision,
recall and AP of every detector, tracking, MOTA/IDF1/HOTA, EKF RMSE, Lee's accuracy). Where
the runs evaluated the same frames of the same recording (same SHA-256, same labels), each
run is compared with the first by a paired bootstrap over the frames, and a difference
whose 95 % interval excludes zero is called significant. With --out, writes compare.csv,
differences.csv and compare.html there.

examples:
  doorbench compare reports/default reports/tuned
  doorbench compare reports/paper reports/tuned --out reports/compare
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("reports", type=Path, nargs="+", metavar="REPORT_DIR", help="eval folders")
    p.add_argument("--out", type=Path, help="folder for compare.csv, differences.csv, HTML")
    p.add_argument("--confidence", type=float, default=0.95, help="interval (default 0.95)")


def _load(folder: Path) -> tuple[dict[str, Any], pd.DataFrame | None]:
    path = folder / "metrics.json"
    try:
        metrics = json.loads(path.read_text())
    except OSError as exc:
        raise DoorbenchError(
            f"{path}: cannot read ({exc.strerror}); is it an eval folder?"
        ) from exc
    except ValueError as exc:
        raise DoorbenchError(f"{path}: not JSON ({exc})") from exc
    if metrics.get("schema") != "eval-metrics-1":
        raise DoorbenchError(f"{path}: not the metrics of `doorbench eval` (eval-metrics-1)")
    matches = folder / "matches.csv"
    return metrics, pd.read_csv(matches, keep_default_na=False) if matches.exists() else None


def run(args: argparse.Namespace) -> int:
    if len(args.reports) < 2:
        raise DoorbenchError("give at least two report folders to compare")
    names = [str(r) for r in args.reports]
    runs = [(n, *_load(r)) for n, r in zip(names, args.reports, strict=True)]
    table = side_by_side([m for _, m, _ in runs], names)
    diffs = differences(runs, args.confidence)
    with pd.option_context("display.width", 160, "display.max_columns", 20):
        print(table.to_string())
        if diffs.empty:
            print("no two runs share their frames: no paired intervals")
        else:
            print(f"\ndifferences against {names[0]} (paired bootstrap, {args.confidence:.0%}):")
            for r in diffs.itertuples():
                flag = "significant" if r.significant else "not significant"
                print(f"  {r.run}: {r.detector} {r.figure} {r.difference:+.4f} "
                      f"[{r.low:+.4f}, {r.high:+.4f}] over {r.frames} frames: {flag}")  # fmt: skip
    if args.out:
        with report_folder(args.out) as staging:
            table.to_csv(staging / "compare.csv")
            diffs.to_csv(staging / "differences.csv", index=False)
            tables = [Table(table.reset_index(names="figure"), "Main figures, one column a run")]
            if not diffs.empty:
                tables.append(Table(diffs, "Paired bootstrap differences against the first run"))
            section = Section("compare", "Runs compared", tables=tuple(tables))
            write_html(staging / "compare.html", "doorbench compare", [section],
                       [("runs", ", ".join(names))])  # fmt: skip
        print(f"wrote {args.out}")
    return 0
