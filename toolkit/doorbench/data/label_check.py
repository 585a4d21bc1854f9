"""Consistency of a person's label file against its recording (``doorbench labels check``).

Reported, each with the file's line: a post that is not radial (its two ends' bearings
differ by more than ``radial_tolerance_deg``: a vertical line images as a radial line through
the centre, design notes, Camera model); a door id whose post is more than ``jump_deg`` in
bearing away from where the labelled frame before puts it, carried by the odometry
(:func:`doorbench.data.carry.carry`; without odometry, where it was), post by post for the
posts drawn in both; a frame labelled twice; a door id used twice in one frame; a record
whose stamp is no image of the recording.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from doorbench.data.carry import carry
from doorbench.data.hand_labels import HandDoor, HandFrame, iter_hand_labels
from doorbench.data.reader import Recording


@dataclass(frozen=True)
class CheckParams:
    """Tolerances of the check (labelling choices, not the papers')."""

    radial_tolerance_deg: float = 1.0  # a post's two ends may differ this much in bearing
    jump_deg: float = 10.0  # a door may move this much in bearing between labelled frames


def _post_bearings(recording: Recording, door: HandDoor) -> list[float | None]:
    """Each post's bearing (circular mean of its two ends), None for a post not drawn."""
    out: list[float | None] = []
    for p in door.posts:
        if p is None:
            out.append(None)
            continue
        b = recording.camera.bearing(np.array([[p[0], p[1]], [p[2], p[3]]], float))
        out.append(float(math.atan2(np.sin(b).sum(), np.cos(b).sum())))
    return out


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
        p0 = o0.pose if o0 is not None else None
        p1 = o1.pose if o1 is not None else None
        then = {d.id: _post_bearings(recording, carry(d, p0, p1, cam)) for d in before.doors}
        for d in after.doors:
            gaps = [
                _gap(b1, b0)
                for b0, b1 in zip(
                    then.get(d.id, [None, None]), _post_bearings(recording, d), strict=True
                )
                if b0 is not None and b1 is not None
            ]
            if not gaps:
                continue
            jump = max(gaps)
            if jump > params.jump_deg:
                problems.append(
                    f"{path}:{number}: door {d.id!r} jumps {jump:.1f} deg in bearing from "
                    f"where the labelled frame before puts it (tolerance {params.jump_deg} deg): "
                    "the same id on two doors?"
                )
    return problems
