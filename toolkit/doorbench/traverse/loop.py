"""One episode in closed loop, frame by frame, at the camera's rate.

Each frame: render the true pose (:class:`doorbench.sim.render.Renderer`), JPEG it as the
recording keeps it, perceive (the detector of Posada §2 and the tracker with its EKFs of
§3.1; or the *oracle*: the true posts and the true robot pose in the door frame, from the
simulator's labels), command (:class:`~doorbench.traverse.controller.Controller`), move the
unicycle for one frame period and draw the wheel odometry's noisy increment
(:func:`doorbench.sim.odometry.drift_step`), then test the footprint for contact
(:class:`~doorbench.traverse.footprint.Footprint`). The range scan is taken only for the
open-state check, as Posada's sonar failsafe. Only what is needed is rendered: the oracle
of an episode not recorded renders just the frames it checks the door state on.

Every random draw comes from ``(seed, index, ...)``, so an episode is the same on any worker
and its recording is byte-identical.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from doorbench.camera import OmniCamera
from doorbench.detect.pipeline import detect
from doorbench.records import Detection, DoorLabel, FrameLabels, Pose2D, Scan, Segment
from doorbench.sim import rangefinder
from doorbench.sim.labels import Labeller
from doorbench.sim.odometry import drift_step
from doorbench.sim.render import Renderer
from doorbench.sim.scene import DoorGeometry, Scene
from doorbench.sim.world import World, luminance
from doorbench.track.motion import wrap
from doorbench.track.state import door_state
from doorbench.track.tracker import Tracker
from doorbench.traverse.controller import Controller, DoorView
from doorbench.traverse.episodes import PERSON, EpisodeSpec, gap
from doorbench.traverse.footprint import Footprint
from doorbench.traverse.params import Perception, TraverseParams
from doorbench.traverse.recording import EpisodeWriter

START_NS = 1_000_000_000
ORACLE_ID = 0
LOW_CONTRAST = 0.1  # case and wall luma closer than this: a low-contrast door (report only)


@dataclass(frozen=True)
class EpisodeResult:
    """How one episode went; the figures are computed from these (evaluate.traversal)."""

    index: int
    seed: int
    perception: str
    door_width: float
    door_leaves: int
    door_recess: float
    door_state: str
    door_side: str
    door_gap: float  # clear width the leaf leaves (m)
    low_contrast: bool
    person: bool
    start_distance: float  # m before the door centre
    start_offset: float  # m off the midline
    start_heading: float  # rad off the corridor direction
    expected: str  # 'pass' | 'refuse'
    outcome: str  # 'passed' | 'wrong-opening' | 'refused' | 'collision' | 'gave-up' | 'timeout'
    contact: str  # what the footprint touched ('' none), footprint.CONTACTS
    phase: str  # the controller's phase when the episode ended
    verdict: str  # the open-state check's ('' none)
    stop_offset: float  # true offset (m) along the wall from the door centre at the stop
    stop_error: float  # m between the followed door's estimated centre and the true one
    threshold_offset: float  # m off the door centre where the robot crosses the wall plane
    threshold_heading: float  # rad off the door's normal there
    min_clearance: float  # m, footprint to the nearer post during the traversal
    time_to_pass: float  # s from the start
    frames: int
    poses: tuple[tuple[float, float, float], ...]  # true pose of each frame, then the last
    phases: tuple[str, ...]
    commands: tuple[tuple[float, float], ...]  # (v, turn rate) per frame
    tracked: tuple[tuple[float, float], ...]  # bearings of the followed posts (NaN: none)
    recording: str  # the episode's MCAP, relative to the run's folder ('' none)
    cpu_seconds: float = field(default=0.0, compare=False, repr=False)

    @property
    def correct(self) -> bool:
        return (self.expected, self.outcome) in (("pass", "passed"), ("refuse", "refused"))


def unicycle(pose: Pose2D, v: float, w: float, dt: float) -> Pose2D:
    """The pose after driving ``v`` m/s and turning ``w`` rad/s for ``dt`` s (exact arc)."""
    th = pose.theta
    if abs(w) < 1e-9:
        return Pose2D(pose.x + v * dt * math.cos(th), pose.y + v * dt * math.sin(th), th)
    r = v / w
    th1 = th + w * dt
    return Pose2D(
        pose.x + r * (math.sin(th1) - math.sin(th)),
        pose.y - r * (math.cos(th1) - math.cos(th)),
        wrap(th1),
    )


class _Variant:
    """Renderer, labeller and footprint of one world variant (with or without the person)."""

    def __init__(self, world: World, door_id: str, camera: OmniCamera, p: TraverseParams):
        self.renderer = Renderer(world, camera, p.render)
        scene = self.renderer.scene
        self.labeller = Labeller(world, scene, camera, p.labels)
        self.geometry: DoorGeometry = next(g for g in scene.doors if g.door.id == door_id)
        self.footprint = Footprint(scene, p.robot, self.geometry)


def _wall(g: DoorGeometry, pose: Pose2D) -> tuple[float, float]:
    """(offset along the wall from the door centre, depth beyond the wall plane) of a point."""
    d = np.array([pose.x, pose.y]) - g.frame.origin
    return float(d @ g.frame.t - g.door.x), float(d @ g.frame.out)


class _Shot:
    """A frame's image, rendered when first asked for: the detector needs every frame, the
    oracle only the one of the open-state check (unless the episode is recorded)."""

    def __init__(self, renderer: Renderer, pose: Pose2D, seed: list[int], quality: int):
        self._args = renderer, pose, seed, quality
        self._jpeg: bytes | None = None
        self._image: np.ndarray | None = None

    @property
    def jpeg(self) -> bytes:
        if self._jpeg is None:
            renderer, pose, seed, quality = self._args
            raw = renderer.render(pose, np.random.default_rng(seed))
            self._jpeg = cv2.imencode(".jpg", raw, [cv2.IMWRITE_JPEG_QUALITY, quality])[1].tobytes()
        return self._jpeg

    @property
    def image(self) -> np.ndarray:
        """The frame as the recording has it (JPEG round trip)."""
        if self._image is None:
            buf = np.frombuffer(self.jpeg, np.uint8)
            self._image = np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR))
        return self._image


def _elevations(camera: OmniCamera, det: Detection) -> tuple[float, float] | None:
    if not all(det.post_present):
        return None
    tops = np.array([[s.u0, s.v0] for s in det.post_segment])
    if np.allclose(tops, 0.0):
        return None
    e = camera.elevation(tops)
    return float(e[0]), float(e[1])


def _detector_views(
    tracker: Tracker, detections: list[Detection], camera: OmniCamera
) -> list[DoorView]:
    views = []
    for t in tracker.live_tracks():
        if not t.confirmed:
            continue
        det = detections[t.detection] if t.detection is not None else None
        bearing = t.post_bearing
        if det is not None and all(det.post_present):
            bearing = det.post_bearing
        elevation = _elevations(camera, det) if det is not None else None
        views.append(DoorView(t.id, bearing, elevation, t.estimate, det))
    return views


def _oracle_view(label: DoorLabel | None, camera: OmniCamera) -> list[DoorView]:
    """The true door: its posts' bearings, their tops and the robot pose in the door frame."""
    if label is None:
        return []
    det = Detection(
        pattern="oracle",
        post_present=(True, True),
        post_bearing=label.post_bearing,
        post_segment=label.post_segment,
    )
    elevation = None
    if all(s != Segment() for s in label.post_segment):
        elevation = _elevations(camera, det)
    return [DoorView(ORACLE_ID, label.post_bearing, elevation, label.robot_in_door, det)]


