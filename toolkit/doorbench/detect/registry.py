"""The line extractors and detectors doorbench knows, declared once: the evaluation, its
tables, the benchmark and the command line list them from here.

A **line extractor** turns a frame's edge stage (Posada §2.1) into contours for the line
stage (§2.2): the paper's split segmentation of the linked edges, or a baseline's segments.
A **detector** turns a grey frame into door detections; every line extractor makes one
(Posada's detector with that line stage), and a detector that is not Posada's registers
itself with :func:`register_detector`. A new extractor or detector is one call in one file:

    register_extractor(LineExtractor("mine", "my segments", my_contours))
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Any

import numpy as np

from doorbench.camera import Camera
from doorbench.detect.edges import EdgeStage
from doorbench.detect.extractors import hough_segments, lsd_segments, segments_as_contours
from doorbench.detect.linking import Contours, link_stage
from doorbench.errors import DoorbenchError
from doorbench.records import Detection, Frame

if TYPE_CHECKING:
    from doorbench.detect.lines import LineStage
    from doorbench.detect.pipeline import DetectorParams

PAPER_DETECTOR = "split"  # Posada §2.2: the paper's detector, the one tracked and state-checked


@dataclass(frozen=True)
class LineExtractor:
    """``contours(edges, camera, detector_params)``: the frame's contours for the line stage."""

    name: str
    title: str
    contours: Callable[[EdgeStage, Camera, Any], Contours]


@dataclass(frozen=True)
class Rejection:
    """A candidate a detector's check turned down, and the one reason why (one of the
    detector's ``reasons``): the evaluation counts them by reason, and how many stood at a
    door the detector then missed."""

    detection: Detection
    reason: str


@dataclass(frozen=True)
class DetectorOutput:
    """A detector's doors on one frame, and its line stage when it has one (Lee's classifier
    and the report's stage panels read the vertical lines), and the candidates it rejected
    when it checks them."""

    detections: tuple[Detection, ...]
    lines: LineStage | None = None
    rejected: tuple[Rejection, ...] = ()


# detect(frame, camera, params, shared): ``frame`` with its image made grey; ``shared`` holds
# what detectors of one frame may share (the edge stage under "edges", computed once for all
# of Posada's variants)
DetectFn = Callable[[Frame, Camera, "DetectorParams", dict[str, Any]], DetectorOutput]


@dataclass(frozen=True)
class Detector:
    name: str
    title: str
    detect: DetectFn
    reasons: tuple[str, ...] = ()  # why it may reject a candidate (counted, zeros too)
    # patterns it is scored on beside the configuration's (patterns.patterns_enabled)
    also_scored: str = ""


LINE_EXTRACTORS: dict[str, LineExtractor] = {}
DETECTORS: dict[str, Detector] = {}  # detectors that are not a line extractor's Posada


def register_extractor(extractor: LineExtractor) -> LineExtractor:
    if extractor.name in LINE_EXTRACTORS or extractor.name in DETECTORS:
        raise DoorbenchError(f"line extractor {extractor.name!r} is already registered")
    LINE_EXTRACTORS[extractor.name] = extractor
    return extractor


def register_detector(detector: Detector) -> Detector:
    if detector.name in LINE_EXTRACTORS or detector.name in DETECTORS:
        raise DoorbenchError(f"detector {detector.name!r} is already registered")
    DETECTORS[detector.name] = detector
    return detector


def line_extractor(name: str) -> LineExtractor:
    if name not in LINE_EXTRACTORS:
        known = ", ".join(LINE_EXTRACTORS)
        raise DoorbenchError(f"unknown line extractor {name!r}; known: {known}")
    return LINE_EXTRACTORS[name]


def scored_patterns(name: str, enabled: str) -> str:
    """The patterns detector ``name``'s detections are scored on: the configuration's
    ``enabled`` and those it declares (``also_scored``)."""
    detector = DETECTORS.get(name)
    extra = detector.also_scored if detector is not None else ""
    return enabled + "".join(p for p in extra if p not in enabled)


def detector_names() -> tuple[str, ...]:
    """Every detector the evaluation runs: Posada's with each line extractor, then the rest
    (installed plug-ins included, see :func:`load_plugins`)."""
    load_plugins()
    return (*LINE_EXTRACTORS, *DETECTORS)


PLUGIN_GROUP = "doorbench.detectors"
_plugins_loaded = False


def load_plugins() -> None:
    """Register the detectors of installed packages: each entry point of the group
    ``doorbench.detectors`` names a :class:`Detector` or :class:`LineExtractor` (or a
    function returning one), loaded once per process."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    for ep in entry_points(group=PLUGIN_GROUP):
        try:
            obj = ep.load()
            made = obj() if callable(obj) and not isinstance(obj, Detector | LineExtractor) else obj
        except Exception as exc:  # a broken plug-in is named, not a traceback
            raise DoorbenchError(f"plug-in {ep.name} ({ep.value}) does not load: {exc}") from exc
        if isinstance(made, LineExtractor):
            register_extractor(made)
        elif isinstance(made, Detector):
            register_detector(made)
        else:
            raise DoorbenchError(
                f"plug-in {ep.name} ({ep.value}) gives {type(made).__name__}, expected a "
                "doorbench.detect.Detector or LineExtractor"
            )


def _inside(segments: np.ndarray, camera: Camera, margin: float) -> np.ndarray:
    """Segments with both ends in the usable ring (baselines also see the mirror's rim)."""
    r = camera.radius_of(segments.reshape(-1, 2, 2))
    keep = (r >= camera.blind_radius + margin) & (r <= camera.radius - margin)
    return segments[keep.all(axis=1)]


def _split(edges: EdgeStage, camera: Camera, params: Any) -> Contours:
    return link_stage(edges)


def _lsd(edges: EdgeStage, camera: Camera, params: Any) -> Contours:
    seg = lsd_segments(edges.equalised, params.baselines)
    return segments_as_contours(_inside(seg, camera, params.edges.mask_margin))


def _hough(edges: EdgeStage, camera: Camera, params: Any) -> Contours:
    seg = hough_segments(edges.cleaned, params.baselines)
    return segments_as_contours(_inside(seg, camera, params.edges.mask_margin))


register_extractor(LineExtractor("split", "split (Posada §2.2)", _split))
register_extractor(LineExtractor("lsd", "LSD", _lsd))
register_extractor(LineExtractor("hough", "probabilistic Hough", _hough))
