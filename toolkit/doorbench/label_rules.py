"""What a door label may hold, and how its fields follow from what is seen of the door.

One set of rules for every source of labels: the simulator's labeller
(:mod:`doorbench.sim.labels`, from the world's geometry) and labels a person writes
(:mod:`doorbench.data.jsonl`, from a few image points) derive post order, visibility, the
expected pattern a-j and the robot's pose in the door frame with the same functions, and every
label, from a file or a recording, is checked against the same ranges. It sits below ``data``
and ``sim`` (both import it) and imports only records, the camera and the pattern table.

A person marks, per door, the image end points of each post they can see and of the lintel
(or gives the posts' bearings); everything else left out is derived here
(:func:`complete_door`) or is unknown (``None``): see ``labels/README.md``.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import replace

import numpy as np

from doorbench.camera import Camera
from doorbench.frame_patterns import PATTERN_TABLE
from doorbench.records import (
    DISTRACTOR_CLASSES,
    DOOR_STATES,
    PATTERNS,
    DistractorLabel,
    DoorLabel,
    FrameLabels,
    Pose2D,
    Segment,
)

# A part shorter than this fraction of the image radius is not a line: Posada §2.2 keeps
# horizontal lines of 5-20 % of the radius (9.3 px at 388x388); the same floor for posts.
MIN_PART_FRACTION = 0.05
# A foot this close (px) to the usable ring's border or the blind disc is cut by it, not where
# the post meets the floor, so it gives no distance.
CUT_MARGIN_PX = 1.0
# The fields complete_door derives when a record leaves them out.
DERIVABLE = frozenset(("post_bearing", "post_visible", "lintel_visible", "pattern", "distance",
                       "width", "lintel_bearing", "robot_in_door"))  # fmt: skip
# The fields a label may leave unknown (None), as the metrics name them.
UNKNOWABLE = ("state", "open_angle", "contrast", "double", "distance")


def wrap(a: np.ndarray | float) -> np.ndarray:
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def expected_pattern(posts: list[str], lintel: str | None) -> str:
    """First pattern of the table (:data:`doorbench.frame_patterns.PATTERN_TABLE`, in its
    priority order, Posada §2.3) the visible parts satisfy ('' if fewer than two parts).
    ``posts`` holds 'D'/'S' for each visible post, ``lintel`` 'D'/'S' or None; a double line
    may fill a single slot."""
    if len(posts) + (lintel is not None) < 2:
        return ""
    have_lintel = lintel or ""
    for spec in PATTERN_TABLE:
        if len(spec.posts) != len(posts) or bool(spec.lintel) != bool(have_lintel):
            continue
        pairs = list(zip(sorted(posts), sorted(spec.posts), strict=True))
        if spec.lintel:
            pairs.append((have_lintel, spec.lintel))
        if all(have == "D" or need == "S" for have, need in pairs):
            return spec.name
    return ""


def line_kind(double: bool | None) -> str:
    """'D' or 'S'; an unknown double-ness counts as single (the pattern every extractor that
    sees the part sees at least, since a double line may fill a single slot)."""
    return "D" if double else "S"


def door_pattern(door: DoorLabel) -> str:
    """The expected pattern of a door's visible parts (Posada §2.3)."""
    posts = [line_kind(d) for d, v in zip(door.post_double, door.post_visible, strict=True) if v]
    return expected_pattern(posts, line_kind(door.lintel_double) if door.lintel_visible else None)


def long_enough(length_px: float, radius_px: float, fraction: float = MIN_PART_FRACTION) -> bool:
    """A visible stretch of a part is a line a perfect extractor finds (Posada §2.2)."""
    return length_px >= fraction * radius_px


def counter_clockwise(b0: float, b1: float) -> bool:
    """Posts are ordered so that post 0 -> post 1 runs counter-clockwise seen by the robot."""
    return float(wrap(b1 - b0)) >= 0


def robot_in_door(pose: Pose2D, post0: np.ndarray, post1: np.ndarray) -> Pose2D:
    """Robot pose in the door frame (Posada eq. 7): x_D from post 1 to post 0, y_D turned 90°
    counter-clockwise, origin at the door centre."""
    x_d = (post0 - post1) / np.linalg.norm(post0 - post1)
    y_d = np.array([-x_d[1], x_d[0]])
    rel = np.array([pose.x, pose.y]) - (post0 + post1) / 2
    theta = float(wrap(pose.theta - np.arctan2(x_d[1], x_d[0])))
    return Pose2D(float(rel @ x_d), float(rel @ y_d), theta)


# ---- derivation from image points -----------------------------------------------------------
def _ends(s: Segment) -> np.ndarray:
    return s.as_array()


