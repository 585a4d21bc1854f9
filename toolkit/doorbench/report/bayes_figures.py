"""Figures of the Bayes section (Agg, PNG bytes): Lee Figs. 8/9, threshold curve, calibration."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from doorbench.report.figures import png  # noqa: E402

GROUP_COLOURS = {
    "door opened": "#1a9850",
    "door stayed closed": "#4575b4",
    "door open both passes": "#91bfdb",
    "door other": "#fdae61",
    "wall": "#999999",
    "no truth": "#d73027",
}


def passes_bars(comparison: pd.DataFrame) -> bytes:
    """Lee Figs. 8 and 9: p(door) and entropy per area number, first pass over second."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    x = np.arange(len(comparison))
    colours = [GROUP_COLOURS.get(g, "#000000") for g in comparison["group"]]
    for ax, k, title in zip(
        axes, ("1", "2"), ("first pass (doors closed)", "second pass"), strict=True
    ):
        ax.bar(
            x - 0.2,
            comparison[f"p_door_{k}"].fillna(0),
            0.4,
            color=colours,
            edgecolor="black",
            linewidth=0.4,
            label="p(door)",
        )
        ax.bar(
            x + 0.2,
            comparison[f"entropy_{k}"].fillna(0),
            0.4,
            color="white",
            edgecolor=colours,
            hatch="///",
            linewidth=0.8,
            label="entropy (bits)",
        )
        ax.set_ylim(0, 1.05)
        ax.set_ylabel(title)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    axes[1].set_xticks(x, [str(a) for a in comparison["area"]], fontsize=7)
    axes[1].set_xlabel("area number (along the first pass)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in GROUP_COLOURS.values()]
    fig.legend(handles, list(GROUP_COLOURS), loc="upper center", ncol=6, fontsize=7)
    return png(fig)


def threshold_curve(curve: pd.DataFrame, chosen: float) -> bytes:
    """Accuracy and coverage of the decision against the entropy threshold."""
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(curve["threshold"], curve["accuracy"], label="accuracy of sure decisions")
    ax.plot(curve["threshold"], curve["coverage"], label="coverage (decided / all)")
    ax.axvline(chosen, color="black", linestyle=":", label=f"entropy_threshold = {chosen:g}")
    ax.set_xlabel("entropy threshold (bits)")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return png(fig)


def calibration(curves: dict[str, tuple[np.ndarray, np.ndarray]]) -> bytes:
    """Reliability diagram: observed door share against predicted p(door), per model."""
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot([0, 1], [0, 1], color="grey", linestyle=":", label="perfectly calibrated")
    for name, (observed, predicted) in curves.items():
        ax.plot(predicted, observed, marker="o", label=name)
    ax.set_xlabel("predicted p(door)")
    ax.set_ylabel("share of doors")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    return png(fig)
