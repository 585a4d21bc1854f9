"""The panels of Posada's Fig. 2 for one frame: every stage of the detector, drawn.

Returns PNG bytes (the caller decides where they go), so the report and the ``detect``
command share it.
"""

from __future__ import annotations

import io

import cv2
import numpy as np
from matplotlib.figure import Figure

from doorbench.detect.lines import Line
from doorbench.detect.pipeline import Stages
from doorbench.records import Segment

VERTICAL = (40, 40, 230)  # BGR
HORIZONTAL = (230, 120, 30)
OTHER = (150, 150, 150)
DOOR = (40, 200, 40)


def _bgr(grey: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR)


def _pt(p: tuple[float, float]) -> tuple[int, int]:
    return round(p[0]), round(p[1])


def _segments(canvas: np.ndarray, seg: np.ndarray, colour: tuple[int, int, int]) -> None:
    for u0, v0, u1, v1 in seg:
        cv2.line(canvas, _pt((u0, v0)), _pt((u1, v1)), colour, 1, cv2.LINE_AA)


def _lines(canvas: np.ndarray, lines: list[Line]) -> None:
    for ln in lines:
        colour = VERTICAL if ln.kind == "vertical" else HORIZONTAL
        cv2.line(canvas, _pt(ln.p0), _pt(ln.p1), colour, 3 if ln.double else 1, cv2.LINE_AA)


def _segment(canvas: np.ndarray, s: Segment, colour: tuple[int, int, int], width: int) -> None:
    cv2.line(canvas, _pt((s.u0, s.v0)), _pt((s.u1, s.v1)), colour, width, cv2.LINE_AA)


def panels(stages: Stages) -> list[tuple[str, np.ndarray]]:
    """(title, BGR image) of each panel a-i."""
    e, ln = stages.edges, stages.lines
    h, w = e.grey.shape
    black = np.zeros((h, w, 3), np.uint8)
    contours = black.copy()
    rng = np.random.default_rng(0)
    for chain in stages.contours:
        colour = tuple(int(c) for c in rng.integers(60, 256, 3))
        contours[chain[:, 1].astype(int), chain[:, 0].astype(int)] = colour
    segments = black.copy()
    _segments(segments, ln.segments, (230, 230, 230))
    classified = black.copy()
    _segments(classified, np.delete(ln.segments, np.r_[ln.vertical, ln.horizontal], axis=0), OTHER)
    _segments(classified, ln.segments[ln.vertical], VERTICAL)
    _segments(classified, ln.segments[ln.horizontal], HORIZONTAL)
    selected = black.copy()
    _segments(selected, ln.segments[ln.vertical], VERTICAL)
    _segments(selected, ln.segments[ln.selected], HORIZONTAL)
    merged = black.copy()
    _lines(merged, ln.merged)
    _segments(merged, ln.segments[ln.selected], HORIZONTAL)
    doubles = black.copy()
    _lines(doubles, ln.doubles)
    doors = _bgr(e.grey)
    for m in stages.matches:
        d = m.detection
        for present, seg in zip(d.post_present, d.post_segment, strict=True):
            if present:
                _segment(doors, seg, DOOR, 2)
        if d.has_lintel:
            _segment(doors, d.lintel_segment, DOOR, 2)
        anchor = d.lintel_segment if d.has_lintel else d.post_segment[0 if d.post_present[0] else 1]
        cv2.putText(
            doors,
            d.pattern,
            _pt((anchor.u0, anchor.v0)),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.6,
            (0, 255, 255),
            2,
        )
    return [
        ("a) original", _bgr(e.grey)),
        ("b) equalised, Canny, morphology", _bgr(e.cleaned)),
        (f"c) linked contours ({len(stages.contours)})", contours),
        (f"d) split segments ({len(ln.segments)})", segments),
        (f"e) vertical {len(ln.vertical)} / horizontal {len(ln.horizontal)}", classified),
        (f"f) lintel selection ({len(ln.selected)})", selected),
        (f"g) merged verticals ({len(ln.merged)})", merged),
        (f"h) double lines ({sum(x.double for x in ln.doubles)} of {len(ln.doubles)})", doubles),
        (
            f"i) doors ({len(stages.matches)}: {''.join(d.pattern for d in stages.detections)})",
            doors,
        ),
    ]


def stages_figure(stages: Stages, title: str = "") -> bytes:
    """PNG of the nine panels of Fig. 2 in a 3x3 grid."""
    fig = Figure(figsize=(10.5, 11.0), dpi=110)
    axes = fig.subplots(3, 3)
    for ax, (name, img) in zip(axes.ravel(), panels(stages), strict=True):
        ax.imshow(cv2.cvtColor(img, cv2.COLOR_BGR2RGB), interpolation="nearest")
        ax.set_title(name, fontsize=9)
        ax.set_axis_off()
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
