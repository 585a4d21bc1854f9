"""What the labeller is offered on a frame: the detector's doors and the last labelled frame's.

The last labelled frame's doors are carried over by the odometry
(:func:`doorbench.data.carry.carry`). A detection within ``carry_match_deg`` of a carried
door (the match rule's cost: largest post bearing error) is that door seen again: it keeps
the carried door's id and what the labeller said of it (state, double door), with the
detector's geometry of this frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from doorbench.camera import Camera
from doorbench.data.hand_labels import HandDoor, Points, door_record
from doorbench.evaluate.matching import FrameDoors, MatchParams
from doorbench.labelling.review import door_label
from doorbench.records import Detection, Segment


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


def _where(door: HandDoor, camera: Camera) -> float:
    """The door's bearing: circular mean over its drawn posts (else its lintel)."""
    r = door_record(door, camera)
    bearings = [b for b in r["post_bearing"] if b is not None] or [r["lintel_bearing"]]
    bearings = [b for b in bearings if b is not None]
    return math.atan2(sum(map(math.sin, bearings)), sum(map(math.cos, bearings)))


def unresolved(
    proposals: Sequence[Proposal],
    labelled: Sequence[HandDoor],
    camera: Camera,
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
    camera: Camera,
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
