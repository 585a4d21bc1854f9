"""Multi-frame evaluation (Posada §3.1 and §4): confirmed doors, latency, identity switches,
and the EKF's robot pose in the door frame against the labels.

The paper's detections (split extractor, enabled patterns) are tracked with
:func:`doorbench.track.tracker.track_sequence`, one run per labelled sequence and pass (the
tracker starts afresh when the scenario does). Each frame's detections are matched to its
doors as in the frame-by-frame evaluation; a track's door is the door its matched detections
name most often (majority; ties to the smaller id), a track with no matched detection is a
false hypothesis.

- Track-level precision: confirmed tracks that have a door, over confirmed tracks.
- Track-level recall: doors found by a confirmed track, over doors that could be confirmed
  (counted, i.e. detectable and in range, in at least ``TrackerParams.confirm_frames``
  frames of the run).
- Confirmation latency: frames and seconds from a door's first counted frame to the
  confirmation of its first confirmed track.
- Identity switches (CLEAR MOT): a door matched to a different track than the time before.
- EKF error: estimate of every frame of a confirmed track with a door against that door's
  ``robot_in_door`` label, by distance to the door.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from doorbench.detect.registry import PAPER_DETECTOR
from doorbench.evaluate.matching import MatchParams, counted, match_frame
from doorbench.evaluate.metrics import bin_columns, distance_bins
from doorbench.evaluate.tables import FrameResult
from doorbench.rates import Rate
from doorbench.records import Detection
from doorbench.track.tracker import TrackResult, identity_switches, track_sequence

if TYPE_CHECKING:
    from doorbench.config import Params


@dataclass(frozen=True)
class RunTracks:
    """One tracked run (sequence, pass) with its frames (a view of the evaluation's frames,
    which may be on disk) and the tracker's result."""

    sequence: str
    pass_index: int
    frames: Sequence[FrameResult]
    enabled: str  # the patterns tracked
    result: TrackResult

    @property
    def detections(self) -> Iterator[tuple[Detection, ...]]:
        """The tracked detections of each frame, in frame order."""
        return (tracked_detections(f, self.enabled) for f in self.frames)


@dataclass(frozen=True)
class MultiframeResult:
    runs: tuple[RunTracks, ...]
    tracks: pd.DataFrame  # one row per track: run, id, status, door, frames, confirmed_frame
    doors: pd.DataFrame  # one row per door that could be confirmed: found, latency
    estimates: pd.DataFrame  # one row per EKF estimate of a track with a door, with truth
    switches: int
    has_odometry: bool


def tracked_detections(f: FrameResult, enabled: str) -> tuple[Detection, ...]:
    return tuple(d for d in f.detections.get(PAPER_DETECTOR, ()) if d.pattern in enabled)


def runs(frames: Sequence[FrameResult]) -> list[Sequence[FrameResult]]:
    """Frames split into consecutive runs of the same (sequence, pass), each a slice of
    ``frames``; unlabelled frames continue the run they fall in."""
    starts: list[int] = []
    key: tuple[str, int] | None = None
    for i, f in enumerate(frames):
        k = (f.labels.sequence, f.labels.pass_index) if f.labels else key
        if not starts or k != key:
            starts.append(i)
            key = k
    return [frames[a:b] for a, b in zip(starts, [*starts[1:], len(frames)], strict=True)]


def _majority(names: list[str]) -> str:
    if not names:
        return ""
    counts = Counter(names)
    top = max(counts.values())
    return min(n for n, c in counts.items() if c == top)


