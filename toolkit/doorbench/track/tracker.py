"""Door hypotheses tracked over consecutive frames with odometry (Posada §3.1 and §4).

§4: "the door frames are tracked over consecutive images during the motion. Initial false
positives are eventually rejected in subsequent captures." Each track predicts where its posts
appear in the new frame, detections are associated by minimum cost (scipy's
``linear_sum_assignment``), a track seen in ``confirm_frames`` frames is confirmed, and an
unconfirmed one that goes undetected for more than ``max_missed`` frames is rejected. A
detection that no track took but that lies within the gate of a track (which took another,
closer one) is a duplicate of that door: it starts no track of its own.

Prediction. Once a post has been triangulated (eq. 5) its position is kept in the odometry
frame, so its bearing in any later frame with odometry follows from the odometry pose alone;
before that, the bearing is carried over with the odometry rotation increment (bearing only);
without odometry the bearing is carried over unchanged. Triangulation (eq. 5) pairs the
current view of a post with an earlier one. ``EkfParams.baseline`` says which: the paper's
(§3.1, Fig. 4) is the post's previous view ("consecutive"); since two consecutive frames at
20 Hz (§4) barely move the robot, the default is, among the last
``EkfParams.max_baseline_frames`` views of the post, the one giving the widest parallax (at
least ``EkfParams.min_parallax_deg``). Prediction always uses the widest. Successive z_t
share views, so their errors are correlated, which the EKF (like the paper's) ignores.

EKF. When both posts of a track are triangulated in a frame, z_t (eq. 7) starts the track's
EKF or corrects it; in every frame with odometry the EKF is predicted with the odometry
increment since its last update (eq. 3), across frames without odometry if need be. Frames
without odometry get no EKF estimate; a recording without any odometry is tracked bearing
only and ``TrackResult.has_odometry`` is False.

Posts are handled in the labels' order (post 0 -> post 1 counter-clockwise as seen by the
robot, see :mod:`doorbench.track.triangulation`); a two-post detection given clockwise is
swapped, and a one-post detection pairs with whichever post of the track it fits best.
Tracks assume the robot does not cross the doorway (crossing reverses the post order).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from doorbench.params import NonNegative, NonNegativeInt, Positive, PositiveInt
from doorbench.records import Detection, Pose2D
from doorbench.track.ekf import DoorEkf, EkfParams
from doorbench.track.motion import odometry_increment, relative_pose, wrap
from doorbench.track.triangulation import door_from_posts, triangulate_post

FrameInput = tuple[int, int, Pose2D | None, Sequence[Detection]]
"""(frame index, stamp_ns, odometry pose or None, detections) of one frame."""

_INFEASIBLE = 1e6  # cost of a gated-out pair for the assignment solver


@dataclass(frozen=True)
class TrackerParams:
    # Frames a hypothesis must be seen in before it counts as a door. Posada §4 confirms
    # tracked doors "eventually" without a number: ours.
    confirm_frames: PositiveInt = 3
    # Largest bearing error (deg) between a predicted post and a detected one (ours): the
    # detector's post error (a few degrees when it takes the other edge of a double line) plus
    # the prediction error over a gap. 8 halved the track fragmentation against 6 on simulated
    # approaches at 10 Hz without more confirmed false doors.
    gate_deg: Positive = 8.0
    # Frames a track may go undetected before it ends (ours; covers brief occlusions, §4's
    # person standing in front of a door).
    max_missed: NonNegativeInt = 5
    # A post triangulated from rays this far from parallel (deg) is good enough to predict its
    # bearing in later frames, though not for the EKF's z_t (EkfParams.min_parallax_deg): at
    # close range the bearings move several degrees a frame, which a bearing carried over
    # only with the odometry's rotation cannot follow (ours).
    predict_parallax_deg: NonNegative = 1.0

    def __post_init__(self) -> None:
        if self.confirm_frames < 1:
            raise ValueError("confirm_frames must be >= 1")
        if not 0.0 < self.gate_deg < 180.0:
            raise ValueError("gate_deg must be in (0, 180)")
        if self.max_missed < 0:
            raise ValueError("max_missed must be >= 0")
        if not 0.0 < self.predict_parallax_deg < 90.0:
            raise ValueError("predict_parallax_deg must be in (0, 90)")

    @property
    def predict_parallax(self) -> float:
        return math.radians(self.predict_parallax_deg)


@dataclass(frozen=True)
class TrackEstimate:
    """The EKF of one track in one frame: robot pose in the door frame (eq. 8) and its
    covariance, plus the frame's measurement z_t (eq. 7) when there was one."""

    track: int
    pose: Pose2D
    covariance: np.ndarray
    measurement: Pose2D | None


