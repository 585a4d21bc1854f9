"""Rejections counted by reason on frames built by hand: which rejected candidates stood at
a door the detector then missed, which at a door it found anyway, which nowhere."""

import math

from doorbench.detect.geometry import REASONS
from doorbench.detect.registry import Rejection
from doorbench.evaluate.matching import MatchParams
from doorbench.evaluate.rejections import rejection_counts
from doorbench.evaluate.tables import FrameResult
from doorbench.records import Detection, DoorLabel, FrameLabels

R = math.radians
NAME = "posada+geometry"


def det(b0: float, b1: float, pattern: str = "d") -> Detection:
    return Detection(pattern=pattern, post_present=(True, True), post_bearing=(R(b0), R(b1)))


def door(id_: str, b0: float, b1: float, distance: float = 1.5) -> DoorLabel:
    return DoorLabel(id=id_, post_bearing=(R(b0), R(b1)), pattern="d", distance=distance)


def frame(index, doors, kept, rejected, labelled=True) -> FrameResult:
    return FrameResult(
        index=index, stamp_ns=index * 10**8,
        labels=FrameLabels(tuple(doors)) if labelled else None,
        odom=None, ground_truth=None, has_scan=False, flags=(),
        detections={NAME: tuple(kept)},
        rejected={NAME: tuple(Rejection(d, why) for d, why in rejected)},
    )  # fmt: skip


def test_rejections_by_reason_and_their_cost() -> None:
    frames = [
        # A found; B missed with a candidate at B rejected for its width (a true positive
        # lost); a second view of A rejected for its lintel (no cost); a window nowhere
        frame(
            0,
            [door("A", 10, 40), door("B", 100, 130)],
            [det(11, 39)],
            [(det(101, 129), "width"), (det(10, 41), "lintel height"),
             (det(-90, -70), "posts off the floor")],
        ),  # fmt: skip
        # C beyond the 3 m range: a candidate at it costs nothing (C is not counted); a
        # pattern-e candidate is not of the enabled patterns; a pattern-i one is (the
        # detector is scored on i and j too)
        frame(1, [door("C", 10, 40, distance=4.5)], [],
              [(det(10, 40), "lintel height"), (det(60, 80, "e"), "width"),
               (det(-60, -40, "i"), "width")]),  # fmt: skip
        # an unlabelled frame: its rejections count, none can be at a missed door
        frame(2, [], [det(0, 20)], [(det(50, 70), "width")], labelled=False),
    ]
    out = rejection_counts(frames, "abcd", MatchParams())[NAME]
    assert out["candidates"] == 2 + 6
    assert (out["rejected"], out["at_missed_door"]) == (6, 1)
    assert set(out["by_reason"]) == set(REASONS)
    assert out["by_reason"]["width"] == {"rejected": 3, "at_missed_door": 1}
    assert out["by_reason"]["lintel height"] == {"rejected": 2, "at_missed_door": 0}
    assert out["by_reason"]["posts off the floor"] == {"rejected": 1, "at_missed_door": 0}


def test_without_labels_only_rejections_are_counted() -> None:
    frames = [frame(0, [], [], [(det(50, 70), "width")], labelled=False)]
    out = rejection_counts(frames, "abcdefgh", MatchParams())[NAME]
    assert out["by_reason"]["width"] == {"rejected": 1}
    assert "at_missed_door" not in out