def segment_bearing(camera: Camera, s: Segment) -> float:
    """Bearing of a part: that of its midpoint's ray (as the detector measures a post, §2.2)."""
    return float(camera.bearing(_ends(s).mean(axis=0)))


def segment_length(s: Segment) -> float:
    return float(np.hypot(s.u1 - s.u0, s.v1 - s.v0))


def foot(camera: Camera, post: Segment) -> np.ndarray | None:
    """Robot-frame floor point (xy, m) under a post: its lower end seen below the horizon,
    at the camera's mount height; None when that end is cut by the image's usable ring."""
    ends = _ends(post)
    low = ends[int(np.argmin(camera.elevation(ends)))]
    r = float(camera.radius_of(low))
    if r >= camera.radius - CUT_MARGIN_PX or r <= camera.blind_radius + CUT_MARGIN_PX:
        return None
    e = float(camera.elevation(low))
    if e >= 0:
        return None
    d = camera.mount_height_m / math.tan(-e)
    b = float(camera.bearing(low))
    return np.array([d * math.cos(b), d * math.sin(b)])


def complete_door(
    door: DoorLabel, given: Collection[str], camera: Camera | None, where: str
) -> DoorLabel:
    """``door`` with the fields its record left out (not in ``given``) derived from the image
    points it gives, by the rules above: post bearings (a marked post's, else the lintel end
    nearer to it), post order, visibility (marked and long enough), robot pose in the door
    frame, distance, width and lintel bearing (from both posts' feet, with the camera's mount
    height) and the expected pattern. Raises ValueError naming the field it cannot derive."""
    if set(given) >= DERIVABLE and counter_clockwise(*door.post_bearing):
        return door  # the record says everything: nothing to derive
    marked = [given_segment(door.post_segment[k], "post_segment", given) for k in (0, 1)]
    lintel = given_segment(door.lintel_segment, "lintel_segment", given)
    points = any(s is not None for s in (*marked, lintel))
    measure = ("post_visible" not in given and any(s is not None for s in marked)) or (
        "lintel_visible" not in given and lintel is not None
    )  # a marked part's length decides whether it is visible
    if camera is None and ("post_bearing" not in given or measure):
        raise ValueError(
            f"{where}.post_segment: deriving the label from image points needs the camera "
            "model (the recording's camera record)"
        )
    b = list(door.post_bearing)
    if "post_bearing" not in given and camera is not None:
        b = _post_bearings(camera, marked, lintel, where)
    radius = camera.radius if camera is not None else math.inf  # inf: only unmarked parts
    visible = list(door.post_visible)
    lintel_visible = door.lintel_visible
    if points and "post_visible" not in given:
        visible = [s is not None and long_enough(segment_length(s), radius) for s in marked]
    if points and "lintel_visible" not in given:
        lintel_visible = lintel is not None and long_enough(segment_length(lintel), radius)
    if not points and "lintel_visible" not in given:  # bearings only: a lintel if it has one
        lintel_visible = "lintel_bearing" in given
    segs, dbl = list(door.post_segment), list(door.post_double)
    if not counter_clockwise(b[0], b[1]):
        b, segs, visible, dbl, marked = b[::-1], segs[::-1], visible[::-1], dbl[::-1], marked[::-1]
    out = replace(
        door,
        post_bearing=(float(b[0]), float(b[1])),
        post_segment=(segs[0], segs[1]),
        post_visible=(bool(visible[0]), bool(visible[1])),
        post_double=(dbl[0], dbl[1]),
        lintel_visible=bool(lintel_visible),
    )
    from_feet = {"distance", "width", "lintel_bearing", "robot_in_door"}
    located = camera is not None and not from_feet <= set(given)
    feet = [foot(camera, s) if s is not None and located else None for s in marked]  # type: ignore[arg-type]
    if feet[0] is not None and feet[1] is not None:
        centre = (feet[0] + feet[1]) / 2
        out = replace(
            out,
            distance=float(np.hypot(*centre)) if "distance" not in given else out.distance,
            width=float(np.hypot(*(feet[0] - feet[1]))) if "width" not in given else out.width,
            lintel_bearing=float(np.arctan2(centre[1], centre[0]))
            if "lintel_bearing" not in given
            else out.lintel_bearing,
            robot_in_door=robot_in_door(Pose2D(), feet[0], feet[1])
            if "robot_in_door" not in given
            else out.robot_in_door,
        )
    elif "lintel_bearing" not in given and lintel is not None and camera is not None:
        out = replace(out, lintel_bearing=segment_bearing(camera, lintel))
    elif "lintel_bearing" not in given:
        out = replace(out, lintel_bearing=float(wrap(b[0] + wrap(b[1] - b[0]) / 2)))
    if "pattern" not in given:
        out = replace(out, pattern=door_pattern(out))
    return out