def evaluate_tracks(frames: Sequence[FrameResult], params: Params) -> MultiframeResult:
    """Track every run and score the tracks against the labels (module docstring)."""
    enabled = params.detector.patterns.patterns_enabled
    done: list[RunTracks] = []
    track_rows: list[dict[str, Any]] = []
    door_rows: list[dict[str, Any]] = []
    estimate_rows: list[dict[str, Any]] = []
    switch_matches: list[tuple[int, str, int]] = []
    for r, group in enumerate(runs(frames)):
        result = track_sequence(
            ((f.index, f.stamp_ns, f.odom, tracked_detections(f, enabled)) for f in group),
            params.tracker,
            params.ekf,
        )
        seq = group[0].labels.sequence if group[0].labels else ""
        pas = group[0].labels.pass_index if group[0].labels else 0
        run = RunTracks(seq, pas, group, enabled, result)
        done.append(run)
        named = _track_doors(run, params.match, switch_matches, r)
        track_rows += [
            {
                "run": r,
                "sequence": seq,
                "pass_index": pas,
                "track": t.id,
                "status": t.status,
                "door_id": named.get(t.id, ""),
                "frames": len(t.frames),
                "first_frame": t.frames[0],
                "confirmed_frame": t.confirmed_frame,
            }
            for t in result.tracks
        ]
        door_rows += _door_rows(r, group, result, named, params)
        estimate_rows += _estimate_rows(r, group, result, named)
    return MultiframeResult(
        runs=tuple(done),
        tracks=pd.DataFrame(track_rows, columns=TRACK_COLUMNS),
        doors=pd.DataFrame(door_rows, columns=DOOR_COLUMNS),
        estimates=pd.DataFrame(estimate_rows, columns=ESTIMATE_COLUMNS),
        switches=identity_switches(switch_matches),
        has_odometry=any(r.result.has_odometry for r in done),
    )


TRACK_COLUMNS = [
    "run", "sequence", "pass_index", "track", "status", "door_id", "frames", "first_frame",
    "confirmed_frame",
]  # fmt: skip
DOOR_COLUMNS = [
    "run", "door_id", "first_frame", "detectable_frames", "found", "confirmed_frame",
    "latency_frames", "latency_s",
]  # fmt: skip
ESTIMATE_COLUMNS = [
    "run", "frame", "t_s", "track", "door_id", "distance_m", "x", "y", "theta", "z_x", "z_y",
    "z_theta", "true_x", "true_y", "true_theta", "position_error_m", "heading_error_deg",
]  # fmt: skip


def _track_doors(
    tracked: RunTracks,
    match: MatchParams,
    switch_matches: list[tuple[int, str, int]],
    run: int,
) -> dict[int, str]:
    """Door of each track by majority of its matched detections; collects (frame, door, track)."""
    names: dict[int, list[str]] = {}
    frames = zip(tracked.frames, tracked.detections, tracked.result.frames, strict=True)
    for f, d, ft in frames:
        if f.labels is None:
            continue
        m = match_frame(d, f.labels.doors, match)
        for p in m.true_positives:
            track = ft.track_of_detection[p.det]
            door = f.labels.doors[p.door].id
            names.setdefault(track, []).append(door)
            switch_matches.append((f.index, f"{run}/{door}", track))
    return {t: _majority(n) for t, n in names.items()}


def _door_rows(
    run: int,
    group: Sequence[FrameResult],
    result: TrackResult,
    named: dict[int, str],
    params: Params,
) -> list[dict[str, Any]]:
    need = params.tracker.confirm_frames
    first: dict[str, FrameResult] = {}
    seen: Counter[str] = Counter()
    for f in group:
        for d in f.labels.doors if f.labels else ():
            if counted(d, params.match):
                first.setdefault(d.id, f)
                seen[d.id] += 1
    stamp = {f.index: f.stamp_ns for f in group}
    position = {f.index: i for i, f in enumerate(group)}
    rows = []
    for door in sorted(first):
        if seen[door] < need:
            continue
        confirmed = sorted(
            t.confirmed_frame
            for t in result.tracks
            if t.confirmed_frame is not None and named.get(t.id) == door
        )
        f0 = first[door]
        c = confirmed[0] if confirmed else None
        rows.append(
            {
                "run": run,
                "door_id": door,
                "first_frame": f0.index,
                "detectable_frames": seen[door],
                "found": c is not None,
                "confirmed_frame": c,
                "latency_frames": position[c] - position[f0.index] if c is not None else None,
                "latency_s": (stamp[c] - f0.stamp_ns) / 1e9 if c is not None else None,
            }
        )
    return rows


