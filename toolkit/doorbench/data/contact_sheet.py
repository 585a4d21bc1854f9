"""A grid of evenly spaced frames with their labels drawn on, to check labels by eye.

Posts and lintel of each detectable door are drawn in green (dim when a part is not
visible), with the door id and expected pattern letter; near distractors are drawn as red
arcs over their bearing span on the horizon circle (the camera axis is vertical, so a
bearing is an angle about the image centre).
"""

from __future__ import annotations

import cv2
import numpy as np

from doorbench.camera import Camera
from doorbench.data.reader import Recording
from doorbench.errors import DoorbenchError
from doorbench.records import Frame, Segment

GREEN, DIM, RED, WHITE = (60, 220, 60), (40, 110, 40), (60, 60, 230), (255, 255, 255)
NEAR_M = 4.0  # distractors farther than this are left off the sheet (clutter)


def _point(u: float, v: float, scale: float) -> tuple[int, int]:
    return int(round(u * scale)), int(round(v * scale))


def _text(img: np.ndarray, text: str, at: tuple[int, int], colour: tuple[int, int, int]) -> None:
    cv2.putText(img, text, at, cv2.FONT_HERSHEY_SIMPLEX, 0.38, colour, 1, cv2.LINE_AA)


def _arc(img: np.ndarray, camera: Camera, span: tuple[float, float], scale: float) -> None:
    """The bearing span [from, to] (counter-clockwise) drawn along the horizon circle."""
    width = (span[1] - span[0]) % (2 * np.pi)
    bearings = span[0] + np.linspace(0.0, width, max(int(width / 0.05), 2))
    uv = camera.pixel_of(bearings, 0.0) * scale
    cv2.polylines(img, [uv.round().astype(np.int32)], False, RED, 2, cv2.LINE_AA)


def _segment(img: np.ndarray, s: Segment, scale: float, colour: tuple[int, int, int]) -> None:
    cv2.line(img, _point(s.u0, s.v0, scale), _point(s.u1, s.v1, scale), colour, 2, cv2.LINE_AA)


def draw_frame(
    frame: Frame, camera: Camera | None, tile: int, near_m: float = NEAR_M
) -> np.ndarray:
    """One tile: the frame scaled to ``tile`` px wide with its labels drawn on.

    Only detectable doors (a pattern a-j) are drawn, parts not visible dimmed; distractors
    nearer than ``near_m`` are drawn as arcs on the horizon (needs the camera model).
    """
    img = frame.image if frame.image.ndim == 3 else cv2.cvtColor(frame.image, cv2.COLOR_GRAY2BGR)
    scale = tile / img.shape[1]
    img = cv2.resize(img, (tile, int(round(img.shape[0] * scale))), interpolation=cv2.INTER_AREA)
    labels = frame.labels
    for door in labels.doors if labels else ():
        if not door.detectable:
            continue
        for seg, seen in zip(door.post_segment, door.post_visible, strict=True):
            _segment(img, seg, scale, GREEN if seen else DIM)
        _segment(img, door.lintel_segment, scale, GREEN if door.lintel_visible else DIM)
        top = door.lintel_segment
        _text(img, f"{door.id}:{door.pattern}", _point(top.u0, top.v0, scale), GREEN)
    if camera is not None and labels:
        for d in labels.distractors:
            if d.distance > near_m:
                continue
            _arc(img, camera, d.bearing, scale)
            at = camera.pixel_of(d.bearing[0], -0.25)
            _text(img, d.cls, _point(at[0], at[1], scale), RED)
    shown = "" if labels is None else f" ({sum(d.detectable for d in labels.doors)} doors)"
    _text(img, f"#{frame.index} {frame.stamp_ns / 1e9:.2f}s{shown}", (4, 14), WHITE)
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
        camera: Camera | None = recording.camera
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
