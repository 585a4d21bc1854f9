"""Closed-loop traversal figures as data: outcomes, rates, causes of failure, clearances.

Posada §4: traversals "repeated successfully and consistently about hundred times". An
episode with an open door succeeds when the robot is through it; one with a closed or ajar
door (a gap narrower than the robot) succeeds when the robot refuses it. A failed episode
gets the first cause in the chain of §3 that went wrong (:func:`cause`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd

from doorbench.evaluate.metrics import Rate
from doorbench.traverse.loop import EpisodeResult
from doorbench.traverse.params import PassParams

PAPER_TRAVERSALS = (100, 100)  # Posada §4: "about hundred times", all successful
CAUSES = (
    "missed door",
    "false door followed",
    "open door refused",
    "closed door attempted",
    "EKF off",
    "collision with post",
    "collision with leaf",
    "collision with wall",
    "collision with person",
    "collision with furniture",
    "collision with room",
    "servo oscillation",
)
# the followed door's estimated centre this far (m) from the target's: another door followed
FALSE_DOOR_M = 0.6
STATS = ("min_clearance", "threshold_offset", "threshold_heading_deg", "time_to_pass")


def cause(r: EpisodeResult, passing: PassParams | None = None) -> str:
    """Why an episode failed ('' if it did not): the first stage of §3 that went wrong."""
    passing = passing or PassParams()
    if r.correct:
        return ""
    if r.outcome == "gave-up":
        return "missed door"
    if r.outcome == "wrong-opening":  # passed through another opening of the door's wall
        return "false door followed"
    if r.outcome == "collision" and r.phase in ("approach", "turn", "check"):
        return f"collision with {r.contact}"
    if math.isfinite(r.stop_error) and r.stop_error > FALSE_DOOR_M:
        return "false door followed"
    if r.expected == "pass" and r.outcome == "refused":
        return "open door refused"
    if r.expected == "refuse":
        return "closed door attempted"
    if math.isfinite(r.stop_offset) and abs(r.stop_offset) > passing.ekf_off_m:
        return "EKF off"
    if r.outcome == "collision":
        return f"collision with {r.contact}"
    return "servo oscillation"  # a traversal that neither passed nor touched: timed out


def episode_table(results: Sequence[EpisodeResult], passing: PassParams) -> pd.DataFrame:
    """One row per episode (the trajectories left out), with its cause."""
    rows = []
    for r in results:
        row = {
            k: v
            for k, v in asdict(r).items()
            if k not in ("poses", "phases", "commands", "tracked")
        }
        row["correct"] = r.correct
        row["cause"] = cause(r, passing)
        row["threshold_heading_deg"] = math.degrees(r.threshold_heading)
        row["start_heading_deg"] = math.degrees(r.start_heading)
        rows.append(row)
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class TraversalSummary:
    """The figures of one perception's episodes."""

    perception: str
    episodes: pd.DataFrame
    success: Rate  # open doors passed
    refused: Rate  # closed and ajar doors refused
    correct: Rate  # all episodes
    causes: pd.DataFrame  # cause, episodes, share of the failures
    stats: pd.DataFrame  # figure, n, median, p5, p95, min, max (passed episodes)
    margin: pd.Series  # per passed episode: clearance minus (door width - robot width) / 2
    cpu_seconds: float


def _stats(passed: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for name in STATS:
        v = passed[name].to_numpy(float)
        v = v[np.isfinite(v)]
        q = np.percentile(v, [5, 50, 95]) if v.size else [math.nan] * 3
        rows.append(
            {
                "figure": name,
                "n": int(v.size),
                "median": float(q[1]),
                "p5": float(q[0]),
                "p95": float(q[2]),
                "min": float(v.min()) if v.size else math.nan,
                "max": float(v.max()) if v.size else math.nan,
            }
        )
    return pd.DataFrame(rows)


def summarise(
    results: Sequence[EpisodeResult], passing: PassParams, robot_width: float
) -> TraversalSummary:
    table = episode_table(results, passing)
    perception = str(table.perception.iloc[0]) if len(table) else ""
    openings = table[table.expected == "pass"]
    closed = table[table.expected == "refuse"]
    failed = table[~table.correct]
    counts = failed.cause.value_counts()
    causes = pd.DataFrame(
        [
            {
                "cause": c,
                "episodes": int(counts.get(c, 0)),
                "share of failures": Rate(int(counts.get(c, 0)), len(failed)),
            }
            for c in CAUSES
            if counts.get(c, 0)
        ],
        columns=["cause", "episodes", "share of failures"],
    )
    passed = table[table.outcome == "passed"]
    margin = passed.min_clearance - (passed.door_width - robot_width) / 2
    return TraversalSummary(
        perception=perception,
        episodes=table,
        success=Rate(int((openings.outcome == "passed").sum()), len(openings)),
        refused=Rate(int((closed.outcome == "refused").sum()), len(closed)),
        correct=Rate(int(table.correct.sum()), len(table)),
        causes=causes,
        stats=_stats(passed),
        margin=margin,
        cpu_seconds=float(table.cpu_seconds.sum()) if len(table) else 0.0,
    )


def metrics(summary: TraversalSummary) -> dict[str, Any]:
    """The figures as plain JSON values (metrics.json)."""
    return {
        "episodes": len(summary.episodes),
        "success": summary.success.to_json(),
        "closed_refused": summary.refused.to_json(),
        "correct": summary.correct.to_json(),
        "paper": {"traversals": PAPER_TRAVERSALS[1], "successful": PAPER_TRAVERSALS[0]},
        "causes": {str(r.cause): int(r.episodes) for r in summary.causes.itertuples()},
        "stats": {
            str(r.figure): {k: getattr(r, k) for k in ("n", "median", "p5", "p95", "min", "max")}
            for r in summary.stats.itertuples()
        },
        "cpu_seconds": summary.cpu_seconds,
    }