@dataclass(frozen=True)
class FrameTracks:
    index: int
    stamp_ns: int
    # track id of each detection of the frame, in order; a detection left over within the gate
    # of a track that took another detection is a duplicate and carries that track's id
    track_of_detection: tuple[int, ...]
    estimates: tuple[TrackEstimate, ...]  # one per live track that has an EKF (frame has odom)
    odometry: bool


@dataclass(frozen=True)
class Track:
    id: int
    frames: tuple[int, ...]  # frame indices the track was detected in
    detections: tuple[int, ...]  # index of its detection in each of those frames
    confirmed_frame: int | None  # frame index at which it was confirmed
    rejected: bool  # ended unconfirmed (a false positive weeded out, §4)

    @property
    def status(self) -> str:
        """'confirmed', 'rejected', or 'tentative' (unconfirmed, still alive at the end)."""
        if self.confirmed_frame is not None:
            return "confirmed"
        return "rejected" if self.rejected else "tentative"

    def detection_in(self, frame: int) -> int | None:
        for f, d in zip(self.frames, self.detections, strict=True):
            if f == frame:
                return d
        return None


@dataclass(frozen=True)
class TrackResult:
    tracks: tuple[Track, ...]
    frames: tuple[FrameTracks, ...]

    @property
    def has_odometry(self) -> bool:
        return any(f.odometry for f in self.frames)

    def estimate_rows(self) -> list[dict[str, float | int | bool]]:
        """One flat row per (frame, track) EKF estimate, for a pandas table."""
        rows: list[dict[str, float | int | bool]] = []
        for f in self.frames:
            for e in f.estimates:
                z = e.measurement
                rows.append(
                    {
                        "frame": f.index,
                        "stamp_ns": f.stamp_ns,
                        "track": e.track,
                        "x": e.pose.x,
                        "y": e.pose.y,
                        "theta": e.pose.theta,
                        "var_x": float(e.covariance[0, 0]),
                        "var_y": float(e.covariance[1, 1]),
                        "var_theta": float(e.covariance[2, 2]),
                        "measured": z is not None,
                        "z_x": z.x if z else math.nan,
                        "z_y": z.y if z else math.nan,
                        "z_theta": z.theta if z else math.nan,
                    }
                )
        return rows


# ---- the tracker's working state ---------------------------------------------------------
@dataclass
class _Post:
    bearing: float | None = None  # in the robot frame of the latest processed frame
    world: np.ndarray | None = None  # triangulated position, odometry frame
    # earlier views (odom x, y, theta, bearing), the baselines for triangulation
    views: deque[tuple[float, float, float, float]] = field(default_factory=deque)


@dataclass
class _Live:
    id: int
    posts: tuple[_Post, _Post]
    frames: list[int] = field(default_factory=list)
    detections: list[int] = field(default_factory=list)
    confirmed_frame: int | None = None
    missed: int = 0
    ekf: DoorEkf | None = None
    ekf_odom: Pose2D | None = None  # odometry pose the EKF state refers to

    def frozen(self, rejected: bool) -> Track:
        return Track(
            self.id, tuple(self.frames), tuple(self.detections), self.confirmed_frame, rejected
        )


def _ordered(det: Detection) -> list[tuple[int, float]]:
    """(slot, bearing) of the detection's posts, two posts in counter-clockwise order."""
    posts = [
        (i, b) for i, (b, p) in enumerate(zip(det.post_bearing, det.post_present, strict=True)) if p
    ]
    if len(posts) == 2 and math.sin(posts[1][1] - posts[0][1]) < 0:
        posts = [(0, posts[1][1]), (1, posts[0][1])]
    return posts


Pairing = tuple[float, list[tuple[int, float]], bool]


def _pairing(track: _Live, det: Detection) -> Pairing:
    """Cost (rad, the largest bearing error), (track slot, bearing) pairs, and whether the
    track's posts must be swapped first (a track begun from one post may hold the door's
    other post in its slot)."""
    posts = _ordered(det)
    known = [p.bearing for p in track.posts]
    if len(posts) == 1:
        options = [([(slot, posts[0][1])], False) for slot in (0, 1)]
    else:
        options = [(posts, False)]
        if (known[0] is None) != (known[1] is None):
            options.append((posts, True))
    best: Pairing = (math.inf, [], False)
    for pairs, swap in options:
        ref = known[::-1] if swap else known
        errs = [abs(wrap(b - pb)) for slot, b in pairs if (pb := ref[slot]) is not None]
        if errs and max(errs) < best[0]:
            best = (max(errs), pairs, swap)
    return best


