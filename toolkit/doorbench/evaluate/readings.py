"""The papers' readings that change results, each measured both ways on the recording evaluated.

Where the papers are silent or can be read two ways, doorbench chooses (README, "Paper
readings chosen"). Each :class:`Reading` here is one such choice with its options (the
paper's words, doorbench's default, or both not in the paper), and the figure it moves:

- recognition readings (Posada §2.3 pattern order; the gates the paper does not have) move
  the F1 of single-frame detections (split extractor, patterns enabled);
- tracking readings (Posada §3.1 triangulation baseline; the EKF's process noise) move the
  EKF's position error (RMSE and median against the labels);
- Lee's readings (frame margin, OC threshold, pose source) move the accuracy of the sure
  decisions and the before/after change of §4.3 (doors that opened whose decision changed).

Only the stage a reading affects is run again, on what the evaluation already holds: the
workers recognise each frame's lines once more per recognition option and observe its wall
areas once more per pose option (:func:`frame_readings`, beside the detector, so no frame is
read twice); tracking options re-run the tracker on the stored detections, Lee's feature
options re-classify the stored observations. An option equal to the evaluated configuration
reuses the evaluation's own figures. Intervals: Wilson for proportions; for F1 and the
EKF errors a percentile bootstrap over frames (F1) or tracks (EKF), whose errors are
correlated within, with a fixed seed so the figures are reproducible.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from doorbench.bayes.experiment import Bearings, FrameAreas, PassKey, observe, run_observed
from doorbench.camera import Camera
from doorbench.detect.lines import LineStage
from doorbench.detect.patterns import recognise_matches
from doorbench.evaluate.metrics import Rate, precision, recall
from doorbench.evaluate.multiframe import evaluate_tracks
from doorbench.evaluate.tables import MATCH_COLUMNS, FrameResult, frame_match_rows, table_of
from doorbench.params import replace_path
from doorbench.records import PATTERNS, Detection, Frame, WallAreas
from doorbench.sim.odometry import OdometryParams

if TYPE_CHECKING:
    from doorbench.config import Params
    from doorbench.evaluate.dataset import DatasetResult
    from doorbench.evaluate.multiframe import MultiframeResult

Stage = Literal["recognition", "tracking", "classification", "observation"]
DEFAULT = "default"  # an option's value: the code's default for that parameter
BOOTSTRAP = 1000  # resamples for the bootstrap intervals
SEED = 0


@dataclass(frozen=True)
class Option:
    """One reading of a choice: its name, whose it is, and the parameters it sets."""

    name: str
    whose: str  # "paper..." (the paper's words), "doorbench", or whose else it is
    values: tuple[tuple[str, Any], ...]  # (dotted parameter, value or DEFAULT)

    @property
    def is_paper(self) -> bool:
        return self.whose.startswith("paper")

    def apply(self, params: Params) -> Params:
        defaults = type(params)()
        for path, value in self.values:
            params = replace_path(params, path, _get(defaults, path) if value is DEFAULT else value)
        return params


@dataclass(frozen=True)
class Reading:
    key: str  # the parameter (or gate) the choice is about
    label: str
    source: str
    stage: Stage
    options: tuple[Option, ...]


def _get(obj: Any, dotted: str) -> Any:
    for name in dotted.split("."):
        obj = getattr(obj, name)
    return obj


PATTERNS_AT = "detector.patterns"
NO_GATE = "paper: no such gate"
READINGS: tuple[Reading, ...] = (
    Reading("detector.patterns.order", "pattern order", "Posada §2.3", "recognition", (
        Option("doubles_first", "paper", ((f"{PATTERNS_AT}.order", "doubles_first"),)),
        Option("reconstructed", "design notes: table order a-j",
               ((f"{PATTERNS_AT}.order", "reconstructed"),)),
    )),
    Reading("detector.patterns.door_width_m", "door-width gate (at 2.05 m door height)",
            "not in Posada", "recognition", (
        Option("off", NO_GATE, ((f"{PATTERNS_AT}.door_width_m", (0.0, math.inf)),)),
        Option("on", "doorbench", ((f"{PATTERNS_AT}.door_width_m", DEFAULT),)),
    )),
    Reading("detector.patterns.max_overlap", "overlap gate", "not in Posada", "recognition", (
        Option("off", NO_GATE, ((f"{PATTERNS_AT}.max_overlap", 1.0),)),
        Option("on", "doorbench", ((f"{PATTERNS_AT}.max_overlap", DEFAULT),)),
    )),
    Reading("detector.patterns.min_post_length", "post-length gate", "not in Posada",
            "recognition", (
        Option("off", NO_GATE, ((f"{PATTERNS_AT}.min_post_length", 0.0),)),
        Option("on", "doorbench", ((f"{PATTERNS_AT}.min_post_length", DEFAULT),)),
    )),
    Reading("ekf.baseline", "triangulation baseline", "Posada §3.1, Fig. 4", "tracking", (
        Option("consecutive", "paper", (("ekf.baseline", "consecutive"),
                                         ("ekf.min_parallax_deg", 0.0))),
        Option("widest_parallax", "doorbench", (("ekf.baseline", "widest_parallax"),
                                                 ("ekf.min_parallax_deg", DEFAULT))),
    )),
    Reading("ekf.motion_alphas", "EKF process noise (Thrun alphas)", "not in Posada",
            "tracking", (
        Option("estimate", "doorbench", (("ekf.motion_alphas", DEFAULT),)),
        Option("simulator's own", "the truth on simulated data",
               (("ekf.motion_alphas", OdometryParams().alphas),)),
    )),
    Reading("bayes.frame_width_margin_m", "door-frame margin over 50 mm", "Lee §2",
            "classification", (
        Option("0 mm", "paper", (("bayes.frame_width_margin_m", 0.0),)),
        Option("margin", "doorbench", (("bayes.frame_width_margin_m", DEFAULT),)),
    )),
    Reading("bayes.oc_depth_change_m", "OC depth change", "not in Lee", "classification", (
        Option("0.15 m", "not in the paper", (("bayes.oc_depth_change_m", 0.15),)),
        Option("0.25 m", "not in the paper", (("bayes.oc_depth_change_m", 0.25),)),
    )),
    Reading("bayes.pose_source", "pose of the area map", "Lee §4 (GVG-SLAM)", "observation", (
        Option("odometry", "paper", (("bayes.pose_source", "odometry"),)),
        Option("ground_truth", "perfect poses",
               (("bayes.pose_source", "ground_truth"),)),
    )),
)  # fmt: skip


def variant_id(reading: Reading, option: Option) -> str:
    return f"{reading.key}={option.name}"


@functools.lru_cache(maxsize=4)
def _variants(params: Params, stage: Stage) -> tuple[tuple[str, Params], ...]:
    """(id, parameters) of the options of ``stage`` that differ from ``params``."""
    out = []
    for r in READINGS:
        if r.stage != stage:
            continue
        for o in r.options:
            p = o.apply(params)
            if p != params:
                out.append((variant_id(r, o), p))
    return tuple(out)


# ---- in the evaluation's workers ------------------------------------------------------------
def frame_readings(
    frame: Frame,
    camera: Camera,
    lines: LineStage,
    params: Params,
    wall_areas: Mapping[PassKey, WallAreas] | None,
    bearings: Bearings | None,
) -> dict[str, tuple[Detection, ...] | FrameAreas | str]:
    """One frame's detections under each recognition option (its split line stage recognised
    again, all patterns enabled as the evaluation does) and, when there is wall-area truth,
    its areas under each pose option (``frame`` as :func:`observe` takes it)."""
    out: dict[str, tuple[Detection, ...] | FrameAreas | str] = {}
    for vid, p in _variants(params, "recognition"):
        every = dataclasses.replace(p.detector.patterns, patterns_enabled=PATTERNS)
        out[vid] = tuple(m.detection for m in recognise_matches(lines, camera, every))
    if wall_areas:
        for vid, p in _variants(params, "observation"):
            out[vid] = observe(frame, camera, dict(wall_areas), p.bayes, bearings)
    return out


# ---- figures --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Measured:
    """A figure as measured: its value, a count (k of n or n) and an interval, JSON-ready."""

    value: float | None
    k: int | None
    n: int
    interval: tuple[float, float] | None

    @classmethod
    def of_rate(cls, r: Rate) -> Measured:
        return cls(r.value, r.k, r.n, r.interval)

    def to_json(self) -> dict[str, Any]:
        def rnd(x: float | None) -> float | None:
            return None if x is None else round(float(x), 6)

        return {
            "value": rnd(self.value),
            "k": self.k,
            "n": self.n,
            "ci": None if self.interval is None else [rnd(self.interval[0]), rnd(self.interval[1])],
        }


def bootstrap_ratio(
    numerator: np.ndarray, denominator: np.ndarray, confidence: float, root: bool = False
) -> tuple[float, float] | None:
    """Percentile interval of sum(numerator)/sum(denominator) (its square root if ``root``)
    resampling the clusters (rows) with replacement; None with fewer than two clusters."""
    k = len(numerator)
    if k < 2:
        return None
    idx = np.random.default_rng(SEED).integers(0, k, (BOOTSTRAP, k))
    den = denominator[idx].sum(axis=1)
    ratio = numerator[idx].sum(axis=1)[den > 0] / den[den > 0]
    if not len(ratio):
        return None
    ratio = np.sqrt(ratio) if root else ratio
    lo, hi = np.quantile(ratio, [(1 - confidence) / 2, (1 + confidence) / 2])
    return float(lo), float(hi)


def detection_figures(
    frames: Sequence[FrameResult], dets: Iterable[tuple[Detection, ...]], params: Params
) -> dict[str, Measured]:
    """F1, precision and recall of the split detections ``dets`` (one tuple per frame)."""
    enabled, match = params.detector.patterns.patterns_enabled, params.match
    rows = (
        row
        for f, d in zip(frames, dets, strict=True)
        for row in frame_match_rows(
            dataclasses.replace(f, detections={"split": d}, states=()),
            "split",
            "configured",
            enabled,
            match,
        )
    )
    m = table_of(rows, MATCH_COLUMNS)
    per = m.groupby("frame").outcome.value_counts().unstack(fill_value=0)
    per = per.reindex(columns=["tp", "fp", "fn"], fill_value=0)
    tp, fp, fn = (int(per[c].sum()) for c in ("tp", "fp", "fn"))
    denominator = 2 * tp + fp + fn
    ci = bootstrap_ratio(
        2 * per.tp.to_numpy(), (2 * per.tp + per.fp + per.fn).to_numpy(), match.confidence
    )
    return {
        "f1": Measured(2 * tp / denominator if denominator else None, 2 * tp, denominator, ci),
        "precision": Measured.of_rate(precision(m, match.confidence)),
        "recall": Measured.of_rate(recall(m, match.confidence)),
    }


def ekf_figures(mf: MultiframeResult, confidence: float) -> dict[str, Measured]:
    """RMSE and median of the EKF's position error, bootstrapped over tracks."""
    est = mf.estimates
    if est.empty:
        return {"rmse_m": Measured(None, None, 0, None), "median_m": Measured(None, None, 0, None)}
    e = est.position_error_m.to_numpy(float)
    by_track = est.assign(sq=e**2).groupby(["run", "track"])
    sse, n = by_track.sq.sum().to_numpy(), by_track.size().to_numpy().astype(float)
    rmse = math.sqrt(float(np.mean(e**2)))
    medians = by_track.position_error_m.median().to_numpy()
    med_ci = None
    if len(medians) >= 2:
        idx = np.random.default_rng(SEED).integers(0, len(medians), (BOOTSTRAP, len(medians)))
        groups = [g.to_numpy(float) for _, g in by_track.position_error_m]
        stats = [float(np.median(np.concatenate([groups[i] for i in row]))) for row in idx]
        lo, hi = np.quantile(stats, [(1 - confidence) / 2, (1 + confidence) / 2])
        med_ci = (float(lo), float(hi))
    return {
        "rmse_m": Measured(rmse, None, len(e), bootstrap_ratio(sse, n, confidence, root=True)),
        "median_m": Measured(float(np.median(e)), None, len(e), med_ci),
    }


