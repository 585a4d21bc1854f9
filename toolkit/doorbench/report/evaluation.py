"""The evaluation report as a list of :class:`Section` s, built by section providers.

A provider is a function ``(ReportInput) -> list[Section]``. :data:`PROVIDERS` lists the
evaluation's own (overview, frame by frame, baselines, multi-frame, door state), those of
the Bayesian classifier (Lee et al.), the papers' readings and the papers' choices; a
provider whose module is not installed, or whose input the recording lacks, gives a skipped
section with the reason, so the report always says what it does not show.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from doorbench.bayes.experiment import run_observed
from doorbench.data.spec import RecordingSpec
from doorbench.detect.registry import PAPER_DETECTOR, detector_names
from doorbench.errors import DoorbenchError
from doorbench.evaluate.metrics import (
    PAPER_FALSE_NEGATIVES,
    PAPER_FALSE_POSITIVES,
    by_distance,
    causes,
    confusion,
    paper_rates,
    per_pattern,
    precision,
    recall,
)
from doorbench.evaluate.multiframe import ekf_by_distance
from doorbench.evaluate.summary import MIN_VERDICT_FRAMES, Evaluation
from doorbench.rates import Rate
from doorbench.records import PATTERNS
from doorbench.report import figures
from doorbench.report.bayes import sections as bayes_sections
from doorbench.report.dataset import sections as dataset_sections
from doorbench.report.field_metrics import sections as field_sections
from doorbench.report.papers_choices import sections as choices_sections
from doorbench.report.readings import sections as readings_sections
from doorbench.report.rejections import sections as rejections_sections
from doorbench.report.section import Figure, Section, Table
from doorbench.tune.papers_choices import PapersChoicesResult, verdicts
from doorbench.tune.threshold_study import study

ImageLoader = Callable[[Sequence[int]], dict[int, np.ndarray]]
EXAMPLE_FRAMES = 6  # example frames drawn, worst first


@dataclass(frozen=True)
class ReportInput:
    """What providers draw from: the evaluation, a way to fetch frames' images again, and
    the recording itself for providers that run their own experiment on it."""

    evaluation: Evaluation
    spec: RecordingSpec
    images: ImageLoader | None = None
    progress: bool = False
    workers: int = 2  # for providers that run their own computation
    out: Path | None = None  # the report's folder, where providers may keep what they computed
    sweep_store: Path | None = None  # the stored papers'-choices sweep (`make tune`'s)
    reduced_sweep: bool = False  # a quick papers'-choices sweep on a few frames, if not stored


SectionProvider = Callable[[ReportInput], list[Section]]


def sibling_sweep_store(out: Path) -> Path:
    """Where the report in ``out`` looks for a stored papers'-choices sweep by default: the
    ``tune`` folder beside it (``make tune`` writes ``reports/tune`` beside
    ``reports/default``), so nothing depends on the working folder."""
    return out.parent / "tune" / "results.jsonl"


def _conf(ev: Evaluation, extractor: str = PAPER_DETECTOR, run: str = "configured") -> pd.DataFrame:
    m = ev.matches
    return m[(m.extractor == extractor) & (m.run == run)]


def _ci(r: Rate) -> str:
    ci = r.interval
    return f"[{ci[0]:.2f}, {ci[1]:.2f}]" if ci else "–"


def _shorten(text: str, limit: int = 160) -> str:
    """A long metadata value (a whole world file) cut for the table, saying how long it was."""
    return text if len(text) <= limit else f"{text[:limit]}… ({len(text)} characters in all)"


# ---- overview -------------------------------------------------------------------------------
def overview(inp: ReportInput) -> list[Section]:
    ev = inp.evaluation
    r = ev.dataset
    p = r.params
    paras = [
        f"Recording {Path(r.recording).name}: {len(ev.frames)} frames, "
        f"{int(ev.frames.labelled.sum())} with door labels, "
        f"{int(ev.labels.detectable.sum()) if len(ev.labels) else 0} detectable door views.",
        f"Detector: Posada et al. (split line extractor), patterns enabled "
        f"'{r.enabled}' (Posada §2.3 uses a–h); every frame is also run with all patterns a–j "
        f"and with the LSD and Hough extractors. A detection matches a labelled door when the "
        f"largest bearing error over the posts both have is within "
        f"{p.match.bearing_tolerance_deg:g}° (design notes, Metrics). Rates are shown as value "
        f"(k/n) with Wilson score intervals at {p.match.confidence:.0%} confidence.",
    ]
    if r.damage:
        paras.append("Damage found by the reader: " + "; ".join(r.damage))
    stamps = ev.metrics["damage"]["stamps"]
    if any(stamps.values()):
        paras.append(
            "Image stamps in conflict, frames skipped rather than paired with another image's "
            "labels: " + ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in stamps.items())
        )
    for line in r.label_notes:
        paras.append(line)
    unknown = ev.metrics.get("unknown", {})
    told = {k: n for k, n in unknown.items() if k != "door_views" and n}
    if told:
        paras.append(
            f"Left unknown in the labels (of {unknown['door_views']} door views): "
            + ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in told.items())
            + ". Each figure that needs a field counts only the doors where it is known."
        )
    if ev.verdict_caveat:
        paras.append(
            f"Verdicts are marked {ev.verdict_caveat}: fewer than {MIN_VERDICT_FRAMES} labelled "
            "frames, so a claim of the papers holding or not rests on little data."
        )
    topics = pd.DataFrame(
        [{"topic": t, "messages": n} for t, n in sorted(r.topics.items())],
        columns=["topic", "messages"],
    )
    description = pd.DataFrame(
        [{"key": k, "value": _shorten(v)} for k, v in sorted(r.description.items())],
        columns=["key", "value"],
    )
    has = ev.frames
    sensors = pd.DataFrame(
        [
            {"stream": "odometry", "frames with it": int(has.has_odom.sum())},
            {"stream": "range scan", "frames with it": int(has.has_scan.sum())},
            {"stream": "ground truth pose", "frames with it": int(has.has_ground_truth.sum())},
            {"stream": "door labels", "frames with it": int(has.labelled.sum())},
        ]
    )
    return [
        Section(
            "overview",
            "Recording and set-up",
            tuple(paras),
            (
                Table(sensors, "Streams paired with the frames (within the reader's tolerance)"),
                Table(topics, "Topics in the recording"),
                Table(description, "Dataset description (MCAP metadata)"),
            ),
        )
    ]


# ---- frame by frame -------------------------------------------------------------------------
def _marked(ev: Evaluation, verdict: str) -> str:
    """A verdict, marked when it rests on too few labelled frames."""
    return f"[{ev.verdict_caveat}] {verdict}" if ev.verdict_caveat else verdict


def detections_only(ev: Evaluation) -> Section:
    """What can be said without labels: how much each extractor found, per pattern."""
    counts = ev.metrics["detections_only"]
    rows = [
        {"extractor": e, "detections": counts[e]["detections"],
         "frames with a detection": counts[e]["frames_with_detections"],
         **{p: n for p, n in counts[e]["per_pattern"].items() if p in ev.dataset.enabled}}
        for e in detector_names()
    ]  # fmt: skip
    return Section(
        "detections",
        "Detections (no labels)",
        (
            ev.skipped["frame-by-frame"] + ". Without labels nothing can be called a hit, a "
            "false door or a miss: no rates, no per-pattern tables and no verdicts are shown.",
        ),
        (Table(pd.DataFrame(rows), f"Detections in {counts['frames']} frames, per extractor"),),
    )


def frame_by_frame(inp: ReportInput) -> list[Section]:
    ev = inp.evaluation
    if "frame-by-frame" in ev.skipped:
        return (
            [detections_only(ev)]
            if "detections_only" in ev.metrics
            else [
                Section(
                    "frame-by-frame",
                    "Frame by frame (Posada §4)",
                    skipped=ev.skipped["frame-by-frame"],
                )
            ]
        )
    c = ev.dataset.params.match.confidence
    conf, every = _conf(ev), _conf(ev, run="all")
    rates = paper_rates(conf, ev.labelled_frames, c)
    headline = pd.DataFrame([
        {
            "figure": figure,
            "measured": str(rates[key]),
            "interval": _ci(rates[key]),
            "paper (§4)": f"{paper:.0%}",
        }
        for figure, key, paper in (
            ("false positives per detection (1 − precision)", "false_positive_detections",
             PAPER_FALSE_POSITIVES),
            ("false negatives per door (1 − recall)", "false_negative_doors",
             PAPER_FALSE_NEGATIVES),
            ("images with a false door", "images_with_false_door", PAPER_FALSE_POSITIVES),
            ("images with a missed door", "images_with_missed_door", PAPER_FALSE_NEGATIVES),
        )
    ])  # fmt: skip
    pp = per_pattern(every, ev.dataset.enabled, c)
    pp_table = pd.DataFrame(
        {
            "pattern": pp.pattern,
            "enabled": pp.enabled,
            "precision": [str(r) for r in pp.precision],
            "precision interval": [_ci(r) for r in pp.precision],
            "recall": [str(r) for r in pp.recall],
            "recall interval": [_ci(r) for r in pp.recall],
        }
    )
    conf_table = confusion(every)
    fp, fn = causes(conf, "fp"), causes(conf, "fn")
    dist = by_distance(conf, ev.dataset.params.match.distance_bins_m, c)
    dist_table = pd.DataFrame(
        {
            "distance (m)": dist.distance_m,
            "recall": [str(r) for r in dist.recall],
            "interval": [_ci(r) for r in dist.recall],
            "bearing error of hits (°)": dist.error_deg,
        }
    )
    ignored = int((conf.outcome == "ignored").sum())
    p, r = precision(conf, c), recall(conf, c)
    paras = (
        f"Configured detector (patterns '{ev.dataset.enabled}'): precision {p.with_interval()}, "
        f"recall {r.with_interval()}. The paper reports 3 % false positives and 5 % false "
        "negatives 'in single images' on 1000 labelled images (Posada §4) without saying whether "
        "per detection or per image; both readings are given.",
        "Matching: per frame, detections and counted doors are paired by minimum cost "
        "(scipy's linear_sum_assignment; cost = the largest bearing error over the posts both "
        "have, angles wrapped, posts paired order-free). A door is counted when its label has "
        "a pattern (a perfect extractor would see one) and it is within "
        f"{ev.dataset.params.match.max_distance_m:g} m (Posada §3.2: doors are first detected "
        "at about 2–3 m; §4: the robot is guided to the door's vicinity). Unmatched detections "
        "are false positives, unmatched counted doors false negatives. A detection of a door "
        f"that is not counted is neither ({ignored} here); the recall-against-distance curve "
        "includes the doors beyond the range.",
        "Per-pattern precision and recall and the confusion table come from the run with all "
        "patterns a–j enabled; the headline figures from the configured patterns only.",
        _marked(ev, ambiguous_verdict(every, ev.dataset.enabled, c)),
        "False positives by cause: the class of the distractor whose bearing span the false "
        "door falls on (Posada §4 names shelves, pillars, cabinets); 'door-offset' when it falls "
        "on a door's span beyond the tolerance; a broad line (a wall-ceiling edge in the lintel "
        "band, floorboard seams, a rug) only when nothing narrower and no door is there; 'other' "
        "when nothing labelled is there (noise, illumination). False negatives by cause, first "
        "rule that applies: occlusion, distance, contrast, pattern not enabled, else "
        "'detector'.",
    )
    cause_table = pd.DataFrame(
        [{"outcome": "false positive", "cause": k, "count": int(v)} for k, v in fp.items()]
        + [{"outcome": "false negative", "cause": k, "count": int(v)} for k, v in fn.items()],
        columns=["outcome", "cause", "count"],
    )
    figs = [
        Figure(
            figures.pr_per_pattern(pp),
            "Precision and recall per pattern with Wilson intervals",
        ),
        Figure(
            figures.confusion_heatmap(conf_table),
            "Labelled against detected pattern (counts; colour log scale)",
        ),
        Figure(
            figures.rates_vs_distance(
                {
                    e: by_distance(_conf(ev, e), ev.dataset.params.match.distance_bins_m, c)
                    for e in detector_names()
                }
            ),
            "Recall against distance to the door, per line extractor",
        ),
    ]
    examples = example_frames(inp)
    return [
        Section(
            "frame-by-frame",
            "Frame by frame (Posada §4)",
            paras,
            (
                Table(headline, "Paper-style rates, measured against Posada §4"),
                Table(pp_table, "Per pattern (all-pattern run)"),
                Table(
                    conf_table.reset_index(),
                    "Confusion: labelled (rows) against detected (columns) pattern",
                ),
                Table(cause_table, "False positives and false negatives by cause"),
                Table(dist_table, "Recall against distance to the door"),
                Table(
                    pd.DataFrame(
                        [
                            {
                                "tolerance (°)": t["tolerance_deg"],
                                "precision": _fmt_rate(t["precision"]),
                                "recall": _fmt_rate(t["recall"]),
                            }
                            for t in ev.metrics["tolerance_sensitivity"]
                        ]
                    ),
                    "Sensitivity to the matching tolerance (split extractor, configured patterns)",
                ),
            ),
            tuple(figs),
            subsections=(examples,),
        )
    ]


def ambiguous_verdict(every: pd.DataFrame, enabled: str, confidence: float) -> str:
    """Posada §2.3 leaves out i and j as "ambiguous", producing "too many false positives":
    their precision against that of the patterns enabled, from the all-pattern run."""
    left_out = "".join(p for p in PATTERNS if p not in enabled)
    if not left_out:
        return "All patterns a–j are enabled."
    out = precision(every[every.det_pattern.isin(list(left_out))], confidence)
    kept = precision(every[every.det_pattern.isin(list(enabled))], confidence)
    text = (
        f"Posada §2.3 leaves out patterns i and j as ambiguous ('too many false positives'). "
        f"Here the patterns not enabled ({', '.join(left_out)}) have precision {out} against "
        f"{kept} for the enabled ones"
    )
    a, b = out.interval, kept.interval
    if a is None or b is None:
        return text + "."
    if a[1] < b[0]:
        return text + ": leaving them out is borne out (the intervals do not overlap)."
    return text + ": on this data the difference is not clear (the intervals overlap)."


def example_frames(inp: ReportInput) -> Section:
    """The frames with most errors (false positives + misses), worst first."""
    ev = inp.evaluation
    title = "Example frames, worst first"
    if inp.images is None:
        return Section("examples", title, skipped="the images are not available to the report")
    conf = _conf(ev)
    errors = conf[conf.outcome.isin(["fp", "fn"])].groupby("frame").size()
    if errors.empty:
        return Section("examples", title, ("No frame has a false positive or a miss.",))
    worst = errors.sort_index().sort_values(ascending=False, kind="stable").index[:EXAMPLE_FRAMES]
    images = inp.images([int(i) for i in sorted(worst)])
    dets = ev.detections[(ev.detections.extractor == PAPER_DETECTOR)].set_index(["frame", "det"])
    labels = ev.labels.set_index(["frame", "door_id"])
    out = []
    for i in worst:
        if int(i) not in images:
            continue
        rows = conf[conf.frame == i]
        marks: list[tuple[str, list[float]]] = []
        for row in rows.itertuples():
            if row.outcome in ("tp", "fp"):
                d = dets.loc[(i, row.det)]
                marks.append(
                    (
                        row.outcome,
                        [
                            b
                            for b, present in (
                                (d.post_bearing_0, d.post_present_0),
                                (d.post_bearing_1, d.post_present_1),
                            )
                            if present
                        ],
                    )
                )
            elif row.outcome == "fn":
                lab = labels.loc[(i, row.door_id)]
                marks.append(("fn", [lab.post_bearing_0, lab.post_bearing_1]))
        n_fp, n_fn = int((rows.outcome == "fp").sum()), int((rows.outcome == "fn").sum())
        caption = (
            f"frame {int(i)}: {n_fp} false, {n_fn} missed "
            "(green hit, red false, orange dashed missed)"
        )
        out.append(
            Figure(
                figures.example_frame(images[int(i)], ev.dataset.camera, marks, f"frame {int(i)}"),
                caption,
            )
        )
    return Section(
        "examples",
        title,
        ("Door posts drawn as radial lines at their bearings.",),
        figures=tuple(out),
    )


# ---- baselines ------------------------------------------------------------------------------
def hough_verdict(split: Rate, hough: Rate) -> str:
    """Does Posada §2.2's claim hold on these numbers? Decided by the recalls' intervals."""
    claim = (
        "The paper says the Hough transform 'fails to detect many meaningful line structures "
        "required for door detection' (Posada §2.2). "
    )
    if not split.n or not hough.n:
        return claim + "There are no labelled doors to decide it on."
    a, b = split.interval, hough.interval
    assert a is not None and b is not None
    numbers = f"Recall with Hough {hough} against {split} with the split approach"
    if b[1] < a[0]:
        return claim + numbers + ": the claim holds on this data (the intervals do not overlap)."
    if (hough.value or 0.0) < (split.value or 0.0):
        return (
            claim + numbers + ": lower, but the intervals overlap, so this data does not settle it."
        )
    return claim + numbers + ": the claim does not hold on this data."


def baselines(inp: ReportInput) -> list[Section]:
    ev = inp.evaluation
    if "baselines" in ev.skipped:
        return [
            Section(
                "baselines",
                "Line extractors side by side (Posada §2.2)",
                skipped=ev.skipped["baselines"],
            )
        ]
    c = ev.dataset.params.match.confidence
    rows = []
    for e in detector_names():
        m = _conf(ev, e)
        rates = paper_rates(m, ev.labelled_frames, c)
        rows.append(
            {
                "extractor": e,
                "precision": precision(m, c),
                "recall": recall(m, c),
                "images with a false door": rates["images_with_false_door"],
                "images with a missed door": rates["images_with_missed_door"],
            }
        )
    frame = pd.DataFrame(rows)
    shown = frame.assign(**{k: frame[k].map(str) for k in frame.columns if k != "extractor"})
    verdict = _marked(ev, hough_verdict(frame.recall[0], frame.recall[2]))
    return [
        Section(
            "baselines",
            "Line extractors side by side (Posada §2.2)",
            (
                "The same evaluation with the paper's split approach, OpenCV's LSD and the "
                "probabilistic Hough transform as line extractor; everything else unchanged.",
                verdict,
            ),
            (Table(shown, "Configured patterns, per line extractor"),),
            (
                Figure(
                    figures.baselines(frame),
                    "Precision and recall per line extractor, Wilson intervals",
                ),
            ),
        )
    ]


# ---- multi-frame ----------------------------------------------------------------------------
def multiframe(inp: ReportInput) -> list[Section]:
    ev = inp.evaluation
    title = "Multi-frame tracking and EKF localisation (Posada §3.1, §4)"
    if ev.multiframe is None:
        return [Section("multiframe", title, skipped=ev.skipped.get("multiframe", "not evaluated"))]
    mt = ev.metrics["multiframe"]
    p = ev.dataset.params
    summary = pd.DataFrame(
        [
            {
                "figure": "track-level precision (confirmed tracks with a door)",
                "value": _fmt_rate(mt["precision"]),
            },
            {
                "figure": "track-level recall (doors found by a confirmed track)",
                "value": _fmt_rate(mt["recall"]),
            },
            {
                "figure": "false hypotheses rejected before confirmation",
                "value": _fmt_rate(mt["false_hypotheses_rejected"]),
            },
            {
                "figure": "median confirmation latency (frames)",
                "value": _over(mt["latency_frames_median"], mt["recall"]["k"], ".0f"),
            },
            {
                "figure": "median confirmation latency (s)",
                "value": _over(mt["latency_s_median"], mt["recall"]["k"], ".2f"),
            },
            {"figure": "identity switches", "value": mt["identity_switches"]},
            {"figure": "tracks (confirmed)", "value": f"{mt['tracks']} ({mt['confirmed_tracks']})"},
        ]
    )
    paras = (
        f"Detections of the configured detector are tracked over consecutive frames with "
        f"odometry; a hypothesis is confirmed after {p.tracker.confirm_frames} frames and an "
        f"unconfirmed one is rejected after {p.tracker.max_missed} missed frames. A track's "
        "door is the labelled door its matched detections name most often.",
        "Doors counted for recall are those counted (detectable, in range) in at least as many "
        "frames of a run as confirmation needs. Latency runs from a door's first counted frame "
        "to its confirmation.",
    )
    return [
        Section(
            "multiframe",
            title,
            paras,
            (Table(summary, "Track-level figures"),),
            subsections=(ekf_section(ev),),
        )
    ]


def _over(value: float | None, n: int, fmt: str) -> str:
    return "–" if value is None else f"{value:{fmt}} (median over {n} doors found)"


def _fmt_rate(j: dict[str, Any]) -> str:
    return "–" if j["value"] is None else f"{j['value']:.2f} ({j['k']}/{j['n']})"


def ekf_section(ev: Evaluation) -> Section:
    title = "EKF: robot pose in the door frame against the labels (Fig. 5B)"
    if "ekf" in ev.skipped:
        return Section("ekf", title, skipped=ev.skipped["ekf"])
    est = ev.multiframe.estimates if ev.multiframe else pd.DataFrame()
    if est.empty:
        return Section(
            "ekf", title, skipped="no confirmed track of a labelled door got an EKF estimate"
        )
    p = ev.dataset.params
    dist = ekf_by_distance(est, p.match.distance_bins_m)
    counts = est.groupby(["run", "track"]).size()
    run, track = counts.sort_index().sort_values(ascending=False, kind="stable").index[0]
    one = est[(est.run == run) & (est.track == track)].sort_values("frame")
    cols = ["x", "y", "theta"]
    fig = figures.ekf_vs_truth(
        one.t_s.to_numpy(),
        one[cols].to_numpy(),
        one[["z_x", "z_y", "z_theta"]].to_numpy(),
        one[["true_x", "true_y", "true_theta"]].to_numpy(),
        f"track {track} (door {one.door_id.iloc[0]}), run {run}",
    )
    table = dist.drop(columns=["lo", "hi"]).rename(
        columns={
            "n": "estimates",
            "position_m": "mean position error (m)",
            "heading_deg": "mean heading error (°)",
        }
    )
    paras = (
        f"Measurement noise diag{tuple(p.ekf.measurement_noise)} (Posada §3.1); the filter starts "
        "from the first triangulated measurement. Errors are against the labels' robot pose "
        f"in the door frame: mean position error {est.position_error_m.mean():.3f} m, "
        f"mean heading error {est.heading_error_deg.mean():.2f}° over {len(est)} estimates.",
    )
    figs = [
        Figure(fig, "EKF estimate, eq. (7) measurements and truth over time, for the longest track")
    ]
    if dist.n.sum():
        figs.append(
            Figure(
                figures.error_vs_distance(dist.dropna()), "EKF error against distance to the door"
            )
        )
    return Section(
        "ekf", title, paras, (Table(table, "EKF error by distance to the door"),), tuple(figs)
    )


# ---- door state -----------------------------------------------------------------------------
def door_state(inp: ReportInput) -> list[Section]:
    ev = inp.evaluation
    title = "Door state: open or closed (Posada §3.2)"
    if "state" in ev.skipped:
        return [Section("door-state", title, skipped=ev.skipped["state"])]
    st = ev.metrics["state"]
    table = pd.DataFrame(st["confusion"]).T.rename_axis("labelled").reset_index()
    paras = [
        f"Accuracy on matched detections with both posts: {_fmt_rate(st['accuracy'])}"
        + (
            f" ({st['unknown_state']} more whose labelled state is unknown are not counted). "
            if st.get("unknown_state")
            else ". "
        )
        + "Texture between the posts decides; 'ajar' labels count as open (a leaf off the frame "
        "shows the room behind, and the paper's check is binary: traverse or not).",
        "Range-scan failsafe: "
        + ev.skipped.get("scan-failsafe", "used (the recording has scans)")
        + ".",
    ]
    return [
        Section(
            "door-state",
            title,
            tuple(paras),
            (Table(table, "Labelled (rows) against assessed (columns) state"),),
        )
    ]


# ---- other parts' sections ------------------------------------------------------------------
def _guarded(section_id: str, title: str, make: Callable[[], list[Section]]) -> list[Section]:
    """Another part's sections; if it fails, a skipped section that says how, so one part's
    failure costs its own section and not the whole report (the error is in the report)."""
    try:
        return list(make())
    except DoorbenchError as exc:
        return [Section(section_id, title, skipped=str(exc))]
    except Exception as exc:  # shown in the report, not hidden
        return [Section(section_id, title, skipped=f"failed: {type(exc).__name__}: {exc}")]


BAYES_TITLE = "Bayesian door/wall classifier (Lee et al.)"
CHOICES_TITLE = "The papers' threshold choices on measured curves"


def bayes(inp: ReportInput) -> list[Section]:
    """Lee §4.3 on this recording (``doorbench.bayes.experiment``); it needs range scans and
    the wall-area truth (``/doors/areas``). The frames' areas were observed by the
    evaluation's workers beside the detector; here they are folded in frame order."""
    ev = inp.evaluation
    if not ev.frames.has_scan.any():
        return [
            Section(
                "bayes",
                BAYES_TITLE,
                skipped="the recording has no range scans (Lee §3 "
                "measures area depth and width with the range sensor)",
            )
        ]
    if not ev.dataset.wall_areas:
        return [
            Section(
                "bayes",
                BAYES_TITLE,
                skipped="the recording has no wall-area truth "
                "(/doors/areas) to score the classifier against",
            )
        ]
    params = ev.dataset.params.bayes
    observed = (f.bayes for f in ev.dataset.frames if f.bayes is not None)  # read as folded
    lines = "detector" if params.vertical_lines == "detector" else "truth"

    def build() -> list[Section]:
        result = run_observed(observed, ev.dataset.wall_areas, params, lines)
        ev.metrics["bayes"] = result.to_json()  # the figures, as numbers, in metrics.json
        return bayes_sections(result)

    return _guarded("bayes", BAYES_TITLE, build)