def _estimate_rows(
    run: int, group: Sequence[FrameResult], result: TrackResult, named: dict[int, str]
) -> list[dict[str, Any]]:
    confirmed = {t.id for t in result.tracks if t.confirmed_frame is not None}
    t0 = group[0].stamp_ns
    rows = []
    for f, ft in zip(group, result.frames, strict=True):
        doors = {d.id: d for d in f.labels.doors} if f.labels else {}
        for e in ft.estimates:
            door = doors.get(named.get(e.track, ""))
            if e.track not in confirmed or door is None:
                continue
            truth, z = door.robot_in_door, e.measurement
            rows.append(
                {
                    "run": run,
                    "frame": f.index,
                    "t_s": (f.stamp_ns - t0) / 1e9,
                    "track": e.track,
                    "door_id": door.id,
                    "distance_m": door.distance,
                    "x": e.pose.x,
                    "y": e.pose.y,
                    "theta": e.pose.theta,
                    "z_x": z.x if z else math.nan,
                    "z_y": z.y if z else math.nan,
                    "z_theta": z.theta if z else math.nan,
                    "true_x": truth.x,
                    "true_y": truth.y,
                    "true_theta": truth.theta,
                    "position_error_m": math.hypot(e.pose.x - truth.x, e.pose.y - truth.y),
                    "heading_error_deg": abs(
                        math.degrees(
                            math.atan2(
                                math.sin(e.pose.theta - truth.theta),
                                math.cos(e.pose.theta - truth.theta),
                            )
                        )
                    ),  # fmt: skip
                }
            )
    return rows


# ---- summaries ------------------------------------------------------------------------------
def track_metrics(mf: MultiframeResult, params: MatchParams) -> dict[str, Any]:
    """JSON-ready multi-frame figures."""
    c = params.confidence
    confirmed = mf.tracks[mf.tracks.status == "confirmed"]
    precision = Rate(int((confirmed.door_id != "").sum()), len(confirmed), c)
    recall = Rate(int(mf.doors.found.sum()), len(mf.doors), c)
    found = mf.doors[mf.doors.found.astype(bool)]  # an empty column is object: a column pick
    false = mf.tracks[mf.tracks.door_id == ""]
    return {
        "tracks": len(mf.tracks),
        "confirmed_tracks": len(confirmed),
        "precision": precision.to_json(),
        "recall": recall.to_json(),
        "false_hypotheses": len(false),
        "false_hypotheses_rejected": Rate(
            int((false.status != "confirmed").sum()), len(false), c
        ).to_json(),
        "latency_frames_median": _median(found.latency_frames),
        "latency_s_median": _median(found.latency_s),
        "identity_switches": mf.switches,
        "ekf": ekf_metrics(mf.estimates, params),
    }


def _median(values: pd.Series) -> float | None:
    return float(np.median(values.astype(float))) if len(values) else None


def ekf_by_distance(estimates: pd.DataFrame, bins: Sequence[float]) -> pd.DataFrame:
    """Mean position and heading error of the EKF per distance bin, with counts."""
    rows = []
    for interval, g in estimates.groupby(distance_bins(estimates.distance_m, bins), observed=False):
        rows.append(
            {
                **bin_columns(interval),
                "n": len(g),
                "position_m": float(g.position_error_m.mean()) if len(g) else None,
                "heading_deg": float(g.heading_error_deg.mean()) if len(g) else None,
            }
        )
    return pd.DataFrame(rows)


def ekf_metrics(estimates: pd.DataFrame, params: MatchParams) -> dict[str, Any]:
    if estimates.empty:
        return {"estimates": 0}
    return {
        "estimates": len(estimates),
        "position_error_m_mean": round(float(estimates.position_error_m.mean()), 6),
        "position_error_m_median": round(float(estimates.position_error_m.median()), 6),
        "heading_error_deg_mean": round(float(estimates.heading_error_deg.mean()), 6),
        "by_distance": [
            {k: (round(v, 6) if isinstance(v, float) else v) for k, v in row.items()}
            for row in ekf_by_distance(estimates, params.distance_bins_m)
            .drop(columns=["lo", "hi"])
            .to_dict("records")
        ],
    }


def state_metrics(m: pd.DataFrame, params: MatchParams) -> dict[str, Any]:
    """Door state (Posada §3.2) of matched split detections against the labels; ``ajar`` is
    counted as ``open`` (a leaf off the frame leaves the gap textured, and the paper's test is
    binary: traverse or not). Doors whose labelled state is unknown are left out and counted."""
    assessed = m[(m.outcome == "tp") & (m.det_state != "")]
    rows = assessed[assessed.label_state != "unknown"]
    truth = rows.label_state.replace("ajar", "open")
    agree = int((truth == rows.det_state).sum())
    table = pd.crosstab(truth, rows.det_state).reindex(
        index=["closed", "open"], columns=["closed", "open"], fill_value=0
    )
    return {
        "accuracy": Rate(agree, len(rows), params.confidence).to_json(),
        "unknown_state": len(assessed) - len(rows),
        "confusion": {k: {kk: int(vv) for kk, vv in r.items()} for k, r in table.iterrows()},
    }
