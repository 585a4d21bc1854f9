"""The report's section of field-standard figures: precision-recall curves and COCO-style
average precision per detector and pattern, CLEAR MOT / IDF1 / HOTA per tracked run
(TrackEval's definitions), and the EKF's error statistics as evo gives them."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from doorbench.evaluate.precision_recall import PrCurve  # noqa: E402
from doorbench.evaluate.summary import Evaluation  # noqa: E402
from doorbench.evaluate.trajectory import STATISTICS, error_statistics  # noqa: E402
from doorbench.report.figures import png  # noqa: E402
from doorbench.report.section import Figure, Section, Table  # noqa: E402

TITLE = "Field-standard metrics: AP, CLEAR MOT, IDF1, HOTA, APE"


def pr_figure(curves: dict[str, PrCurve]) -> bytes:
    """Each detector's curve over all patterns, its operating point (every detection) a dot."""
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    for name, c in curves.items():
        (line,) = ax.plot(c.recall, c.precision, label=f"{name} (AP {c.ap:.2f})")
        ax.plot(*c.operating, "o", color=line.get_color())
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("recall")
    ax.set_ylabel("precision")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    return png(fig)


def _ap_table(ev: Evaluation) -> pd.DataFrame:
    rows = []
    for name, by_pattern in ev.curves.items():
        for pattern, c in by_pattern.items():
            rows.append({
                "detector": name, "pattern": pattern, "AP": round(c.ap, 3),
                "positives": c.positives, "detections": len(c.scores),
                "operating recall": round(c.operating[0], 3),
                "operating precision": round(c.operating[1], 3),
            })  # fmt: skip
    return pd.DataFrame(rows)


def sections(ev: Evaluation) -> list[Section]:
    if not ev.curves:
        return [Section("field-metrics", TITLE, skipped=ev.skipped.get("frame-by-frame", ""))]
    paragraphs = [
        "Average precision is COCO's: the mean over 101 recall points of the best precision at "
        "that recall or beyond, detections ranked by their score; the dot on each curve is the "
        "detector as configured (every detection kept). Per pattern, true positives and misses "
        "count by the door's labelled pattern, false positives by the detected pattern.",
    ]
    tables = [Table(_ap_table(ev), "Average precision per detector and pattern (configured run)")]
    if ev.mot is not None and len(ev.mot):
        paragraphs.append(
            "Tracking with TrackEval's CLEAR MOT, IDF1 and HOTA: a track is reported from the "
            "frame it is confirmed on; a track's detection matches a door when the largest "
            "post-bearing error is within the match tolerance (similarity above 0.5). Also in "
            "tracking_detailed.csv and tracking_summary.txt."
        )
        tables.append(Table(ev.mot.round(3), "CLEAR MOT, IDF1 and HOTA per tracked run"))
    if ev.multiframe is not None and len(ev.multiframe.estimates):
        stats = error_statistics(ev.multiframe.estimates.position_error_m.to_numpy(float))
        paragraphs.append(
            "The EKF's position error (robot in the door frame, Posada §3.1) as evo's APE "
            "statistics (translation part, no alignment); the trajectories are in "
            "trajectories/ as TUM files (`evo_ape tum X.true.tum X.est.tum`)."
        )
        tables.append(Table(pd.DataFrame([{k: round(stats[k], 4) for k in STATISTICS}]),
                            "EKF position error (m)"))  # fmt: skip
    overall = {name: c["all"] for name, c in ev.curves.items()}
    figure = Figure(pr_figure(overall), "Precision against recall of every detector (all patterns)")
    return [Section("field-metrics", TITLE, paragraphs=tuple(paragraphs), tables=tuple(tables),
                    figures=(figure,))]  # fmt: skip