def papers_choices(inp: ReportInput) -> list[Section]:
    """The threshold study (:func:`doorbench.tune.threshold_study.study`: the figures of
    ``make tune``'s sweep, or a reduced sweep kept in the report's folder), scored against
    the same labels as the evaluation."""
    ev = inp.evaluation
    if "papers-choices" in ev.skipped:
        return [Section("papers-choices", CHOICES_TITLE, skipped=ev.skipped["papers-choices"])]
    params = inp.evaluation.dataset.params
    store = inp.sweep_store or sibling_sweep_store(inp.out or Path("."))
    found = _guarded(
        "papers-choices",
        CHOICES_TITLE,
        lambda: _choices(inp, study(
            inp.spec, params, store, progress=inp.progress, workers=inp.workers,
            store_dir=inp.out, reduced=inp.reduced_sweep,
        )),
    )  # fmt: skip
    if ev.verdict_caveat:  # the study's verdicts rest on the same few frames
        note = f"Verdicts below: {ev.verdict_caveat}, fewer than {MIN_VERDICT_FRAMES} labelled."
        found = [
            replace(s, paragraphs=(note, *s.paragraphs)) if not s.skipped else s for s in found
        ]
    return found or [Section("papers-choices", CHOICES_TITLE, skipped="no sweep figures")]


