"""The EKF's door-relative trajectories as trajectory tools see them: error statistics as evo
gives them (``evo.core.metrics.APE`` on the translation part, no alignment: rmse, mean,
median, std, min, max, sse; Grupp, evo, 2017) and TUM files that evo reads.

One trajectory per confirmed track with a door (a tracked run, Posada §3.1): the robot's
pose in the door frame as estimated (eq. 8) and as labelled, stamped like the frames.
"""

from __future__ import annotations

import math

import numpy as np

STATISTICS = ("rmse", "mean", "median", "std", "min", "max", "sse")


def error_statistics(errors: np.ndarray) -> dict[str, float]:
    """evo's statistics of an error array (std is the population standard deviation)."""
    e = np.asarray(errors, dtype=float)
    if not len(e):
        return dict.fromkeys(STATISTICS, math.nan)
    return {
        "rmse": float(np.sqrt(np.mean(e**2))),
        "mean": float(np.mean(e)),
        "median": float(np.median(e)),
        "std": float(np.std(e)),
        "min": float(np.min(e)),
        "max": float(np.max(e)),
        "sse": float(np.sum(e**2)),
    }


def tum_text(t_s: np.ndarray, x: np.ndarray, y: np.ndarray, theta: np.ndarray) -> str:
    """TUM trajectory lines ``timestamp tx ty tz qx qy qz qw`` of planar poses (z = 0, the
    heading a rotation about z)."""
    lines = [
        f"{t:.9f} {px:.12f} {py:.12f} 0 0 0 {math.sin(h / 2):.12f} {math.cos(h / 2):.12f}"
        for t, px, py, h in zip(t_s, x, y, theta, strict=True)
    ]
    return "\n".join(lines) + "\n"
