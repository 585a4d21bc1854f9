"""A grid of evenly spaced frames with their labels drawn on, to check labels by eye.

Posts and lintel of each labelled door are drawn in green (dim when not visible), with the
door id and expected pattern letter; distractors are drawn as red radial lines at their
bearings (the camera axis is vertical, so a bearing is a ray from the image centre).
"""

from __future__ import annotations

import cv2
import numpy as np

from doorbench.camera import OmniCamera
from doorbench.data.reader import Recording
from doorbench.errors import DoorbenchError
from doorbench.records import Frame, Segment

GREEN, DIM, RED, WHITE = (60, 220, 60), (40, 110, 40), (60, 60, 230), (255, 255, 255)


def _point(u: float, v: float, scale: float) -> tuple[int, int]:
    return int(round(u * scale)), int(round(v * scale))


def _ray(img: np.ndarray, camera: OmniCamera, bearing: float, scale: float) -> None:
    """A radial line at ``bearing`` from above the horizon to below it."""
    inner, outer = camera.pixel_of(bearing, 0.6), camera.pixel_of(bearing, -0.5)
    a, b = _point(inner[0], inner[1], scale), _point(outer[0], outer[1], scale)
    cv2.line(img, a, b, RED, 1, cv2.LINE_AA)


def _segment(img: np.ndarray, s: Segment, scale: float, colour: tuple[int, int, int]) -> None:
    cv2.line(img, _point(s.u0, s.v0, scale), _point(s.u1, s.v1, scale), colour, 2, cv2.LINE_AA)


def draw_frame(frame: Frame, camera: OmniCamera | None, tile: int) -> np.ndarray:
    """One tile: the frame scaled to ``tile`` px wide with its labels drawn on."""
    img = frame.image if frame.image.ndim == 3 else cv2.cvtColor(frame.image, cv2.COLOR_GRAY2BGR)
    scale = tile / img.shape[1]
    img = cv2.resize(img, (tile, int(round(img.shape[0] * scale))), interpolation=cv2.INTER_AREA)
    labels = frame.labels
    for door in labels.doors if labels else ():
        for seg, seen in zip(door.post_segment, door.post_visible, strict=True):
            _segment(img, seg, scale, GREEN if seen else DIM)
        _segment(img, door.lintel_segment, scale, GREEN if door.lintel_visible else DIM)
        at = door.post_segment[0]
        cv2.putText(
            img,
            f"{door.id}:{door.pattern or '-'}",
            _point(at.u0, at.v0, scale),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.4,
            GREEN,
            1,
            cv2.LINE_AA,
        )
    if camera is not None and labels:
        for d in labels.distractors:
            for bearing in d.bearing:
                _ray(img, camera, bearing, scale)
            at_text = camera.pixel_of(d.bearing[0], -0.3)
            cv2.putText(
                img,
                d.cls,
                _point(at_text[0], at_text[1], scale),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.35,
                RED,
                1,
                cv2.LINE_AA,
            )
    caption = f"#{frame.index} {frame.stamp_ns / 1e9:.2f}s"
    cv2.putText(img, caption, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, WHITE, 1, cv2.LINE_AA)
    return img


def contact_sheet(
    recording: Recording, count: int = 16, columns: int = 4, tile: int = 240
) -> np.ndarray:
    """BGR image of ``count`` evenly spaced frames in a grid ``columns`` wide."""
    if len(recording) == 0:
        raise DoorbenchError(f"{recording.path}: no images to draw")
    if count < 1 or columns < 1:
        raise DoorbenchError("contact sheet: frame count and columns must be at least 1")
    indices = sorted(set(np.linspace(0, len(recording) - 1, count).round().astype(int).tolist()))
    try:
        camera: OmniCamera | None = recording.camera
    except DoorbenchError:
        camera = None
    tiles = [draw_frame(f, camera, tile) for f in recording.frames(indices)]
    if not tiles:
        raise DoorbenchError(f"{recording.path}: none of the chosen frames could be read")
    h = max(t.shape[0] for t in tiles)
    rows = -(-len(tiles) // columns)
    sheet = np.zeros((rows * h, columns * tile, 3), dtype=np.uint8)
    for k, t in enumerate(tiles):
        r, c = divmod(k, columns)
        sheet[r * h : r * h + t.shape[0], c * tile : c * tile + t.shape[1]] = t
    return sheet


def save_contact_sheet(recording: Recording, out: str, count: int = 16, columns: int = 4) -> int:
    """Write the sheet as PNG; returns the number of tiles."""
    sheet = contact_sheet(recording, count, columns)
    if not cv2.imwrite(str(out), sheet):
        raise DoorbenchError(f"{out}: cannot write the contact sheet")
    return count
