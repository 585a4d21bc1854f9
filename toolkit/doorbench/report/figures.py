"""The report's figures, drawn with matplotlib (Agg) and returned as PNG bytes.

Each function takes plain tables or arrays (no recording, no file) so the figures can be
drawn in a notebook too.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from doorbench.camera import Camera  # noqa: E402

OUTCOME_COLOURS = {"tp": "#1a9850", "fp": "#d73027", "fn": "#fdae61"}
DPI = 110


def png(fig: plt.Figure, dpi: int = DPI) -> bytes:
    """The one PNG writer of every report figure (no software stamp, so files are stable)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _value_err(rates: Sequence[object]) -> tuple[np.ndarray, np.ndarray]:
    """Values and asymmetric error bars of :class:`~doorbench.evaluate.metrics.Rate` s."""
    vals, err = [], []
    for r in rates:
        v, ci = r.value, r.interval  # type: ignore[attr-defined]
        vals.append(np.nan if v is None else v)
        err.append((0.0, 0.0) if ci is None else (v - ci[0], ci[1] - v))
    return np.array(vals), np.array(err).T.reshape(2, len(vals))


def _pr_bars(ax: plt.Axes, names: Sequence[str], table: pd.DataFrame, dim: Sequence[bool]) -> None:
    """Paired precision/recall bars with Wilson intervals; bars flagged in ``dim`` hatched."""
    x = np.arange(len(names))
    for offset, col, colour in ((-0.2, "precision", "#4575b4"), (0.2, "recall", "#f46d43")):
        vals, err = _value_err(list(table[col]))
        bars = ax.bar(x + offset, np.nan_to_num(vals), 0.38, yerr=err, capsize=2, color=colour)
        bars.set_label(col)
        for bar, faint in zip(bars, dim, strict=True):
            if faint:
                bar.set_hatch("//")
                bar.set_alpha(0.5)
    ax.set_xticks(x, list(names))
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("rate")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(axis="y", alpha=0.3)


def pr_per_pattern(table: pd.DataFrame) -> bytes:
    """Precision and recall per pattern with Wilson intervals; disabled patterns hatched."""
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    names = [f"{p}{'' if e else '*'}" for p, e in zip(table.pattern, table.enabled, strict=True)]
    _pr_bars(ax, names, table, [not e for e in table.enabled])
    ax.set_xlabel("pattern (* not enabled: from the all-pattern run)")
    return png(fig)


def confusion_heatmap(table: pd.DataFrame) -> bytes:
    """Counts of labelled pattern (rows) against detected pattern (columns)."""
    fig, ax = plt.subplots(figsize=(5.2, 4.6))
    data = table.to_numpy()
    ax.imshow(np.log1p(data), cmap="Blues")
    ax.set_xticks(range(data.shape[1]), list(table.columns))
    ax.set_yticks(range(data.shape[0]), list(table.index))
    ax.set_xlabel("detected pattern")
    ax.set_ylabel("labelled pattern")
    top = data.max() if data.size else 0
    for (i, j), v in np.ndenumerate(data):
        if v:
            ax.text(j, i, str(v), ha="center", va="center", fontsize=7,
                    color="white" if np.log1p(v) > 0.6 * np.log1p(top) else "black")  # fmt: skip
    return png(fig)


def rates_vs_distance(tables: Mapping[str, pd.DataFrame]) -> bytes:
    """Recall per distance bin, one line per extractor (``tables``: extractor -> by_distance)."""
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    for name, t in tables.items():
        if t.empty:
            continue
        mid = (t.lo + t.hi) / 2
        vals, err = _value_err(list(t.recall))
        ax.errorbar(mid, vals, yerr=err, marker="o", capsize=3, label=name)
    ax.set_xlabel("distance to the door (m)")
    ax.set_ylabel("recall")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return png(fig)


def baselines(table: pd.DataFrame) -> bytes:
    """Precision and recall per line extractor (columns extractor, precision, recall)."""
    fig, ax = plt.subplots(figsize=(5.5, 3.0))
    _pr_bars(ax, list(table.extractor), table, [False] * len(table))
    ax.set_xlabel("line extractor (Posada §2.2)")
    return png(fig)


def example_frame(
    image: np.ndarray,
    camera: Camera,
    marks: Sequence[tuple[str, Sequence[float]]],
    title: str,
) -> bytes:
    """One omni frame with door posts drawn as radial lines: ``marks`` are (outcome, post
    bearings); true positives green, false positives red, missed doors orange dashed."""
    fig, ax = plt.subplots(figsize=(2.9, 2.9))
    if image.ndim == 3:
        ax.imshow(image[..., ::-1])  # BGR -> RGB
    else:
        ax.imshow(image, cmap="gray", vmin=0, vmax=255)
    inner = float(camera.elevation_of_radius(camera.blind_radius))
    outer = float(camera.elevation_of_radius(camera.radius))
    for outcome, bearings in marks:
        for b in bearings:
            (u0, v0), (u1, v1) = camera.pixel_of(np.array([b, b]), np.array([inner, outer]))
            ax.plot([u0, u1], [v0, v1], color=OUTCOME_COLOURS[outcome], lw=1.8,
                    ls="--" if outcome == "fn" else "-")  # fmt: skip
    ax.set_title(title, fontsize=8)
    ax.set_axis_off()
    return png(fig)


def ekf_vs_truth(
    t: np.ndarray,
    estimate: np.ndarray,
    measurement: np.ndarray,
    truth: np.ndarray,
    title: str,
) -> bytes:
    """Robot pose in the door frame over time (Posada Fig. 5B): EKF estimate, eq. (7)
    measurements and ground truth for x, y and theta; arrays (N, 3), NaN where absent."""
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 5.0), sharex=True)
    names = ("x (m)", "y (m)", "θ (rad)")
    for k, ax in enumerate(axes):
        ax.plot(t, truth[:, k], color="black", lw=1.2, label="truth")
        ax.plot(t, estimate[:, k], color="#4575b4", lw=1.2, label="EKF estimate")
        ax.plot(t, measurement[:, k], ".", color="#d73027", ms=3, label="measurement eq. (7)")
        ax.set_ylabel(names[k])
        ax.grid(alpha=0.3)
    axes[0].set_title(title, fontsize=9)
    axes[0].legend(fontsize=7, ncol=3, loc="best")
    axes[-1].set_xlabel("time (s)")
    return png(fig)


def error_vs_distance(table: pd.DataFrame) -> bytes:
    """Mean absolute EKF position and heading error per distance bin (``table`` columns
    lo, hi, position_m, heading_deg)."""
    fig, ax = plt.subplots(figsize=(6.0, 3.0))
    mid = (table.lo + table.hi) / 2
    ax.plot(mid, table.position_m, "o-", label="position error (m)")
    ax2 = ax.twinx()
    ax2.plot(mid, table.heading_deg, "s--", color="#d73027", label="heading error (°)")
    ax.set_xlabel("distance to the door (m)")
    ax.set_ylabel("position error (m)")
    ax2.set_ylabel("heading error (°)")
    ax.grid(alpha=0.3)
    fig.legend(fontsize=7, loc="upper left")
    return png(fig)
