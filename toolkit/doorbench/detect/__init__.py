"""Posada §2: the single-frame door detector (edges, linking, lines, patterns) and the
registry of line extractors and detectors the evaluation runs."""

from doorbench.detect import geometry  # registers posada+geometry
from doorbench.detect.pipeline import DetectorParams, Stages, detect, run_stages
from doorbench.detect.registry import (
    DETECTORS,
    LINE_EXTRACTORS,
    Detector,
    DetectorOutput,
    LineExtractor,
    detector_names,
    register_detector,
    register_extractor,
)

__all__ = [
    "geometry",
    "DETECTORS",
    "LINE_EXTRACTORS",
    "Detector",
    "DetectorOutput",
    "DetectorParams",
    "LineExtractor",
    "Stages",
    "detect",
    "detector_names",
    "register_detector",
    "register_extractor",
    "run_stages",
]
