"""The report's "Readings" section: each of the papers' readings that change results, the
figure it moves under each of its options (:mod:`doorbench.evaluate.readings`)."""

from __future__ import annotations

import pandas as pd

from doorbench.evaluate.readings import Measured, OptionResult, ReadingResult, ReadingsResult
from doorbench.report.section import Section, Table

TITLE = "Readings: the papers' choices measured both ways"
STAGES = (
    ("recognition", "Single-frame detections (split extractor, patterns enabled)"),
    ("tracking", "EKF position error against the labels"),
    ("lee", "Lee's classifier: sure decisions and the before/after change (§4.3)"),
)


def _interval(m: Measured, digits: int) -> str:
    return f" [{m.interval[0]:.{digits}f}, {m.interval[1]:.{digits}f}]" if m.interval else ""


def _rate(m: Measured) -> str:
    if m.value is None:
        return f"– ({m.k}/{m.n})"
    return f"{m.value:.3f} ({m.k}/{m.n}){_interval(m, 2)}"


def _metres(m: Measured) -> str:
    return "–" if m.value is None else f"{m.value:.3f} m{_interval(m, 3)}"


def _figure(stage: str, o: OptionResult) -> str:
    f = o.figures
    if stage == "recognition":
        return (
            f"F1 {_rate(f['f1'])}; precision {_rate(f['precision'])}; recall {_rate(f['recall'])}"
        )
    if stage == "tracking":
        return (
            f"RMSE {_metres(f['rmse_m'])}; median {_metres(f['median_m'])}; "
            f"{f['rmse_m'].n} estimates"
        )
    return f"accuracy {_rate(f['accuracy'])}; opened doors changed {_rate(f['opened_changed'])}"


def _name(o: OptionResult) -> str:
    tags = [o.option.whose] + ["default"] * o.default + ["evaluated"] * o.evaluated
    return f"{o.option.name} ({', '.join(tags)})"


def _group(r: ReadingResult) -> str:
    return "lee" if r.reading.stage in ("classification", "observation") else r.reading.stage


def _table(rows: list[ReadingResult], stage: str) -> pd.DataFrame:
    out = []
    for r in rows:
        row = {"choice": r.reading.label, "parameter": r.reading.key, "source": r.reading.source}
        for i, o in enumerate(r.options, 1):
            row[f"reading {i}"] = _name(o)
            row[f"figure {i}"] = _figure(stage, o)
        out.append(row)
    return pd.DataFrame(out)


def sections(result: ReadingsResult | None) -> list[Section]:
    if result is None:
        return [Section("readings", TITLE, skipped="not measured")]
    tables, skipped = [], []
    for stage, caption in STAGES:
        rows = [r for r in result.readings if _group(r) == stage]
        measured = [r for r in rows if not r.skipped]
        skipped += [f"{r.reading.label}: {r.skipped}" for r in rows if r.skipped]
        if measured:
            tables.append(Table(_table(measured, stage), caption))
    paragraphs = (
        'Where a paper is silent or reads two ways, doorbench chooses (README, "Paper readings '
        'chosen"). Each row is one such choice, measured on this recording under each of its '
        "readings with every other parameter as evaluated: the paper's words, doorbench's "
        "default, or values the paper does not give. Only the stage a reading affects is run "
        "again (recognition on the frames' lines, tracking on the stored detections, Lee's "
        "classifier on the stored areas).",
        "Counts and 95 % intervals: Wilson for proportions; F1 (k = 2 TP of n = 2 TP + FP + FN) "
        "and EKF errors by a percentile bootstrap over frames and tracks respectively. "
        "'Opened doors changed' counts the doors that opened between passes whose decision "
        "changed. `doorbench eval --preset paper-literal` runs every reading at the papers' "
        "words together.",
    ) + ((("Not measured: " + "; ".join(skipped) + "."),) if skipped else ())
    return [Section("readings", TITLE, paragraphs, tuple(tables))]
