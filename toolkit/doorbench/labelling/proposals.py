"""What the labeller is offered on a frame: the detector's doors and the last labelled frame's.

The last labelled frame's doors are *carried over*: with odometry on both frames, each post
is put in the world by its foot (the lower end's ray met with the floor, the camera
``mount_height_m`` above it), moved by the robot's motion between the two frames and
projected again; a point whose ray does not reach the floor turns with the robot only
(bearing minus the change of heading). Without odometry the doors stay where they were.
A detection within ``carry_match_deg`` of a carried door (the match rule's cost: largest
post bearing error) is that door seen again: it keeps the carried door's id and what the
labeller said of it (state, double door), with the detector's geometry of this frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from doorbench.camera import OmniCamera
from doorbench.data.hand_labels import HandDoor, Points, door_record
from doorbench.evaluate.matching import FrameDoors, MatchParams
from doorbench.labelling.review import door_label
from doorbench.records import Detection, Pose2D, Segment


@dataclass(frozen=True)
class ProposalParams:
    """How proposals are made (labelling choices, not the papers')."""

    carry_match_deg: float = 5.0  # a detection this close to a carried door is that door


@dataclass(frozen=True)
class Proposal:
    door: HandDoor
    source: str  # "detector", "previous" or "detector+previous"


def _points(s: Segment) -> Points:
    return (s.u0, s.v0, s.u1, s.v1)


def detection_door(det: Detection, door_id: str) -> HandDoor:
    """A detection as a labelled door: its posts and lintel, its double lines; state unknown
    unless the detector assessed it."""
    return HandDoor(
        id=door_id,
        posts=(
            _points(det.post_segment[0]) if det.post_present[0] else None,
            _points(det.post_segment[1]) if det.post_present[1] else None,
        ),
        lintel=_points(det.lintel_segment) if det.has_lintel else None,
        post_double=(det.post_double[0], det.post_double[1]),
        lintel_double=det.lintel_double if det.has_lintel else False,
        double_door=False,
        state=det.state or "closed",
    )


def _motion(before: Pose2D, after: Pose2D) -> tuple[np.ndarray, float]:
    """The 2x3 matrix taking robot-frame points (x, y, 1) at ``before`` into the robot frame
    at ``after``, and the change of heading."""
    c, s = math.cos(before.theta), math.sin(before.theta)
    world = np.array([[c, -s, before.x], [s, c, before.y], [0.0, 0.0, 1.0]])
    c, s = math.cos(after.theta), math.sin(after.theta)
    inv = np.array([[c, s, -(c * after.x + s * after.y)], [-s, c, s * after.x - c * after.y]])
    return inv @ world, after.theta - before.theta


def carry_points(
    pts: np.ndarray, foot: np.ndarray | None, camera: OmniCamera, motion: tuple[np.ndarray, float]
) -> np.ndarray:
    """Pixels ``pts`` (n, 2) of one vertical line, seen again after the robot's ``motion``.

    ``foot`` is the pixel of the line's lower end: where its ray meets the floor gives the
    line's place; without one (or a ray above the horizon) the points turn with the robot."""
    transform, dtheta = motion
    rays = camera.pixel_to_ray(pts)
    if foot is not None:
        f = camera.pixel_to_ray(np.asarray(foot, float))
        if f[2] < -1e-6:
            t = camera.mount_height_m / -f[2]
            xy = t * f[:2]  # the line's place on the floor, robot frame
            horiz = np.hypot(rays[:, 0], rays[:, 1])
            z = camera.mount_height_m + np.hypot(*xy) * rays[:, 2] / np.maximum(horiz, 1e-9)
            moved = transform @ np.array([xy[0], xy[1], 1.0])
            world = np.column_stack([np.full(len(pts), moved[0]), np.full(len(pts), moved[1]), z])
            return camera.point_to_pixel(world)
    c, s = math.cos(-dtheta), math.sin(-dtheta)
    turned = rays @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return camera.ray_to_pixel(turned)


def in_view(pts: Points, camera: OmniCamera) -> Points | None:
    """The part of a segment's ends inside the usable ring (each end moved radially onto
    it), or None when the whole segment lies beyond one border."""
    out = []
    radii = []
    for u, v in ((pts[0], pts[1]), (pts[2], pts[3])):
        r = math.hypot(u - camera.cx, v - camera.cy)
        k = min(max(r, camera.blind_radius), camera.radius) / r if r > 0 else 1.0
        out += [camera.cx + (u - camera.cx) * k, camera.cy + (v - camera.cy) * k]
        radii.append(min(max(r, camera.blind_radius), camera.radius))
    if radii[0] == radii[1] and radii[0] in (camera.blind_radius, camera.radius):
        return None
    return (out[0], out[1], out[2], out[3])


def carry(
    door: HandDoor, before: Pose2D | None, after: Pose2D | None, camera: OmniCamera
) -> HandDoor:
    """A labelled door of an earlier frame where it should appear now (module docstring),
    cut to the usable ring of the image."""
    if before is None or after is None:
        return door
    motion = _motion(before, after)
    posts: list[Points | None] = []
    feet: list[np.ndarray] = []
    for p in door.posts:
        if p is None:
            posts.append(None)
            continue
        ends = np.array([[p[0], p[1]], [p[2], p[3]]], float)
        foot = ends[int(np.argmin(camera.elevation(ends)))]
        q = carry_points(ends, foot, camera, motion)
        posts.append(
            in_view((float(q[0, 0]), float(q[0, 1]), float(q[1, 0]), float(q[1, 1])), camera)
        )
        feet.append(foot)
    lintel = door.lintel
    if lintel is not None:
        ends = np.array([[lintel[0], lintel[1]], [lintel[2], lintel[3]]], float)
        moved = []
        for end in ends:  # each end stands on the post nearest it in bearing
            b = float(camera.bearing(end))
            near = min(
                feet,
                key=lambda f: abs(math.remainder(float(camera.bearing(f)) - b, 2 * math.pi)),
                default=None,
            )
            moved.append(carry_points(end[None], near, camera, motion)[0])
        lintel = in_view(
            (float(moved[0][0]), float(moved[0][1]), float(moved[1][0]), float(moved[1][1])),
            camera,
        )
    return replace(door, posts=(posts[0], posts[1]), lintel=lintel)


def _where(door: HandDoor, camera: OmniCamera) -> float:
    """The door's bearing: circular mean over its drawn posts (else its lintel)."""
    r = door_record(door, camera)
    bearings = [b for b in r["post_bearing"] if b is not None] or [r["lintel_bearing"]]
    bearings = [b for b in bearings if b is not None]
    return math.atan2(sum(map(math.sin, bearings)), sum(map(math.cos, bearings)))


def unresolved(
    proposals: Sequence[Proposal],
    labelled: Sequence[HandDoor],
    camera: OmniCamera,
    params: ProposalParams,
) -> list[Proposal]:
    """The proposals that are not a door already labelled on the frame (same id, or within
    ``carry_match_deg`` of one)."""
    tol = math.radians(params.carry_match_deg)
    ids = {d.id for d in labelled}
    where = [_where(d, camera) for d in labelled]
    return [
        p
        for p in proposals
        if p.door.id not in ids
        and all(abs(math.remainder(_where(p.door, camera) - w, 2 * math.pi)) > tol for w in where)
    ]


def propose(
    detections: Sequence[Detection],
    carried: Sequence[HandDoor],
    new_ids: Sequence[str],
    camera: OmniCamera,
    params: ProposalParams,
) -> list[Proposal]:
    """Detections (each that is a carried door with its id, the others with ``new_ids`` in
    turn) and the carried doors no detection saw again."""
    tol = math.radians(params.carry_match_deg)
    prepared = FrameDoors.of([door_label(d, camera) for d in carried], MatchParams())
    costs = prepared.costs(list(detections))
    out: list[Proposal] = []
    taken: set[int] = set()
    fresh = iter(new_ids)
    for i, det in enumerate(detections):
        row = [(costs[i, j], j) for j in range(len(carried)) if j not in taken]
        best = min(row, default=(math.inf, -1))
        if best[0] <= tol:
            j = best[1]
            taken.add(j)
            seen = detection_door(det, carried[j].id)
            seen = replace(seen, state=carried[j].state, double_door=carried[j].double_door)
            out.append(Proposal(seen, "detector+previous"))
        else:
            out.append(Proposal(detection_door(det, next(fresh)), "detector"))
    out.extend(Proposal(d, "previous") for j, d in enumerate(carried) if j not in taken)
    return out