def _in_robot(odom: Pose2D, world: np.ndarray) -> np.ndarray:
    c, s = math.cos(odom.theta), math.sin(odom.theta)
    d = world - np.array([odom.x, odom.y])
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def _to_world(odom: Pose2D, p: np.ndarray) -> np.ndarray:
    c, s = math.cos(odom.theta), math.sin(odom.theta)
    return np.array([odom.x + c * p[0] - s * p[1], odom.y + s * p[0] + c * p[1]])


def _predict_bearings(track: _Live, odom: Pose2D | None, prev: Pose2D | None) -> None:
    for post in track.posts:
        if odom is not None and post.world is not None:
            p = _in_robot(odom, post.world)
            post.bearing = math.atan2(p[1], p[0])
        elif post.bearing is not None and odom is not None and prev is not None:
            post.bearing = wrap(post.bearing - (odom.theta - prev.theta))


def _observe(
    post: _Post, bearing: float, odom: Pose2D | None, params: TrackerParams, ekf: EkfParams
) -> np.ndarray | None:
    """Record a view of a post and triangulate it (eq. 5).

    For prediction, against the earlier view whose ray is farthest from parallel (largest
    sine of the parallax, :func:`triangulation.parallax`), kept at
    ``params.predict_parallax_deg``. The post returned (current robot frame) as part of a z_t
    is triangulated against the view ``ekf.baseline`` names, that widest one or the post's
    previous view (Posada §3.1, Fig. 4), at the EKF's ``min_parallax_deg``."""
    post.bearing = bearing
    if odom is None:
        return None
    found = None
    if post.views:
        v = np.array(post.views)  # rows (x, y, theta, bearing) of the earlier views
        turn = odom.theta - v[:, 2]
        sin_parallax = np.abs(np.sin(bearing - (v[:, 3] - turn)))
        widest = int(np.argmax(sin_parallax))
        shared = ekf.baseline == "widest_parallax"  # one triangulation serves both
        least = (
            min(params.predict_parallax, ekf.min_parallax) if shared else params.predict_parallax
        )
        if sin_parallax[widest] >= math.sin(least):
            p = _triangulate(v[widest], bearing, odom, least)
            if p is not None:
                post.world = _to_world(odom, p)
                if shared and sin_parallax[widest] >= math.sin(ekf.min_parallax):
                    found = p
        if not shared:
            found = _triangulate(v[-1], bearing, odom, ekf.min_parallax)
    post.views.append((odom.x, odom.y, odom.theta, bearing))
    if len(post.views) > ekf.max_baseline_frames:
        post.views.popleft()
    return found


def _triangulate(
    view: np.ndarray, bearing: float, odom: Pose2D, min_parallax: float
) -> np.ndarray | None:
    """Eq. (5) between an earlier view (odom x, y, theta, bearing) and the current one."""
    before = Pose2D(*(float(x) for x in view[:3]))
    return triangulate_post(float(view[3]), bearing, relative_pose(before, odom), min_parallax)


@dataclass(frozen=True)
class LiveTrack:
    """A live track as it stands after a frame (what a closed loop steers by)."""

    id: int
    confirmed: bool
    post_bearing: tuple[float | None, float | None]  # robot frame, labels' order
    detection: int | None  # index of its detection in this frame, None if undetected
    estimate: Pose2D | None  # EKF: robot pose in the door frame


