"""Consistency of a person's label file against its recording (``doorbench labels check``).

Reported, each with the file's line: a post that is not radial (its two ends' bearings
differ by more than ``radial_tolerance_deg``: a vertical line images as a radial line through
the centre, design notes, Camera model); a door id whose bearing (circular mean of its
posts) moves by more than ``jump_deg`` between consecutive labelled frames after the
robot's own turn (odometry heading change, when both frames have odometry) is taken off; a
frame labelled twice; a door id used twice in one frame; a record whose stamp is no image
of the recording.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from doorbench.data.hand_labels import HandDoor, HandFrame, iter_hand_labels
from doorbench.data.reader import Recording


@dataclass(frozen=True)
class CheckParams:
    """Tolerances of the check (labelling choices, not the papers')."""

    radial_tolerance_deg: float = 1.0  # a post's two ends may differ this much in bearing
    jump_deg: float = 10.0  # a door may move this much in bearing between labelled frames


def _bearing(recording: Recording, door: HandDoor) -> float | None:
    cam = recording.camera
    pts = [p for p in door.posts if p is not None] or ([door.lintel] if door.lintel else [])
    if not pts:
        return None
    b = cam.bearing(np.array([[[p[0], p[1]], [p[2], p[3]]] for p in pts], float)).ravel()
    return float(math.atan2(np.sin(b).sum(), np.cos(b).sum()))


def _gap(a: float, b: float) -> float:
    return abs(math.degrees(math.remainder(a - b, 2 * math.pi)))


def check_labels(
    recording: Recording, path: str | Path, params: CheckParams | None = None
) -> list[str]:
    """Every inconsistency of the label file at ``path``, one sentence each."""
    params = params or CheckParams()
    cam = recording.camera
    frames = {f.stamp_ns: f for f in recording.frames()}
    order = sorted(frames)
    problems: list[str] = []
    seen: dict[int, int] = {}
    labelled: list[tuple[int, HandFrame]] = []
    for number, frame in iter_hand_labels(path):
        where = f"{path}:{number}"
        if frame.stamp_ns in seen:
            problems.append(
                f"{where}: frame stamp_ns {frame.stamp_ns} labelled twice (first on line "
                f"{seen[frame.stamp_ns]})"
            )
            continue
        seen[frame.stamp_ns] = number
        if frame.stamp_ns not in frames:
            problems.append(f"{where}: stamp_ns {frame.stamp_ns} is no image of {recording.path}")
            continue
        labelled.append((number, frame))
        ids = [d.id for d in frame.doors]
        for twice in sorted({i for i in ids if ids.count(i) > 1}):
            problems.append(f"{where}: door id {twice!r} used twice in the frame")
        for d in frame.doors:
            for k, p in enumerate(d.posts):
                if p is None:
                    continue
                b = cam.bearing(np.array([[p[0], p[1]], [p[2], p[3]]], float))
                off = _gap(float(b[0]), float(b[1]))
                if off > params.radial_tolerance_deg:
                    problems.append(
                        f"{where}: door {d.id!r} post {k} is not radial (its ends' bearings "
                        f"differ by {off:.1f} deg, tolerance {params.radial_tolerance_deg} deg)"
                    )
    labelled.sort(key=lambda item: order.index(item[1].stamp_ns))
    for (_, before), (number, after) in zip(labelled, labelled[1:], strict=False):
        o0, o1 = frames[before.stamp_ns].odom, frames[after.stamp_ns].odom
        turn = o1.pose.theta - o0.pose.theta if o0 is not None and o1 is not None else 0.0
        then = {d.id: _bearing(recording, d) for d in before.doors}
        for d in after.doors:
            b0, b1 = then.get(d.id), _bearing(recording, d)
            if b0 is None or b1 is None:
                continue
            jump = _gap(b1, b0 - turn)
            if jump > params.jump_deg:
                problems.append(
                    f"{path}:{number}: door {d.id!r} jumps {jump:.1f} deg in bearing since "
                    f"the labelled frame before (tolerance {params.jump_deg} deg): the same "
                    "id on two doors?"
                )
    return problems