def lee_figures(observed: Iterable[FrameAreas | str], result: DatasetResult, params: Params
                ) -> dict[str, Measured]:  # fmt: skip
    """Accuracy of the sure decisions, and doors that opened whose decision changed (§4.3)."""
    lines = "detector" if params.bayes.vertical_lines == "detector" else "truth"
    b = run_observed(observed, result.wall_areas, params.bayes, lines)
    c = params.match.confidence
    if b.areas.empty:
        acc = Rate(0, 0, c)
    else:
        a, _ = b.accuracy_coverage()
        acc = Rate(a.k, a.n, c)
    opened = b.comparison[b.comparison["group"] == "door opened"] if len(b.comparison) else None
    changed = Rate(0, 0, c) if opened is None else Rate(int(opened.changed.sum()), len(opened), c)
    return {"accuracy": Measured.of_rate(acc), "opened_changed": Measured.of_rate(changed)}


# ---- the whole table ------------------------------------------------------------------------
@dataclass(frozen=True)
class OptionResult:
    option: Option
    default: bool  # the code's default
    evaluated: bool  # the configuration this evaluation ran
    figures: dict[str, Measured]


@dataclass(frozen=True)
class ReadingResult:
    reading: Reading
    options: tuple[OptionResult, ...]
    skipped: str = ""

    def to_json(self) -> dict[str, Any]:
        r = self.reading
        out: dict[str, Any] = {"label": r.label, "source": r.source, "stage": r.stage}
        if self.skipped:
            return {**out, "skipped": self.skipped}
        out["options"] = [
            {
                "name": o.option.name,
                "whose": o.option.whose,
                "default": o.default,
                "evaluated": o.evaluated,
                **{k: f.to_json() for k, f in o.figures.items()},
            }
            for o in self.options
        ]
        return out


