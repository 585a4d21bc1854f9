"""Parameters of Lee et al.'s Bayesian door/wall classifier: the tables and everything else.

:class:`Tables` holds the conditional tables of Lee §4.2 (Tables 2-6); their values live in the
packaged ``tables.yaml`` (data, replaceable by a user file of the same keys). :class:`BayesParams`
holds the rest, each default with the section it comes from, or "not in the paper" with the
reason for the value chosen.
"""

from __future__ import annotations

import importlib.resources
from dataclasses import dataclass, field
from typing import Literal

import yaml

from doorbench.params import (
    Degrees90,
    Fraction,
    LogBase,
    NonNegative,
    OpenFraction,
    Positive,
    PositiveInt,
)


def _check_probability(name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} = {value} is not a probability in [0, 1]")


def _packaged_tables() -> dict[str, float]:
    """Lee's Tables 2-6 as printed, from the packaged ``tables.yaml`` (package data)."""
    text = importlib.resources.files("doorbench.bayes").joinpath("tables.yaml").read_text()
    return {str(k): float(v) for k, v in yaml.safe_load(text).items()}


_PAPER = _packaged_tables()


@dataclass(frozen=True)
class Tables:
    """p(X_door | feature value) of Lee Tables 2-6; p(X_wall | .) = 1 - p(X_door | .).

    Defaults are ``tables.yaml``; a user file (or ``bayes.tables`` in a parameter file) may
    give only the values it changes.
    """

    width_mean_mm: Positive = _PAPER["width_mean_mm"]  # Table 2 (DW)
    width_sd_mm: Positive = _PAPER["width_sd_mm"]  # Table 2
    width_divisor: Positive = _PAPER["width_divisor"]  # Table 2: the Gaussian's peak is 1/divisor
    frames_2: Fraction = _PAPER["frames_2"]  # Table 3 (DF)
    frames_1: Fraction = _PAPER["frames_1"]
    frames_0: Fraction = _PAPER["frames_0"]
    depth_minus: Fraction = _PAPER["depth_minus"]  # Table 4 (D; its title is printed as Table 5's)
    depth_zero: Fraction = _PAPER["depth_zero"]
    depth_plus: Fraction = _PAPER["depth_plus"]
    knob_exist: Fraction = _PAPER["knob_exist"]  # Table 5 (DK; printed as "difference of depth")
    knob_not_exist: Fraction = _PAPER["knob_not_exist"]
    oc_change: Fraction = _PAPER["oc_change"]  # Table 6 (OC)
    oc_no_change: Fraction = _PAPER["oc_no_change"]

    def __post_init__(self) -> None:
        if self.width_sd_mm <= 0:
            raise ValueError(f"width_sd_mm = {self.width_sd_mm} must be positive")
        if self.width_divisor < 1:
            raise ValueError(f"width_divisor = {self.width_divisor} must be >= 1 (peak <= 1)")
        for name in (
            "frames_2",
            "frames_1",
            "frames_0",
            "depth_minus",
            "depth_zero",
            "depth_plus",
            "knob_exist",
            "knob_not_exist",
            "oc_change",
            "oc_no_change",
        ):
            _check_probability(name, getattr(self, name))


