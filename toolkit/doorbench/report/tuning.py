"""The tuning section of ``doorbench tune``'s report: what was searched, the best
configurations on both splits, drawn from a :class:`~doorbench.tune.tuning.TuneResult`."""

from __future__ import annotations

import matplotlib
import numpy as np
import pandas as pd

from doorbench.report.figures import png
from doorbench.report.section import Figure, Section, Table
from doorbench.tune.sweep import config_hash
from doorbench.tune.tuning import TuneResult

matplotlib.use("Agg")


def _figures(result: TuneResult) -> list[Figure]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    obj = result.objective.figure
    t = result.table
    train = t[(t.split == "train") & ~t.paper_default]
    fig, ax = plt.subplots(figsize=(5.5, 3.0))
    y = train[obj].astype(float).to_numpy()
    ax.plot(np.arange(1, len(y) + 1), y, "o", markersize=3, label="configuration")
    ax.plot(np.arange(1, len(y) + 1), np.fmax.accumulate(y), "-", label="best so far")
    paper = result.score(config_hash(result.base)[:12], "train")
    if paper is not None:
        ax.axhline(paper, color="k", linestyle="--", linewidth=1, label="paper defaults")
    ax.set_xlabel("configuration (in search order)")
    ax.set_ylabel(result.objective.name)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    caption = f"{result.objective.name} of every configuration on the training frames."
    out = [Figure(png(fig, dpi=100), caption)]
    if result.has_holdout:
        held = t[t.split == "holdout"]
        both = held.merge(_train(t), on="config", suffixes=("_holdout", "_train"))
        fig, ax = plt.subplots(figsize=(5.5, 3.0))
        x = np.arange(len(both))
        ax.bar(x - 0.2, both[f"{obj}_train"], 0.4, label="training")
        ax.bar(x + 0.2, both[f"{obj}_holdout"], 0.4, label="held-out")
        ax.set_xticks(x, [("paper " if d else "") + c[:6] for c, d in
                          zip(both.config, both.paper_default_holdout, strict=True)],
                      rotation=30, fontsize=7)  # fmt: skip
        ax.set_ylabel(result.objective.name)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, axis="y")
        out.append(Figure(png(fig, dpi=100), "Training against held-out score of the best "
                          "configurations and the paper defaults: a large drop means "
                          "over-fitting."))  # fmt: skip
    return out


def _train(table: pd.DataFrame) -> pd.DataFrame:
    return table[table.split == "train"]


def sections(result: TuneResult) -> list[Section]:
    """The tuning section: what was searched, the best configurations on both splits."""
    obj = result.objective.figure
    t = result.table
    train = _train(t).sort_values(obj, ascending=False, kind="stable")
    held = t[t.split == "holdout"].set_index("config")[obj] if result.has_holdout else None
    top = train.head(10)
    rows = []
    for _, r in top.iterrows():
        row = {"config": r.config, f"{result.objective.name} (train)": f"{r[obj]:.3f}"}
        if held is not None:
            row[f"{result.objective.name} (held-out)"] = (
                f"{held[r.config]:.3f}" if r.config in held.index else "–"
            )
        row["paper defaults"] = "yes" if r.paper_default else ""
        rows.append(row | {n: r[n] for n in result.space.names})  # scores first, then values
    best_train = result.score(result.best_hash, "train")
    paper_hash = config_hash(result.base)[:12]
    paper_train = result.score(paper_hash, "train")
    paras = [
        f"Objective {result.objective.name} ({obj}), {result.settings.method} search over "
        f"{', '.join(result.space.names)}: {len(train) - int(train.paper_default.sum())} "
        f"configurations on {result.execution}.",
        f"Best on the training frames: {result.best_hash} with {best_train:.3f}; the paper "
        f"defaults give {paper_train:.3f}."
        if best_train is not None and paper_train is not None
        else "",
    ]
    if held is not None and result.best_hash in held.index and paper_hash in held.index:
        gap = (best_train or 0.0) - float(held[result.best_hash])
        paras.append(
            f"Held-out: the best configuration scores {held[result.best_hash]:.3f} "
            f"(training minus held-out: {gap:+.3f}), the paper defaults "
            f"{held[paper_hash]:.3f}."
        )
    return [
        Section(
            id="tuning",
            title="Threshold tuning",
            paragraphs=tuple(p for p in paras if p),
            tables=(Table(pd.DataFrame(rows), "The ten best configurations (training frames)."),),
            figures=tuple(_figures(result)),
        )
    ]