@dataclass(frozen=True)
class ReadingsResult:
    readings: tuple[ReadingResult, ...]

    def to_json(self) -> dict[str, Any]:
        return {r.reading.key: r.to_json() for r in self.readings}


def _skip_reason(stage: Stage, result: DatasetResult, mf: MultiframeResult | None) -> str:
    if not any(f.labels for f in result.frames):
        return "the recording has no door labels"
    if stage == "tracking":
        if mf is None or not mf.has_odometry:
            return "the recording has no odometry: the EKF needs it"
        return ""
    if stage in ("classification", "observation") and not result.wall_areas:
        return "the recording has no wall-area truth (/doors/areas) to score Lee's classifier"
    return ""


def measure(result: DatasetResult, mf: MultiframeResult | None) -> ReadingsResult:
    """Every reading's figure under each of its options (module docstring)."""
    params, c = result.params, result.params.match.confidence
    defaults = type(params)()
    frames = result.frames
    cache: dict[str, dict[str, Measured]] = {}

    def base(stage: Stage) -> dict[str, Measured]:
        key = stage if stage in ("recognition", "tracking") else "lee"
        if key not in cache:
            if stage == "recognition":
                cache[key] = detection_figures(
                    frames, (f.detections["split"] for f in frames), params
                )
            elif stage == "tracking":
                assert mf is not None
                cache[key] = ekf_figures(mf, c)
            else:
                cache[key] = lee_figures(_observed(frames, None), result, params)
        return cache[key]

    def variant(stage: Stage, vid: str, p: Params) -> dict[str, Measured]:
        if stage == "recognition":
            return detection_figures(frames, (_detections(f, vid) for f in frames), p)
        if stage == "tracking":
            return ekf_figures(evaluate_tracks(frames, p), c)
        return lee_figures(_observed(frames, vid if stage == "observation" else None), result, p)

    out = []
    for r in READINGS:
        why = _skip_reason(r.stage, result, mf)
        if why:
            out.append(ReadingResult(r, (), why))
            continue
        options = []
        for o in r.options:
            p = o.apply(params)
            figs = base(r.stage) if p == params else variant(r.stage, variant_id(r, o), p)
            options.append(OptionResult(o, o.apply(defaults) == defaults, p == params, figs))
        out.append(ReadingResult(r, tuple(options)))
    return ReadingsResult(tuple(out))


def _observed(frames: Sequence[FrameResult], vid: str | None) -> Iterator[FrameAreas | str]:
    """The frames' wall-area observations, the evaluation's own or a pose option's, read
    as they are folded."""
    picked = (f.bayes if vid is None else f.readings.get(vid) for f in frames)
    return (o for o in picked if isinstance(o, FrameAreas | str))


def _detections(f: FrameResult, vid: str) -> tuple[Detection, ...]:
    """A recognition option's detections of a frame (:func:`frame_readings`)."""
    found = f.readings[vid]
    assert isinstance(found, tuple)
    return found
