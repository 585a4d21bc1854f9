"""The "papers' threshold choices" section: a summary table and one curve per threshold,
drawn from a :class:`~doorbench.tune.papers_choices.PapersChoicesResult`."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from doorbench.report.figures import png  # noqa: E402
from doorbench.report.section import Figure, Section, Table  # noqa: E402
from doorbench.tune.papers_choices import (  # noqa: E402
    CLOSE,
    CRITERIA,
    PapersChoicesResult,
    Plan,
    Verdict,
    verdict,
)


def _figure(p: Plan, rows: pd.DataFrame, v: Verdict) -> Figure:
    c = p.choice
    sub = rows[rows.choice == c.key].reset_index(drop=True)
    fig, ax = plt.subplots(figsize=(5.2, 3.0))
    numeric = all(isinstance(x, int | float) for x in p.values)
    x = np.array([float(x) * c.scale for x in p.values]) if numeric else np.arange(len(p.values))
    for curve in c.curves:
        if curve in sub:
            short = curve.removeprefix("confirmed_").removeprefix("bayes_").replace("_", " ")
            label = CRITERIA.get(curve, short) if c.lower_is_better else short
            ax.plot(x, sub[curve].astype(float), marker="o", label=label)
    paper_x = x[int(np.flatnonzero(sub.paper.to_numpy())[0])]
    ax.axvline(paper_x, color="k", linestyle="--", linewidth=1, label="paper")
    if v.best_value != "–":
        bi = int(np.flatnonzero(sub.value.to_numpy() == v.best_value)[0])
        ax.plot([x[bi]], [v.best_score], marker="*", markersize=14, color="gold",
                markeredgecolor="k", linestyle="none", label="best")  # fmt: skip
    if not numeric:
        ax.set_xticks(x, list(sub.value), rotation=15, fontsize=7)
    ax.set_xlabel(f"{c.label}{' (' + c.unit.strip() + ')' if c.unit else ''}")
    if c.lower_is_better:
        ax.set_ylabel(f"{CRITERIA.get(c.criterion, c.criterion)} (m)")  # the EKF's error
    else:
        ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"{c.label} ({c.source})", fontsize=9)
    return Figure(png(fig, dpi=100), f"{c.label} ({c.source}): {v.text}.")


def sections(result: PapersChoicesResult) -> list[Section]:
    """The "Papers' threshold choices" section: a summary table and one figure per threshold."""
    rows = result.rows
    summary, figures = [], []
    for p in result.plans:
        if p.skipped:
            continue
        v = verdict(p, rows)
        summary.append({
            "threshold": p.choice.label,
            "parameter": p.choice.key,
            "source": p.choice.source,
            "paper": v.paper_value,
            "criterion": p.choice.criterion,
            "paper score": _fmt(v.paper_score),
            "best": v.best_value,
            "best score": _fmt(v.best_score),
            "verdict": v.text,
        })  # fmt: skip
        figures.append(_figure(p, rows, v))
    paragraphs = [
        "Each threshold the papers chose, swept one at a time around the paper's value with "
        "every other parameter at its paper default: precision, recall and F1 (of single-frame "
        "detections for the detector, of confirmed doors for the tracker, of door decisions "
        "for Lee's classifier) against the value; dashed line: the paper's value; star: the "
        f"best value found. Verdicts call a value as good as the best within {CLOSE:.0%}.",
        f"Frames: {result.frames}." + (f" {result.note}" if result.note else ""),
    ]
    if result.skipped:
        paragraphs.append(
            "Not swept: " + "; ".join(f"{k} ({v})" for k, v in sorted(result.skipped.items())) + "."
        )
    table = Table(pd.DataFrame(summary), "The papers' choices against the best value measured.")
    why = "; ".join(result.skipped.values())
    return [
        Section(
            id="papers-choices",
            title="The papers' threshold choices",
            paragraphs=tuple(paragraphs),
            tables=(table,) if summary else (),
            figures=tuple(figures),
            skipped="" if summary else "no threshold could be swept: " + why,
        )
    ]


def _fmt(x: float) -> str:
    return "–" if math.isnan(x) else f"{x:.3f}"