class Tracker:
    """The tracker one frame at a time (:func:`track_sequence` is its loop): a closed loop
    needs each frame's tracks before the next frame exists."""

    def __init__(self, params: TrackerParams | None = None, ekf: EkfParams | None = None):
        self.params = params or TrackerParams()
        self.ekf = ekf or EkfParams()
        self._gate = math.radians(self.params.gate_deg)
        self._live: list[_Live] = []
        self._done: list[Track] = []
        self._out: list[FrameTracks] = []
        self._prev_odom: Pose2D | None = None
        self._next_id = 0
        self._index: int | None = None

    def update(
        self, index: int, stamp_ns: int, odom: Pose2D | None, detections: Sequence[Detection]
    ) -> FrameTracks:
        """Predict, associate, confirm or reject, and run the EKFs for one frame."""
        params, ekf, gate, live = self.params, self.ekf, self._gate, self._live
        for t in live:
            _predict_bearings(t, odom, self._prev_odom)
        cost = np.full((len(live), len(detections)), _INFEASIBLE)
        pairs: dict[tuple[int, int], Pairing] = {}
        for i, t in enumerate(live):
            for j, det in enumerate(detections):
                pairing = _pairing(t, det)
                if pairing[0] <= gate:
                    cost[i, j], pairs[i, j] = pairing[0], pairing
        rows, cols = linear_sum_assignment(cost) if cost.size else ([], [])
        owner = {int(j): int(i) for i, j in zip(rows, cols, strict=True) if (i, j) in pairs}
        track_of: list[int] = []
        fresh: dict[int, list[np.ndarray | None]] = {}
        for j, det in enumerate(detections):
            if j in owner:
                t = live[owner[j]]
                _, chosen, swap = pairs[owner[j], j]
                if swap:
                    t.posts = (t.posts[1], t.posts[0])
            elif gated := [i for i in range(len(live)) if (i, j) in pairs]:
                # a second detection of a door whose track took another: a duplicate, named
                # after the nearest such track and not tracked on its own
                track_of.append(live[min(gated, key=lambda i: cost[i, j])].id)
                continue
            else:
                t, chosen = _Live(self._next_id, (_Post(), _Post())), _ordered(det)
                self._next_id += 1
                live.append(t)
            seen: list[np.ndarray | None] = [None, None]
            for slot, b in chosen:
                seen[slot] = _observe(t.posts[slot], b, odom, params, ekf)
            fresh[t.id] = seen
            t.frames.append(index)
            t.detections.append(j)
            t.missed = 0
            if t.confirmed_frame is None and len(t.frames) >= params.confirm_frames:
                t.confirmed_frame = index
            track_of.append(t.id)
        survivors = []
        for t in live:
            if t.id not in fresh:
                t.missed += 1
                if t.missed > params.max_missed:
                    self._done.append(t.frozen(rejected=t.confirmed_frame is None))
                    continue
            survivors.append(t)
        self._live = survivors
        estimates = []
        if odom is not None:
            for t in survivors:
                est = _update_ekf(t, odom, fresh.get(t.id), ekf)
                if est is not None:
                    estimates.append(est)
        frame = FrameTracks(index, stamp_ns, tuple(track_of), tuple(estimates), odom is not None)
        self._out.append(frame)
        self._prev_odom = odom
        self._index = index
        return frame

    def live_tracks(self) -> tuple[LiveTrack, ...]:
        """The live tracks after the last :meth:`update`."""
        out = []
        for t in self._live:
            now = bool(t.frames) and t.frames[-1] == self._index
            out.append(
                LiveTrack(
                    t.id,
                    t.confirmed_frame is not None,
                    (t.posts[0].bearing, t.posts[1].bearing),
                    t.detections[-1] if now else None,
                    t.ekf.pose if t.ekf is not None and t.ekf_odom is not None else None,
                )
            )
        return tuple(out)

    def result(self) -> TrackResult:
        """Every track so far (live ones as not rejected) and every frame's tracks."""
        tracks = self._done + [t.frozen(rejected=False) for t in self._live]
        return TrackResult(tuple(sorted(tracks, key=lambda t: t.id)), tuple(self._out))


def track_sequence(
    frames: Iterable[FrameInput],
    params: TrackerParams | None = None,
    ekf: EkfParams | None = None,
) -> TrackResult:
    """Track door hypotheses over ``frames`` (in time order) and run each track's EKF."""
    tracker = Tracker(params, ekf)
    for index, stamp_ns, odom, detections in frames:
        tracker.update(index, stamp_ns, odom, detections)
    return tracker.result()


def _update_ekf(
    t: _Live, odom: Pose2D, seen: list[np.ndarray | None] | None, params: EkfParams
) -> TrackEstimate | None:
    """Predict (eq. 3) to this frame, correct with z_t (eq. 7) when both posts were fresh."""
    if t.ekf is not None and t.ekf_odom is not None:
        t.ekf = t.ekf.predicted(odometry_increment(t.ekf_odom, odom))
    z = None
    if seen is not None and seen[0] is not None and seen[1] is not None:
        z = door_from_posts(seen[0], seen[1]).z
        t.ekf = DoorEkf.initial(z, params) if t.ekf is None else t.ekf.corrected(z)
    if t.ekf is None:
        return None
    t.ekf_odom = odom
    return TrackEstimate(t.id, t.ekf.pose, t.ekf.covariance, z)


def identity_switches(matches: Iterable[tuple[int, str, int]]) -> int:
    """Identity switches (CLEAR MOT): times a labelled door is matched to a different track
    than the last time it was matched. ``matches`` are (frame index, door id, track id)."""
    last: dict[str, int] = {}
    switches = 0
    for _, door, track in sorted(matches):
        if door in last and last[door] != track:
            switches += 1
        last[door] = track
    return switches