@dataclass(frozen=True)
class BayesParams:
    """Everything the classifier needs besides the tables (Lee §2-§4)."""

    tables: Tables = field(default_factory=Tables)  # Lee Tables 2-6
    # --- eq. (1) and (2) ---------------------------------------------------------------
    # "product": p(X | all) ∝ prior^(1-5) * prod_f p(X | f) (naive Bayes over the five
    # features; the paper's last line of eq. 1 writes p(X|DW) five times). "mean": the
    # alternative reading, an average of the five p(X | f) (linear opinion pool).
    combination: Literal["product", "mean"] = "product"
    # not in the paper: eq. (1)'s product is exact for a uniform prior
    door_prior: OpenFraction = 0.5
    entropy_base: LogBase = 2.0  # eq. (2) gives no base; 2 puts H in [0, 1] bits
    entropy_threshold: NonNegative = 0.5  # §3 "if the entropy is small": no value given; bits
    # --- features (§2) -----------------------------------------------------------------
    # DF: an area is a door frame when narrower than frame_width_m + frame_width_margin_m.
    frame_width_m: Positive = 0.05  # Lee §2 "the doorframe is less than about 50mm"
    # Lee's "about": not in the paper, ours (the detector measures a 50 mm frame at 45-90
    # mm); 0 reads "less than 50 mm" literally, which changes no sure decision on the
    # default dataset (README, "Paper readings chosen")
    frame_width_margin_m: NonNegative = 0.04
    depth_tolerance_m: NonNegative = 0.03  # D: |depth| within this is "0"; not in the paper
    # OC "abruptly changed": no value in the paper; ours (an opened narrow leaf swung into
    # the doorway still hides most of the room: 0.18 m measured); 0.25 m measures the same
    # on the default dataset (README, "Paper readings chosen")
    oc_depth_change_m: NonNegative = 0.15
    # handle height; not in the paper (~1 m)
    knob_height_m: tuple[NonNegative, NonNegative] = (0.9, 1.1)
    knob_diameter_m: Positive = 0.06  # expected knob/rosette size; not in the paper
    knob_min_z: NonNegative = 7.0  # knob response over the region's MAD; set on the simulator
    knob_min_contrast: NonNegative = 15.0  # grey levels (scale-normalised); set on the simulator
    knob_vote_fraction: Fraction = 0.3  # DK "exist" if a knob is seen in this share of views
    # --- areas (§2 "we divided the wall into individual areas by vertical lines") ---------
    vertical_lines: Literal["detector", "truth"] = "detector"  # truth: the truth areas' ends
    # a double line (Posada §2.2) gives both its lines: the frame between them is Lee's
    # narrow door-frame area; "one": one bearing per double (the detector's vertical_bearings)
    double_lines: Literal["both", "one"] = "both"
    min_line_span_deg: NonNegative = 15.0  # shorter verticals (levers, texture) cut no area; ours
    # Where the robot is when areas are put on the map. Lee §4 localised with GVG-SLAM, not
    # perfect poses: "odometry" (the default, the paper's kind: an estimate) or
    # "ground_truth" (perfect poses, which flatter association across frames and passes).
    pose_source: Literal["odometry", "ground_truth"] = "odometry"
    sector_half_width_deg: Degrees90 = 60.0  # side walls: bearings within this of ±90°
    max_range_m: Positive = 4.0  # scan points used for the wall line and areas
    merge_bearing_deg: NonNegative = 0.3  # vertical lines closer than this are one line
    min_area_width_m: NonNegative = 0.01  # lines closer along the wall bound no area (recess sides)
    edge_inset_deg: NonNegative = 0.5  # an area's interior starts this far inside its lines
    association_distance_m: NonNegative = 0.12  # both ends this close: the same area again
    min_observations: PositiveInt = 2  # areas seen fewer times in a pass are dropped as noise
    # pairing an area with its record on an earlier pass, or with its truth (WallArea):
    min_overlap_iou: Fraction = 0.5  # overlap along the wall (intersection over union)
    max_lateral_m: NonNegative = 0.6  # the middles this close across (furniture stands out)

    def __post_init__(self) -> None:
        _check_probability("door_prior", self.door_prior)
        if not 0.0 < self.door_prior < 1.0:
            raise ValueError("door_prior must be strictly between 0 and 1")
        if self.entropy_base <= 1.0:
            raise ValueError(f"entropy_base = {self.entropy_base} must be > 1")
        lo, hi = self.knob_height_m
        if not 0.0 <= lo < hi:
            raise ValueError(
                f"knob_height_m = {self.knob_height_m} must be (low, high), low < high"
            )
        _check_probability("knob_vote_fraction", self.knob_vote_fraction)
        _check_probability("min_overlap_iou", self.min_overlap_iou)
        if self.min_observations < 1:
            raise ValueError("min_observations must be >= 1")