def _post_bearings(
    camera: Camera, marked: list[Segment | None], lintel: Segment | None, where: str
) -> list[float]:
    """Each post's bearing from its marked line; a post not marked takes the lintel's end
    away from the other post (the lintel's ends are the posts' tops, Posada §2.3)."""
    ends = [float(x) for x in camera.bearing(_ends(lintel))] if lintel is not None else []
    b = [segment_bearing(camera, s) if s is not None else math.nan for s in marked]
    for k in (0, 1):
        if marked[k] is not None:
            continue
        if not ends:
            raise ValueError(
                f"{where}.post_bearing: post {k} is neither marked (post_segment) nor given, "
                "and there is no lintel to take its top from"
            )
        if marked[1 - k] is None:
            b[k] = ends[k]
        else:
            b[k] = max(ends, key=lambda e: abs(float(wrap(e - b[1 - k]))))
    return b


def given_segment(s: Segment, key: str, given: Collection[str]) -> Segment | None:
    """The segment if the record marked it (a part left out or ``null`` is not marked)."""
    return s if key in given and s != Segment() else None


# ---- what a label may hold ------------------------------------------------------------------
def _finite(
    where: str, key: str, v: float, lo: float | None = None, hi: float | None = None
) -> None:
    if not math.isfinite(v):
        raise ValueError(f"{where}.{key}: expected a finite number, got {v!r}")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        span = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
        raise ValueError(f"{where}.{key}: {v!r} is outside {span}")


def _bearing(where: str, key: str, v: float) -> None:
    """A bearing is finite and wrapped: in [-pi, pi] (radians)."""
    _finite(where, key, v, -math.pi - 1e-9, math.pi + 1e-9)


def check_door(d: DoorLabel, where: str) -> None:
    """Reject a door label holding a value no door can have (ValueError naming the field)."""
    if not d.id:
        raise ValueError(f"{where}.id: empty (a door needs an identity)")
    for k, b in enumerate(d.post_bearing):
        _bearing(where, f"post_bearing[{k}]", b)
    _bearing(where, "lintel_bearing", d.lintel_bearing)
    for key, s in (("post_segment[0]", d.post_segment[0]), ("post_segment[1]", d.post_segment[1]),
                   ("lintel_segment", d.lintel_segment)):  # fmt: skip
        if not all(map(math.isfinite, (s.u0, s.v0, s.u1, s.v1))):
            raise ValueError(f"{where}.{key}: expected finite numbers, got {s}")
    if d.pattern != "" and (len(d.pattern) != 1 or d.pattern not in PATTERNS):
        raise ValueError(f"{where}.pattern: {d.pattern!r} is not one of a..j or ''")
    if d.state is not None and d.state not in DOOR_STATES:
        raise ValueError(
            f"{where}.state: {d.state!r} is not one of {', '.join(DOOR_STATES)} or unknown"
        )
    if d.open_angle is not None:
        _finite(where, "open_angle", d.open_angle, 0.0, math.pi)
    if d.distance is not None:
        _finite(where, "distance", d.distance, 0.0)
    _finite(where, "width", d.width, 0.0)
    if d.contrast is not None:
        _finite(where, "contrast", d.contrast, 0.0, 1.0)
    _finite(where, "occlusion", d.occlusion, 0.0, 1.0)
    p = d.robot_in_door
    for key, v in (("x", p.x), ("y", p.y), ("theta", p.theta)):
        _finite(where, f"robot_in_door.{key}", v)


def check_distractor(d: DistractorLabel, where: str) -> None:
    if not d.id:
        raise ValueError(f"{where}.id: empty (a distractor needs an identity)")
    if d.cls not in DISTRACTOR_CLASSES:
        raise ValueError(f"{where}.cls: {d.cls!r} is not one of {', '.join(DISTRACTOR_CLASSES)}")
    for k, b in enumerate(d.bearing):
        _bearing(where, f"bearing[{k}]", b)
    _finite(where, "distance", d.distance, 0.0)


def check_frame(labels: FrameLabels, stamp_ns: int, where: str) -> None:
    """A frame's stamp and pass index (its doors and distractors are checked as they are read)."""
    if stamp_ns < 0:
        raise ValueError(f"{where}.stamp_ns: {stamp_ns} is negative")
    if labels.pass_index < 0:
        raise ValueError(f"{where}.pass_index: {labels.pass_index} is negative")


def unknown_fields(d: DoorLabel) -> set[str]:
    """Which of :data:`UNKNOWABLE` this door leaves unknown."""
    double = None in d.post_double or d.lintel_double is None or d.double_door is None
    values = {"state": d.state, "open_angle": d.open_angle, "contrast": d.contrast,
              "distance": d.distance, "double": None if double else True}  # fmt: skip
    return {k for k, v in values.items() if v is None}
