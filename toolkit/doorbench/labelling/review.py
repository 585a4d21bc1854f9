"""The detector's errors against the labels so far, frame by frame, while labelling.

A person's door becomes a ``records.DoorLabel`` for the match rule
(``evaluate.matching.match_frame``): bearings from the clicks, the expected pattern from the
drawn parts by the simulator's rule (``sim.labels.expected_pattern``; a double-ness the
labeller could not tell counts as single, since a double line may fill a single slot), and
an unknown distance counts the door as within range.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from doorbench.camera import Camera
from doorbench.data.hand_labels import HandDoor, door_record
from doorbench.evaluate.matching import MatchParams, match_frame
from doorbench.records import Detection, DoorLabel
from doorbench.sim.labels import expected_pattern


def door_label(door: HandDoor, camera: Camera) -> DoorLabel:
    """A person's door as the match rule sees it (module docstring)."""
    r = door_record(door, camera)
    posts = ["D" if r["post_double"][k] else "S" for k in range(2) if r["post_visible"][k]]
    lintel = ("D" if r["lintel_double"] else "S") if r["lintel_visible"] else None
    return DoorLabel(
        id=door.id,
        post_bearing=(r["post_bearing"][0] or 0.0, r["post_bearing"][1] or 0.0),
        post_visible=(r["post_visible"][0], r["post_visible"][1]),
        post_double=(bool(r["post_double"][0]), bool(r["post_double"][1])),
        lintel_bearing=r["lintel_bearing"] or 0.0,
        lintel_visible=r["lintel_visible"],
        lintel_double=bool(r["lintel_double"]),
        pattern=expected_pattern(posts, lintel),
        distance=r["distance"] or 0.0,
    )


def frame_errors(
    detections: Sequence[Detection],
    doors: Sequence[HandDoor],
    camera: Camera,
    params: MatchParams,
) -> dict[str, Any]:
    """False doors (the detections no labelled door explains) and missed doors (labelled,
    detectable, found by no detection) of one labelled frame."""
    match = match_frame(detections, [door_label(d, camera) for d in doors], params)
    return {
        "false": [
            {"pattern": detections[i].pattern, "post_bearing": list(detections[i].post_bearing)}
            for i in match.false_positives
        ],
        "missed": [doors[j].id for j in match.false_negatives],
        "found": len(match.true_positives),
    }
