"""Lee §4.3 reproduced: areas, features and p(door) per pass, before and after doors open.

Frames are folded pass by pass (``FrameLabels.sequence`` and ``pass_index``) into world-frame
area maps (:mod:`doorbench.bayes.areas`); at the end of each pass every area kept gets its
five features (:mod:`doorbench.bayes.features`; OC against the same area on the previous pass
of the sequence) and its p(door), entropy and decision (:mod:`doorbench.bayes.network`). Each
area is paired with its truth (the recording's ``WallAreas`` of that pass) by overlap along
the wall. Area numbers follow the first pass's path along the hallway, as Lee's Figs. 8 and
9 number them, and an area keeps its number on later passes.

The result holds tidy tables; :func:`sections` turns it into the report's sections.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import pandas as pd
from tqdm import tqdm

from doorbench.bayes.areas import (
    AreaMap,
    AreaObservation,
    TrackedArea,
    match_by_overlap,
    overlap_iou,
    range_at,
    scan_points,
    segment_areas,
    to_robot,
    to_world,
    wrap,
)
from doorbench.bayes.features import detect_knob, pass_features
from doorbench.bayes.network import FEATURE_NAMES, classify, decide
from doorbench.bayes.params import BayesParams
from doorbench.camera import Camera
from doorbench.errors import DoorbenchError
from doorbench.rates import Rate
from doorbench.records import Frame, Pose2D, WallArea, WallAreas

PassKey = tuple[str, int]  # (sequence, pass_index)
Bearings = Callable[[Frame, Camera], np.ndarray]
GROUPS = ("door opened", "door stayed closed", "door open both passes", "door other", "wall")


class RecordingLike(Protocol):
    """What :func:`evaluate_recording` needs of ``doorbench.data.reader.Recording``."""

    @property
    def camera(self) -> Camera: ...

    def __len__(self) -> int: ...

    def frames(self, indices: Sequence[int] | None = None) -> Iterable[Frame]: ...

    def areas(self) -> list[WallAreas]: ...


@dataclass
class BayesResult:
    """Everything the §4.3 experiment measured, as tables (one row per area and pass)."""

    params: BayesParams
    areas: pd.DataFrame  # see _pass_table for the columns
    comparison: pd.DataFrame  # first vs second pass, one row per area number
    frames_used: int = 0
    frames_skipped: dict[str, int] = field(default_factory=dict)
    vertical_lines: str = "detector"

    def decided(self, threshold: float | None = None) -> pd.DataFrame:
        """Areas with a truth, their decision at ``threshold`` (default: the parameter)."""
        t = self.params.entropy_threshold if threshold is None else threshold
        if self.areas.empty:
            return pd.DataFrame(columns=["truth", "p_door", "entropy", "decision"])
        rows = self.areas[self.areas["truth"] != ""].copy()
        rows["decision"] = decide(rows["p_door"].to_numpy(), rows["entropy"].to_numpy(), t)
        return rows

    def accuracy_coverage(self, threshold: float | None = None) -> tuple[Rate, Rate]:
        """Accuracy of the sure decisions and their coverage, with counts (truth areas)."""
        rows = self.decided(threshold)
        sure = rows[rows["decision"] != "possible door"]
        correct = int((sure["decision"] == sure["truth"]).sum())
        return Rate(correct, len(sure)), Rate(len(sure), len(rows))

    def threshold_curve(self, thresholds: np.ndarray | None = None) -> pd.DataFrame:
        """Accuracy and coverage of the decision against the entropy threshold."""
        ts = np.linspace(0.0, 1.0, 101) if thresholds is None else thresholds
        rows = []
        for t in ts:
            acc, cov = self.accuracy_coverage(float(t))
            rows.append(
                {
                    "threshold": float(t),
                    "accuracy": acc.value,
                    "correct": acc.k,
                    "decided": acc.n,
                    "coverage": cov.value,
                    "areas": cov.n,
                }
            )
        return pd.DataFrame(rows)

    def entropy_summary(self) -> pd.DataFrame:
        """How entropy and p(door) moved from the first to the second pass, per truth group
        (numbers: means, and counts of the group's ``areas``)."""
        if self.comparison.empty:
            return pd.DataFrame()
        c = self.comparison.dropna(subset=["entropy_1", "entropy_2"])
        rows = []
        for g in GROUPS:
            s = c[c["group"] == g]
            if s.empty:
                continue
            dh = s["entropy_2"] - s["entropy_1"]
            rows.append(
                {
                    "group": g,
                    "areas": len(s),
                    "entropy_pass1_mean_bits": s["entropy_1"].mean(),
                    "entropy_pass2_mean_bits": s["entropy_2"].mean(),
                    "entropy_fell": int((dh < 0).sum()),
                    "p_door_pass1_mean": s["p_door_1"].mean(),
                    "p_door_pass2_mean": s["p_door_2"].mean(),
                    "decision_changed": int(s["changed"].sum()),
                }
            )
        return pd.DataFrame(rows)

    def to_json(self) -> dict[str, Any]:
        acc, cov = self.accuracy_coverage()
        return {
            "vertical_lines": self.vertical_lines,
            "frames_used": self.frames_used,
            "frames_skipped": dict(self.frames_skipped),
            "areas": int(len(self.areas)),
            "areas_with_truth": int((self.areas["truth"] != "").sum()) if len(self.areas) else 0,
            "entropy_threshold": self.params.entropy_threshold,
            "accuracy": acc.to_json(),
            "coverage": cov.to_json(),
            "decision_changed": int(self.comparison["changed"].sum())
            if len(self.comparison)
            else 0,
            "entropy_summary": self.entropy_summary().to_dict(orient="records"),
        }


def detector_bearings(detector_params: Any, params: BayesParams) -> Bearings:
    """Vertical-line bearings from the omni detector's line stage (Posada §2.2, helper H3).

    ``double_lines="both"`` keeps both lines of a double (the verticals after merging): a
    door frame's two edges bound Lee's narrow door-frame area, which DF counts; verticals
    spanning less than ``min_line_span_deg`` of elevation (a lever, a picture's edge,
    texture) cut no area. "one" is the detector's ``vertical_bearings`` as it is.
    """
    try:
        from doorbench.detect.pipeline import DetectorParams, vertical_bearings
    except ImportError as exc:  # the detector is another part of the toolkit
        raise DoorbenchError(
            f"the omni detector's line stage is not available ({exc}); use vertical_lines: truth"
        ) from exc
    dp = DetectorParams() if detector_params is None else detector_params
    both = params.double_lines == "both"
    span = params.min_line_span_deg if both else 0.0

    def bearings(frame: Frame, camera: Camera) -> np.ndarray:
        return vertical_bearings(
            frame.image, camera, dp, double_lines="both" if both else "one", min_span_deg=span
        )

    return bearings


def stage_bearings(stage: Any, camera: Camera, params: BayesParams) -> np.ndarray:
    """The bearings :func:`detector_bearings` gives, from a frame's line stage already
    computed (``detect.lines.LineStage``; the evaluation's workers have it from the
    detector): the same selection as ``detect.pipeline.vertical_bearings``."""
    from doorbench.detect.pipeline import line_bearings

    both = params.double_lines == "both"
    span = params.min_line_span_deg if both else 0.0
    return line_bearings(stage, camera, double_lines="both" if both else "one", min_span_deg=span)


def truth_line_points(truth: WallAreas, pose: Pose2D) -> np.ndarray:
    """World points of the truth's vertical lines: the areas' ends on the wall plane, except
    where two leaves of a closed double door meet: that edge lies at the leaves' depth."""
    points = []
    leaf_ends: dict[tuple[float, float], list[WallArea]] = {}
    for a in truth.areas:
        for x, y in ((a.x0, a.y0), (a.x1, a.y1)):
            points.append((x, y))
            if a.is_door:
                leaf_ends.setdefault((round(x, 4), round(y, 4)), []).append(a)
    for (x, y), leaves in leaf_ends.items():
        a = leaves[0]
        if len(leaves) < 2 or a.state != "closed" or not np.isfinite(a.depth):
            continue
        d = np.array([a.x1 - a.x0, a.y1 - a.y0]) / max(a.width, 1e-9)
        normal = np.array([-d[1], d[0]])
        if normal @ (np.array([x, y]) - [pose.x, pose.y]) < 0:  # away from the robot
            normal = -normal
        points.remove((x, y))
        points.append(tuple(np.array([x, y]) + a.depth * normal))
    return np.unique(np.round(np.array(points, float), 4), axis=0).reshape(-1, 2)


def truth_bearings(truth: WallAreas, pose: Pose2D, frame: Frame, params: BayesParams) -> np.ndarray:
    """Bearings of the truth's vertical lines seen from ``pose`` (ground truth), not occluded."""
    p = to_robot(truth_line_points(truth, pose), pose)
    if len(p) == 0:
        return np.zeros(0)
    dist = np.hypot(p[:, 0], p[:, 1])
    b = np.arctan2(p[:, 1], p[:, 0])
    keep = dist <= params.max_range_m
    if frame.scan is not None:  # hidden behind a nearer surface: no line in the image
        angles = np.mod(frame.scan.angles() + np.pi, 2 * np.pi) - np.pi
        order = np.argsort(angles)
        seen = np.interp(b, angles[order], np.nan_to_num(frame.scan.ranges[order], nan=np.inf))
        keep &= seen >= dist - 0.05
    return b[keep]


def _pose(frame: Frame, params: BayesParams) -> Pose2D | None:
    if params.pose_source == "ground_truth":
        return frame.ground_truth
    return frame.odom.pose if frame.odom is not None else None


def _key(frame: Frame) -> PassKey:
    return (frame.labels.sequence, frame.labels.pass_index) if frame.labels else ("", 0)


@dataclass
class _Pass:
    amap: AreaMap
    path: list[tuple[float, float]] = field(default_factory=list)


@dataclass(frozen=True)
class FrameAreas:
    """What one frame adds to its pass's area map: the areas it sees, whether each shows a
    knob, and where the robot was (the pass's path numbers the areas)."""

    key: PassKey
    position: tuple[float, float]
    observations: tuple[AreaObservation, ...]
    knobs: tuple[bool, ...]


def observe(
    frame: Frame,
    camera: Camera,
    truth: dict[PassKey, WallAreas],
    params: BayesParams,
    bearings: Bearings | None = None,
) -> FrameAreas | str:
    """One frame's areas and knobs, or the reason the frame is not used.

    Frames are independent here (only :func:`fold` is sequential), so the evaluation's
    workers run this beside the detector. When there is wall-area truth, only the passes it
    covers are used (the other sequences cannot be scored); without any, every pass is used
    (detector lines).
    """
    pose = _pose(frame, params)
    if pose is None:
        return f"no {params.pose_source} pose"
    if frame.scan is None:
        return "no scan"
    key = _key(frame)
    if (truth or bearings is None) and key not in truth:
        return "no wall-area truth for its pass"  # scored passes only (Lee §4.3)
    if bearings is None:  # the truth's lines are where the robot truly is, whatever the map
        seen_from = frame.ground_truth or pose
        lines = truth_bearings(truth[key], seen_from, frame, params)
    else:
        lines = bearings(frame, camera)
    obs = segment_areas(lines, frame.scan, pose, params)
    knobs = tuple(detect_knob(frame.image, camera, o, params) is not None for o in obs)
    return FrameAreas(key, (pose.x, pose.y), tuple(obs), knobs)


def fold(
    observed: Iterable[FrameAreas | str], params: BayesParams
) -> tuple[dict[PassKey, _Pass], int, dict[str, int]]:
    """Fold frames' areas, in frame order, into one world-frame area map per pass; count the
    frames used and those skipped (by reason)."""
    passes: dict[PassKey, _Pass] = {}
    skipped: dict[str, int] = {}
    used = 0
    for o in observed:
        if isinstance(o, str):
            skipped[o] = skipped.get(o, 0) + 1
            continue
        p = passes.setdefault(o.key, _Pass(AreaMap(params)))
        p.amap.add(list(o.observations), list(o.knobs))
        p.path.append(o.position)
        used += 1
    return passes, used, skipped


def _path_position(ends: np.ndarray, path: np.ndarray) -> tuple[float, float]:
    """Arc length of the path point nearest the area's middle, and which side it lies on."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    mid = ends.mean(axis=0)
    k = int(np.argmin(np.hypot(*(path - mid).T)))
    heading = path[min(k + 1, len(path) - 1)] - path[max(k - 1, 0)]
    side = float(np.sign(heading[0] * (mid - path[k])[1] - heading[1] * (mid - path[k])[0]))
    return float(s[k]), side


def _truth_row(area: WallArea | None, iou: float) -> dict[str, Any]:
    if area is None:
        return {
            "truth": "",
            "truth_id": "",
            "truth_state": "",
            "truth_width_mm": np.nan,
            "truth_depth_m": np.nan,
            "truth_frames": -1,
            "truth_knob": False,
            "iou": iou,
        }
    return {
        "truth": "door" if area.is_door else "wall",
        "truth_id": area.door_id or area.id,
        "truth_state": area.state,
        "truth_width_mm": 1000.0 * area.width,
        "truth_depth_m": area.depth,
        "truth_frames": area.frames,
        "truth_knob": area.knob,
        "iou": iou,
    }


def _pass_table(
    key: PassKey,
    areas: list[TrackedArea],
    numbers: list[int],
    previous_depths: list[float | None],
    truth: WallAreas | None,
    params: BayesParams,
) -> pd.DataFrame:
    ends = [a.mean_ends() for a in areas]
    truth_areas = list(truth.areas) if truth is not None else []
    truth_ends = [np.array([[t.x0, t.y0], [t.x1, t.y1]]) for t in truth_areas]
    matched = match_by_overlap(ends, truth_ends, params)
    rows = []
    for a, e, n, f, m in zip(
        areas, ends, numbers, pass_features(areas, previous_depths, params), matched, strict=True
    ):
        c = classify(f, params)
        t = truth_areas[m] if m is not None else None
        iou = 0.0 if m is None else overlap_iou(e, truth_ends[m], params.max_lateral_m)
        rows.append(
            {
                "sequence": key[0],
                "pass": key[1],
                "area": n,
                "views": len(a.widths),
                "x0": e[0, 0],
                "y0": e[0, 1],
                "x1": e[1, 0],
                "y1": e[1, 1],
                "width_mm": f.width_mm,
                "depth_m": a.depth(),
                "knob_share": a.knob_share(),
                "DF": f.frames,
                "D": f.depth,
                "DK": f.knob,
                "OC": f.change,
                **{f"p_{name}": q for name, q in zip(FEATURE_NAMES, c.factors, strict=True)},
                "p_door": c.p_door,
                "entropy": c.entropy,
                "decision": c.decision,
                **_truth_row(t, iou),
            }
        )
    return pd.DataFrame(rows)


def classify_passes(
    passes: dict[PassKey, _Pass], truth: dict[PassKey, WallAreas], params: BayesParams
) -> pd.DataFrame:
    """Features, p(door), entropy, decision and truth of every area of every pass."""
    tables = []
    for sequence in sorted({k[0] for k in passes}):
        keys = sorted(k for k in passes if k[0] == sequence)
        prev_areas: list[TrackedArea] = []
        prev_numbers: list[int] = []
        first_path = np.asarray(passes[keys[0]].path)
        next_number = 1
        for key in keys:
            areas = passes[key].amap.kept()
            ends = [a.mean_ends() for a in areas]
            if key == keys[0]:  # number along the first pass's path (Lee Figs. 8, 9)
                order = sorted(range(len(areas)), key=lambda i: _path_position(ends[i], first_path))
                areas = [areas[i] for i in order]
                ends = [ends[i] for i in order]
            before = match_by_overlap(ends, [a.mean_ends() for a in prev_areas], params)
            numbers: list[int] = []
            previous: list[float | None] = []
            for m in before:
                if m is None:
                    numbers.append(next_number)
                    next_number += 1
                    previous.append(None)
                else:
                    numbers.append(prev_numbers[m])
                    previous.append(prev_areas[m].depth())
            tables.append(_pass_table(key, areas, numbers, previous, truth.get(key), params))
            prev_areas, prev_numbers = areas, numbers
    return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()


def _group(row: pd.Series) -> str:
    if row["truth"] == "wall":
        return "wall"
    if row["truth"] != "door":
        return "no truth"
    s1, s2 = row["truth_state_1"], row["truth_state_2"]
    if s1 == "closed" and s2 in ("open", "ajar"):
        return "door opened"
    if s1 == "closed" and s2 == "closed":
        return "door stayed closed"
    if s1 in ("open", "ajar") and s2 in ("open", "ajar"):
        return "door open both passes"
    return "door other"


def compare_passes(areas: pd.DataFrame) -> pd.DataFrame:
    """First against second pass of each sequence, one row per area number (Figs. 8, 9)."""
    cols = ["p_door", "entropy", "decision", "truth", "truth_state", "OC", "width_mm"]
    out = []
    if areas.empty:
        return pd.DataFrame()
    for sequence, seq in areas.groupby("sequence", sort=True):
        passes = sorted(seq["pass"].unique())
        if len(passes) < 2:
            continue
        one = seq[seq["pass"] == passes[0]].set_index("area")[cols]
        two = seq[seq["pass"] == passes[1]].set_index("area")[cols]
        both = one.add_suffix("_1").join(two.add_suffix("_2"), how="outer")
        both["truth"] = both["truth_1"].where(both["truth_1"].fillna("") != "", both["truth_2"])
        both["truth"] = both["truth"].fillna("")
        seen = both["decision_1"].notna() & both["decision_2"].notna()
        both["changed"] = seen & (both["decision_1"] != both["decision_2"])
        both["group"] = both.apply(_group, axis=1)
        both.insert(0, "sequence", sequence)
        out.append(both.reset_index())
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame()


def run_experiment(
    frames: Iterable[Frame],
    camera: Camera,
    truth: Sequence[WallAreas],
    params: BayesParams,
    bearings: Bearings | None = None,
    total: int | None = None,
    progress: bool = True,
) -> BayesResult:
    """Lee §4.3 on frames (pure: frames and truth in, tables out).

    ``bearings``: the vertical-line source; None uses the truth areas' ends
    (``vertical_lines: truth``), which isolates the classifier from the line detector.
    """
    by_pass = truth_by_pass(truth)
    bar = tqdm(frames, total=total, desc="bayes areas", disable=None if progress else True)
    observed = (observe(f, camera, by_pass, params, bearings) for f in bar)
    return run_observed(observed, truth, params, "truth" if bearings is None else "detector")


def truth_by_pass(truth: Sequence[WallAreas]) -> dict[PassKey, WallAreas]:
    return {(t.sequence, t.pass_index): t for t in truth}


def run_observed(
    observed: Iterable[FrameAreas | str],
    truth: Sequence[WallAreas],
    params: BayesParams,
    vertical_lines: str,
) -> BayesResult:
    """Lee §4.3 from frames' areas already observed (:func:`observe`), in frame order."""
    by_pass = truth_by_pass(truth)
    passes, used, skipped = fold(observed, params)
    areas = classify_passes(passes, by_pass, params)
    return BayesResult(
        params=params,
        areas=areas,
        comparison=compare_passes(areas),
        frames_used=used,
        frames_skipped=skipped,
        vertical_lines=vertical_lines,
    )


def evaluate_recording(
    recording: RecordingLike,
    params: BayesParams | None = None,
    detector_params: Any = None,
    progress: bool = True,
) -> BayesResult:
    """The §4.3 experiment on an opened recording (``doorbench.data.reader.open_recording``)."""
    params = BayesParams() if params is None else params
    bearings = (
        detector_bearings(detector_params, params) if params.vertical_lines == "detector" else None
    )
    return run_experiment(
        recording.frames(),
        recording.camera,
        recording.areas(),
        params,
        bearings,
        total=len(recording),
        progress=progress,
    )


def truth_from_labels(frames: Sequence[Frame], params: BayesParams) -> list[WallAreas]:
    """Door areas located from the frames' door labels, for frames without ``WallAreas``.

    Each labelled door whose two posts are visible is put in the world frame with the scan
    range at its post bearings and the ground-truth pose; a door's segment is the median over
    the frames of its pass. Only doors: every other area is then a wall.
    """
    posts: dict[tuple[str, int, str], list[np.ndarray]] = {}
    states: dict[tuple[str, int, str], str] = {}
    for f in frames:
        if f.labels is None or f.ground_truth is None or f.scan is None:
            continue
        b, r = scan_points(f.scan, params.max_range_m)
        order = np.argsort(b)
        for door in f.labels.doors:
            if not all(door.post_visible):
                continue
            ranges = [range_at(b[order], r[order], float(wrap(pb))) for pb in door.post_bearing]
            if not all(np.isfinite(ranges)):
                continue
            local = np.array(
                [
                    [q * np.cos(pb), q * np.sin(pb)]
                    for q, pb in zip(ranges, door.post_bearing, strict=True)
                ]
            )
            key = (f.labels.sequence, f.labels.pass_index, door.id)
            posts.setdefault(key, []).append(to_world(local, f.ground_truth))
            states[key] = door.state or ""  # unknown: as a wall area's ''
    by_pass: dict[PassKey, list[WallArea]] = {}
    for (seq, pas, ident), segs in sorted(posts.items()):
        e = np.median(np.stack(segs), axis=0)
        width = float(np.linalg.norm(e[1] - e[0]))
        area = WallArea(
            ident,
            e[0, 0],
            e[0, 1],
            e[1, 0],
            e[1, 1],
            width,
            float("nan"),
            True,
            ident,
            states[(seq, pas, ident)],
            -1,
            False,
        )
        by_pass.setdefault((seq, pas), []).append(area)
    return [WallAreas(0, s, p, tuple(a)) for (s, p), a in sorted(by_pass.items())]


def decision_figures(
    frames: Sequence[Frame],
    camera: Camera,
    params: BayesParams,
    truth: Sequence[WallAreas] | None = None,
    detector_params: Any = None,
) -> dict[str, float]:
    """Precision, recall, F1 of "door" decisions and accuracy of sure ones (NaN if undefined).

    Without ``truth`` the doors come from the frames' labels (:func:`truth_from_labels`)
    and every other area counts as a wall.
    """
    walls_by_default = truth is None
    truth = truth_from_labels(frames, params) if truth is None else truth
    bearings = (
        detector_bearings(detector_params, params) if params.vertical_lines == "detector" else None
    )
    result = run_experiment(frames, camera, truth, params, bearings, progress=False)
    if walls_by_default and not result.areas.empty:
        result.areas.loc[result.areas["truth"] == "", "truth"] = "wall"
    rows = result.decided() if not result.areas.empty else pd.DataFrame()
    if rows.empty:
        return dict.fromkeys(
            ("bayes_precision", "bayes_recall", "bayes_f1", "bayes_accuracy"), float("nan")
        )
    said_door = rows["decision"] == "door"
    is_door = rows["truth"] == "door"
    tp = int((said_door & is_door).sum())
    precision = tp / int(said_door.sum()) if said_door.any() else float("nan")
    recall = tp / int(is_door.sum()) if is_door.any() else float("nan")
    f1 = (
        2 * tp / (int(said_door.sum()) + int(is_door.sum()))
        if (said_door | is_door).any()
        else float("nan")
    )
    acc, _ = result.accuracy_coverage()
    return {
        "bayes_precision": precision,
        "bayes_recall": recall,
        "bayes_f1": f1,
        "bayes_accuracy": float("nan") if acc.value is None else acc.value,
    }