def _target(labels: FrameLabels, door_id: str) -> DoorLabel | None:
    return next((d for d in labels.doors if d.id == door_id), None)


def _stop_error(view: DoorView | None, pose: Pose2D, g: DoorGeometry) -> float:
    """Distance (m) from the followed door's estimated centre (placed with the true pose) to
    the true centre of the target door: large when another door was followed."""
    if view is None or view.estimate is None:
        return math.nan
    e = view.estimate
    c, s = math.cos(e.theta), math.sin(e.theta)
    rel = (-(c * e.x + s * e.y), s * e.x - c * e.y)  # door centre, robot frame
    cw, sw = math.cos(pose.theta), math.sin(pose.theta)
    centre = np.array([pose.x + cw * rel[0] - sw * rel[1], pose.y + sw * rel[0] + cw * rel[1]])
    return float(np.hypot(*(centre - g.centre)))


def run_episode(
    spec: EpisodeSpec,
    params: TraverseParams,
    perception: Perception = "detector",
    camera: OmniCamera | None = None,
    out: Path | None = None,
    recording: str = "",
) -> EpisodeResult:
    """Run one episode; with ``out`` (a folder) its MCAP is written to ``out / recording``."""
    cpu = time.process_time()
    camera = OmniCamera() if camera is None else camera
    p = params
    dt = p.frame_period
    variants: dict[bool, _Variant] = {}

    def variant(x: float) -> _Variant:
        with_person = spec.world_at(x) is spec.world
        if with_person not in variants:
            variants[with_person] = _Variant(spec.world_at(x), spec.door_id, camera, p)
        return variants[with_person]

    tracker = Tracker(p.tracker, p.ekf)
    ctl = Controller(p, spec.door.side, phase=spec.start_phase)
    odom_rng = np.random.default_rng([spec.seed, spec.index, 1])
    pose, odom = spec.start, spec.start
    writer = EpisodeWriter.open(out / recording, camera, spec, p, perception) if out else None
    poses, phases, commands, tracked = [], [], [], []
    outcome, contact, stop_offset, stop_error = "", "", math.nan, math.nan
    thr_offset, thr_heading, clearance, passed_at = math.nan, math.nan, math.inf, math.nan
    timeout = int(round(p.passing.timeout_s / dt))
    max_frames = int(round((p.approach.give_up_m / p.approach.speed + 20.0) / dt)) + timeout
    traverse_frames = 0
    k = 0
    try:
        for k in range(max_frames):
            stamp = START_NS + int(round(k * dt * 1e9))
            v_now = variant(pose.x)
            shot = _Shot(v_now.renderer, pose, [spec.seed, spec.index, 2, k], p.jpeg_quality)
            labels = v_now.labeller.frame_labels(pose, f"traverse-{spec.index}")
            detections: list[Detection] = []
            if perception == "detector":
                detections = detect(shot.image, camera, p.detector)
                tracker.update(k, stamp, odom, detections)
                views = _detector_views(tracker, detections, camera)
            else:
                views = _oracle_view(_target(labels, spec.door_id), camera)
            scans: list[Scan] = []

            def check(
                det: Detection,
                scene: Scene = v_now.renderer.scene,
                at: tuple[Pose2D, int, _Shot] = (pose, stamp, shot),
                scans: list[Scan] = scans,
                k: int = k,
            ) -> str:
                """Posada §3.2: one image and a range scan (the failsafe) at the check."""
                rng = np.random.default_rng([spec.seed, spec.index, 3, k])
                scan = rangefinder.scan(scene, at[0], at[1], p.rangefinder, rng)
                scans.append(scan)
                return door_state(at[2].image, camera, det, scan, p.state)[0]

            phase = ctl.phase
            v, w = ctl.step(views, odom, check)
            if phase == "approach" and ctl.phase == "turn":
                stop_offset = _wall(v_now.geometry, pose)[0]
                followed = next((x for x in views if x.id == ctl.followed), None)
                stop_error = _stop_error(followed, pose, v_now.geometry)
            follow = next((x for x in views if x.id == ctl.followed), None)
            bearings = follow.post_bearing if follow is not None else (None, None)
            tracked.append(tuple(math.nan if b is None else float(b) for b in bearings))
            poses.append((pose.x, pose.y, pose.theta))
            phases.append(ctl.phase)
            commands.append((v, w))
            if writer is not None:
                writer.write(
                    stamp, shot.jpeg, labels, odom, pose, scans, (v, w), ctl, views,
                    detections if perception == "detector" else None,
                )  # fmt: skip
            if ctl.phase == "done":
                outcome = ctl.ended
                break
            after = unicycle(pose, v, w, dt)
            odom = drift_step(odom, pose, after, p.odometry, odom_rng)
            g = v_now.geometry
            before_w, after_w = _wall(g, pose)[1], _wall(g, after)[1]
            if ctl.phase == "traverse":
                traverse_frames += 1
                if before_w < 0.0 <= after_w:  # the centre crosses the wall plane
                    f = -before_w / (after_w - before_w)
                    s0, s1 = _wall(g, pose)[0], _wall(g, after)[0]
                    thr_offset = s0 + f * (s1 - s0)
                    facing = math.atan2(g.frame.out[1], g.frame.out[0])
                    thr_heading = wrap(pose.theta + f * wrap(after.theta - pose.theta) - facing)
            pose = after
            v_next = variant(pose.x)
            contact = v_next.footprint.contact(pose)
            if ctl.phase == "traverse":
                clearance = min(clearance, v_next.footprint.post_clearance(pose))
            if contact:
                outcome = "collision"
                break
            corners = np.asarray(v_next.footprint.polygon(pose).exterior.coords)[:4]
            depth = min(_wall(g, Pose2D(float(c[0]), float(c[1]), 0.0))[1] for c in corners)
            if ctl.phase == "traverse" and depth >= g.door.recess + p.passing.beyond_m:
                # through the door's own opening, not another one in the same wall
                if abs(thr_offset) <= g.door.width / 2:  # False when it never crossed
                    outcome, passed_at = "passed", (k + 1) * dt
                else:
                    outcome = "wrong-opening"
                break
            if traverse_frames > timeout:
                outcome = "timeout"
                break
        else:
            outcome = "timeout"
    finally:
        if writer is not None:
            writer.close()
    poses.append((pose.x, pose.y, pose.theta))
    door = spec.door
    return EpisodeResult(
        index=spec.index,
        seed=spec.seed,
        perception=perception,
        door_width=door.width,
        door_leaves=door.leaves,
        door_recess=door.recess,
        door_state=door.state,
        door_side=door.side,
        door_gap=gap(door),
        low_contrast=abs(luminance(door.case_colour) - luminance(spec.world.surfaces.wall))
        < LOW_CONTRAST,
        person=any(d.id == PERSON for d in spec.world.distractors),
        start_distance=door.x - spec.start.x,
        start_offset=spec.start.y,
        start_heading=spec.start.theta,
        expected=spec.expected,
        outcome=outcome,
        contact=contact,
        phase=ctl.phase,
        verdict=ctl.verdict,
        stop_offset=stop_offset,
        stop_error=stop_error,
        threshold_offset=thr_offset,
        threshold_heading=thr_heading,
        min_clearance=clearance if math.isfinite(clearance) else math.nan,
        time_to_pass=passed_at,
        frames=k + 1,
        poses=tuple(poses),
        phases=tuple(phases),
        commands=tuple(commands),
        tracked=tuple(tracked),  # type: ignore[arg-type]
        recording=recording if out else "",
        cpu_seconds=time.process_time() - cpu,
    )