def field_metrics(inp: ReportInput) -> list[Section]:
    return field_sections(inp.evaluation)


def dataset(inp: ReportInput) -> list[Section]:
    return dataset_sections(inp.evaluation)  # none for one recording


def _choices(inp: ReportInput, result: PapersChoicesResult) -> list[Section]:
    inp.evaluation.metrics["papers_choices"] = verdicts(result)  # as numbers, in metrics.json
    return choices_sections(result)
def rejections(inp: ReportInput) -> list[Section]:
    """What the checking detectors rejected, by reason (``doorbench.report.rejections``)."""
    return rejections_sections(inp.evaluation.metrics.get("rejections", {}))


def readings(inp: ReportInput) -> list[Section]:
    """The papers' readings measured both ways (``doorbench.evaluate.readings``)."""
    return readings_sections(inp.evaluation.readings)


PROVIDERS: tuple[SectionProvider, ...] = (
    dataset,
    overview,
    frame_by_frame,
    baselines,
    rejections,
    field_metrics,
    multiframe,
    door_state,
    bayes,
    readings,
    papers_choices,
)


# a dataset's report: the threshold study and Lee's classifier take one recording each
DATASET_PROVIDERS = tuple(p for p in PROVIDERS if p not in (bayes, papers_choices))


def build_sections(
    inp: ReportInput, providers: Sequence[SectionProvider] = PROVIDERS
) -> list[Section]:
    return [s for provider in providers for s in provider(inp)]


def figure_index(sections: Sequence[Section]) -> list[dict[str, str]]:
    """(section, caption) of every figure, for metrics.json."""
    out = []
    for s in sections:
        out += [{"section": s.id, "caption": f.caption} for f in s.figures]
        out += figure_index(s.subsections)
    return out
