"""The single-frame door detector of Posada §2, stage by stage.

``upstream`` (image processing and edge linking, or a baseline's segments) depends only on
``DetectorParams.edges``, ``extractor`` and ``baselines``, so tuning can cache it and vary
the ``downstream`` parameters (lines, patterns) alone. Its contours are a
:class:`~doorbench.detect.linking.Contours` (iterable of (n, 2) arrays of (u, v); the
baselines give two-point contours, which the split leaves as they are).

Detections order their posts counter-clockwise: post 0 is the clockwise one (as the
simulator's labels do); a missing post's bearing is that of the lintel's end.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from doorbench.camera import Camera
from doorbench.detect.edges import EdgeParams, EdgeStage, edge_stage
from doorbench.detect.extractors import ExtractorParams
from doorbench.detect.lines import LineParams, LineStage, line_stage
from doorbench.detect.linking import Contours
from doorbench.detect.patterns import DoorMatch, PatternParams, recognise_matches
from doorbench.detect.registry import LINE_EXTRACTORS, line_extractor
from doorbench.detect.rig import DoorGeometry, for_camera
from doorbench.errors import DoorbenchError
from doorbench.params import digest
from doorbench.records import Detection


@dataclass(frozen=True)
class DetectorParams:
    """All parameters of the detector; ``extractor`` picks the line extraction (§2.2 split,
    or the LSD / probabilistic Hough baselines)."""

    edges: EdgeParams = field(default_factory=EdgeParams)
    lines: LineParams = field(default_factory=LineParams)
    patterns: PatternParams = field(default_factory=PatternParams)
    extractor: str = "split"  # Posada §2.2: split; any registered line extractor
    baselines: ExtractorParams = field(default_factory=ExtractorParams)
    # paper: the thresholds as given (Posada's 388 px rig); rig: derived from the camera and
    # ``rig`` (doorbench.detect.rig), once per recording
    geometry: Literal["paper", "rig"] = "paper"
    rig: DoorGeometry = field(default_factory=DoorGeometry)

    def __post_init__(self) -> None:
        if self.extractor not in LINE_EXTRACTORS:
            raise DoorbenchError(
                f"parameter detector.extractor: {self.extractor!r} is not a registered line "
                f"extractor (known: {', '.join(LINE_EXTRACTORS)})"
            )


@dataclass(frozen=True)
class Stages:
    """Everything the detector computed on one frame (the panels of Posada's Fig. 2)."""

    edges: EdgeStage
    contours: Contours
    lines: LineStage
    matches: list[DoorMatch]

    @property
    def detections(self) -> list[Detection]:
        return [m.detection for m in self.matches]


def upstream(
    image: np.ndarray,
    camera: Camera,
    params: DetectorParams,
    edges: EdgeStage | None = None,
) -> tuple[EdgeStage, Contours]:
    """Image processing (§2.1) and linked contours, or a baseline's segments as contours.

    ``edges``: the frame's edge stage already computed with ``params.edges``; it does not
    depend on the extractor, so the three extractors can share it."""
    if edges is None:
        edges = edge_stage(image, camera, params.edges)
    return edges, line_extractor(params.extractor).contours(edges, camera, params)


def downstream_matches(
    contours: Contours, camera: Camera, params: DetectorParams
) -> tuple[LineStage, list[DoorMatch]]:
    lines = line_stage(contours, camera, params.lines)
    return lines, recognise_matches(lines, camera, params.patterns)


def downstream(
    contours: Contours, camera: Camera, params: DetectorParams
) -> tuple[LineStage, list[Detection]]:
    """Line processing (§2.2) and door-frame recognition (§2.3)."""
    lines, matches = downstream_matches(contours, camera, params)
    return lines, [m.detection for m in matches]


def run_stages(image: np.ndarray, camera: Camera, params: DetectorParams) -> Stages:
    params = for_camera(params, camera)  # a no-op for concrete (geometry: paper) parameters
    edges, contours = upstream(image, camera, params)
    lines, matches = downstream_matches(contours, camera, params)
    return Stages(edges, contours, lines, matches)


def detect(
    image: np.ndarray, camera: Camera, params: DetectorParams | None = None
) -> list[Detection]:
    """Doors in one omni frame (grey or BGR uint8, the camera's size)."""
    return run_stages(image, camera, params or DetectorParams()).detections


def vertical_bearings(
    image: np.ndarray,
    camera: Camera,
    params: DetectorParams | None = None,
    *,
    double_lines: Literal["one", "both"] = "one",
    min_span_deg: float = 0.0,
) -> np.ndarray:
    """Sorted bearings (rad) of the frame's vertical lines after merging (Posada §2.2), for
    the wall areas of Lee et al.

    ``double_lines="one"`` counts a double line once (its centre line); ``"both"`` gives
    both its edges (the merged verticals before pairing): a door frame's two edges bound
    the narrow area Lee's door-frame feature counts. Verticals whose two ends are less than
    ``min_span_deg`` of elevation apart (a lever, a picture's edge, texture) are left out.
    """
    p = params or DetectorParams()
    _, contours = upstream(image, camera, p)
    stage = line_stage(contours, camera, p.lines)
    return line_bearings(stage, camera, double_lines=double_lines, min_span_deg=min_span_deg)


def line_bearings(
    stage: LineStage,
    camera: Camera,
    *,
    double_lines: Literal["one", "both"] = "one",
    min_span_deg: float = 0.0,
) -> np.ndarray:
    """:func:`vertical_bearings` from a line stage already computed."""
    if double_lines not in ("one", "both"):
        raise DoorbenchError(f"double_lines: expected 'one' or 'both', got {double_lines!r}")
    lines = stage.merged if double_lines == "both" else stage.doubles
    ends = np.array([[ln.p0, ln.p1] for ln in lines if ln.kind == "vertical"], float)
    if not len(ends):
        return np.zeros(0)
    if min_span_deg > 0:
        span = np.abs(np.diff(camera.elevation(ends), axis=1))[:, 0]
        ends = ends[span >= np.radians(min_span_deg)]
    return np.sort(camera.bearing(ends.mean(axis=1))) if len(ends) else np.zeros(0)


@dataclass(frozen=True)
class StageKeys:
    """Digests of the detector parameters each stage depends on (computed once per
    configuration): ``upstream`` (edges, extractor, baselines, Posada §2.1), ``lines`` (plus
    the line stage, §2.2), ``detector`` (everything, with recognition, §2.3)."""

    upstream: str
    lines: str
    detector: str

    @classmethod
    def of(cls, det: DetectorParams) -> StageKeys:
        up = digest((det.edges, det.extractor, det.baselines))
        return cls(up, up + digest(det.lines), digest(det))
