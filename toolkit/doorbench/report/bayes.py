"""The Bayes classifier's part of the report (Lee §4.3 before/after, threshold, fit), drawn
from a :class:`~doorbench.bayes.experiment.BayesResult`."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from sklearn.metrics import log_loss

from doorbench.bayes.experiment import BayesResult
from doorbench.bayes.features import depth_sign
from doorbench.bayes.fit import P_CLIP, compare_with_paper
from doorbench.bayes.network import FEATURE_NAMES, combine, decide, entropy
from doorbench.bayes.params import BayesParams
from doorbench.rates import Rate
from doorbench.report import bayes_figures as figures
from doorbench.report.section import Figure, Section, Table

SHOWN_P = 0.05  # walls below this p(door) in both passes are left out of the bars, as Lee did


def _readings(params: BayesParams) -> tuple[str, ...]:
    return (
        "Eq. (1) ends with p(X|DW) written five times; it is read as the product over the five "
        "features of p(X | feature), normalised over door and wall (naive Bayes with a uniform "
        f"prior; door_prior = {params.door_prior:g}, combination = {params.combination}). The "
        "alternative reading, the mean of the five p(X | feature), is combination = mean.",
        f"Eq. (2) gives no logarithm base; base {params.entropy_base:g} is used "
        f"({'bits, H in [0, 1]' if params.entropy_base == 2 else 'H in [0, log 2]'}). The paper "
        "gives no entropy threshold: areas with H <= "
        f"{params.entropy_threshold:g} are decided door or wall, the rest are 'possible door'.",
        "Tables 2-6 as printed (tables.yaml). Table 4 (D) has lost its title in the text, and "
        "Table 5 (DK, the door knob) is printed under the title 'The difference of depth'. D "
        "'-' means deeper than the wall line (Lee: the door lies deeper; p(door | -) = 0.91).",
    )


def readings_table(areas: pd.DataFrame, params: BayesParams) -> pd.DataFrame:
    """Eq. (1) read as the product (naive Bayes) and as the mean of the five p(door | f),
    scored on the labelled areas from their stored per-feature p(door | f)."""
    t = areas[areas["truth"].isin(["door", "wall"])]
    if t.empty:
        return pd.DataFrame()
    q = t[[f"p_{name}" for name in FEATURE_NAMES]].to_numpy(float)
    door = (t["truth"] == "door").to_numpy()
    rows = []
    for reading in ("product", "mean"):
        rp = dataclasses.replace(params, combination=reading)
        p = np.array([combine(row, rp) for row in q])
        h = entropy(p, params.entropy_base)
        d = decide(p, h, params.entropy_threshold)
        sure = d != "possible door"
        correct = int(((d == "door") == door)[sure].sum())
        rows.append(
            {
                "eq. (1) read as": reading + (" (used)" if reading == params.combination else ""),
                "accuracy (p >= 0.5)": str(Rate(int(((p >= 0.5) == door).sum()), len(p))),
                f"accuracy at H <= {params.entropy_threshold:g}": str(
                    Rate(correct, int(sure.sum()))
                ),
                "coverage": str(Rate(int(sure.sum()), len(p))),
                "log loss": log_loss(door, np.clip(p, P_CLIP, 1 - P_CLIP), labels=[False, True]),
            }
        )
    return pd.DataFrame(rows)


def _feature_agreement(areas: pd.DataFrame, params: BayesParams) -> pd.DataFrame:
    t = areas[areas["truth"] != ""]
    if t.empty:
        return pd.DataFrame()
    err = (t["width_mm"] - t["truth_width_mm"]).abs()
    truth_d = t["truth_depth_m"].map(lambda d: depth_sign(d, params.depth_tolerance_m))
    doors = t[t["truth"] == "door"]
    rows = [
        ("DW width within 30 mm of truth", Rate(int((err <= 30).sum()), len(t))),
        (
            "DF equals the truth's frame count (doors)",
            Rate(int((doors["DF"] == doors["truth_frames"]).sum()), len(doors)),
        ),
        ("D equals the sign of the truth's depth", Rate(int((t["D"] == truth_d).sum()), len(t))),
        (
            "DK found on doors with a knob",
            Rate(int((doors["DK"] & doors["truth_knob"]).sum()), int(doors["truth_knob"].sum())),
        ),
        (
            "DK false on areas without a knob",
            Rate(int((~t["DK"] & ~t["truth_knob"]).sum()), int((~t["truth_knob"]).sum())),
        ),
    ]
    out = pd.DataFrame(
        {"feature check": [r[0] for r in rows], "agreement": [r[1].with_interval() for r in rows]}
    )
    out.loc[len(out)] = ["median |width error| (mm)", f"{err.median():.1f}"]
    return out


def shown_summary(summary: pd.DataFrame) -> pd.DataFrame:
    """The entropy summary as a reader reads it: counts as k/n, plain column names."""
    if summary.empty:
        return summary
    out = pd.DataFrame({"group": summary["group"], "areas": summary["areas"]})
    out["entropy pass 1 (mean, bits)"] = summary["entropy_pass1_mean_bits"]
    out["entropy pass 2 (mean, bits)"] = summary["entropy_pass2_mean_bits"]
    out["entropy fell"] = [f"{k}/{n}" for k, n in zip(summary.entropy_fell, summary.areas,
                                                     strict=True)]  # fmt: skip
    out["p(door) pass 1 (mean)"] = summary["p_door_pass1_mean"]
    out["p(door) pass 2 (mean)"] = summary["p_door_pass2_mean"]
    out["decision changed"] = [f"{k}/{n}" for k, n in zip(summary.decision_changed,
                                                         summary.areas, strict=True)]  # fmt: skip
    return out


def _rounded(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.round(3)


def sections(result: BayesResult) -> list[Section]:
    """The Bayes classifier's part of the report (Lee §4.3 before/after, threshold, fit)."""
    p = result.params
    title = "Bayesian door/wall classifier (Lee et al.)"
    if result.areas.empty:
        skipped = ", ".join(f"{k}: {v}" for k, v in result.frames_skipped.items()) or "none"
        return [
            Section(
                "bayes",
                title,
                skipped=f"no wall areas found "
                f"({result.frames_used} frames used; skipped {skipped})",
            )
        ]
    acc, cov = result.accuracy_coverage()
    n_passes = result.areas.groupby(["sequence", "pass"]).ngroups
    lines_from = (
        "the omni detector's vertical lines (Posada §2.2)"
        if result.vertical_lines == "detector"
        else "the truth areas' ends (classifier alone, no line detector)"
    )
    skipped = ", ".join(f"{v} {k}" for k, v in result.frames_skipped.items())
    intro = (
        f"Areas between vertical lines from {lines_from}, located with the range scan; "
        f"{result.frames_used} frames used{f' ({skipped} skipped)' if skipped else ''}; "
        f"{len(result.areas)} areas over {n_passes} passes, "
        f"{int((result.areas['truth'] != '').sum())} paired with a truth area. At entropy "
        f"threshold {p.entropy_threshold:g}: accuracy of the sure decisions "
        f"{acc.with_interval()}, coverage {cov.with_interval()}.",
    )
    subs = []
    c = result.comparison
    if c.empty:
        subs.append(
            Section(
                "bayes-passes",
                "Before and after doors open (Lee §4.3)",
                skipped="no sequence with two passes in this recording",
            )
        )
    else:
        shown = c[
            (c["truth"] == "door")
            | (c["p_door_1"].fillna(0) > SHOWN_P)
            | (c["p_door_2"].fillna(0) > SHOWN_P)
        ]
        hidden = len(c) - len(shown)
        cols = [
            "sequence",
            "area",
            "group",
            "width_mm_1",
            "p_door_1",
            "entropy_1",
            "decision_1",
            "OC_2",
            "p_door_2",
            "entropy_2",
            "decision_2",
            "changed",
        ]
        subs.append(
            Section(
                "bayes-passes",
                "Before and after doors open (Lee §4.3, Figs. 8 and 9)",
                paragraphs=(
                    f"p(door) (solid) and entropy (hatched) per area, first pass over "
                    f"second; {hidden} areas with p(door) <= {SHOWN_P} in both passes are "
                    "left out, as Lee left out the wall areas. OC compares an area's depth "
                    "with its record on the previous pass (first pass: no change). Lee also "
                    "reports that an area with the same features as an opened one rose; "
                    "eq. (1) gives an area's p(door) from its own features only and the "
                    "paper names no mechanism, so that is not reproduced.",
                ),
                figures=(
                    Figure(
                        figures.passes_bars(shown),
                        "p(door) and entropy per area, first and second pass",
                    ),
                ),
                tables=(
                    Table(_rounded(shown[cols]), "Areas shown, first and second pass"),
                    Table(_rounded(c[c["changed"]][cols]), "Areas whose decision changed"),
                ),
            )
        )
        subs.append(
            Section(
                "bayes-entropy",
                "Entropy of doors that opened, stayed closed, and walls",
                tables=(
                    Table(
                        _rounded(shown_summary(result.entropy_summary())),
                        "Per truth group: entropy and p(door), first and second pass",
                    ),
                ),
            )
        )
    curve = result.threshold_curve()
    at = result.threshold_curve(np.round(np.arange(0.1, 1.0, 0.1), 2))
    subs.append(
        Section(
            "bayes-threshold",
            "Decision against the entropy threshold",
            paragraphs=(
                "The paper gives no threshold. Accuracy counts the sure decisions (door or "
                "wall) that match the truth; coverage is the share of areas decided.",
            ),
            figures=(
                Figure(
                    figures.threshold_curve(curve, p.entropy_threshold),
                    "Accuracy and coverage against the entropy threshold",
                ),
            ),
            tables=(Table(_rounded(at), "Accuracy and coverage at a few thresholds"),),
        )
    )
    readings = readings_table(result.areas, p)
    if not readings.empty:
        subs.append(
            Section(
                "bayes-readings",
                "Eq. (1): the product reading against the mean reading",
                paragraphs=(
                    "The same areas and per-feature p(door | f), combined both ways. The mean "
                    "of five probabilities rarely leaves the middle, so its entropy stays high.",
                ),
                tables=(Table(_rounded(readings), "Both readings on the labelled areas"),),
            )
        )
    agreement = _feature_agreement(result.areas, p)
    if not agreement.empty:
        subs.append(
            Section(
                "bayes-features",
                "Features against the truth areas",
                tables=(Table(agreement, "Measured features against WallAreas"),),
            )
        )
    fit = compare_with_paper(result.areas, p.tables)
    if fit is None:
        subs.append(
            Section(
                "bayes-fit",
                "Fitted tables against the paper's",
                skipped="fewer than two labelled doors and two walls",
            )
        )
    else:
        subs.append(
            Section(
                "bayes-fit",
                "Fitted tables against the paper's (scikit-learn)",
                paragraphs=(fit.note,),
                tables=(
                    Table(_rounded(fit.metrics), "Scores on the labelled areas"),
                    Table(_rounded(fit.tables), "p(door | value): Tables 3-6 and fitted"),
                    Table(_rounded(fit.width), "Width: Table 2 against fitted Gaussians"),
                ),
                figures=(Figure(figures.calibration(fit.calibration), "Calibration"),),
            )
        )
    return [Section("bayes", title, paragraphs=intro + _readings(p), subsections=tuple(subs))]


# ---- for the tuner: figures of one configuration on in-memory frames -------------------------
