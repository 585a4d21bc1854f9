"""The closed-loop traversal report (``doorbench traverse``): rates, causes, clearances,
top views of every episode and, as Posada's Fig. 5 shows it, animations of a few episodes:
the omni view with the tracked posts beside the top view."""

from __future__ import annotations

import io
import math
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from doorbench.camera import Camera  # noqa: E402
from doorbench.data.reader import open_recording  # noqa: E402
from doorbench.evaluate.traversal import PAPER_TRAVERSALS, TraversalSummary  # noqa: E402
from doorbench.report.figures import DPI  # noqa: E402
from doorbench.report.section import Figure, Section, Table  # noqa: E402
from doorbench.sim.scene import compile_scene  # noqa: E402
from doorbench.traverse.episodes import EpisodeSpec  # noqa: E402
from doorbench.traverse.loop import EpisodeResult  # noqa: E402
from doorbench.traverse.params import TraverseParams  # noqa: E402

ANIMATIONS = 2  # episodes animated per perception
ANIMATION_STEP = 3  # every third frame (0.3 s at 10 Hz)
COLOURS = {"passed": "#1a9850", "refused": "#4575b4", "failed": "#d73027"}


@dataclass(frozen=True)
class PerceptionRun:
    """One perception's episodes: results, specs, summary, and where recordings are."""

    summary: TraversalSummary
    results: tuple[EpisodeResult, ...]
    specs: tuple[EpisodeSpec, ...]
    out: Path | None  # the run's folder (recordings relative to it)


def _png(fig: plt.Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _door_frame(spec: EpisodeSpec, poses: np.ndarray) -> np.ndarray:
    """(along the corridor from the door centre, depth beyond the wall plane) of poses:
    every episode drawn as if its door were on the left."""
    half = spec.world.corridor.width / 2
    side = 1.0 if spec.door.side == "left" else -1.0
    return np.column_stack([poses[:, 0] - spec.door.x, side * poses[:, 1] - half])


def _colour(r: EpisodeResult) -> str:
    return COLOURS["failed"] if not r.correct else COLOURS[r.outcome]


def trajectories_png(runs: Sequence[PerceptionRun]) -> bytes:
    """Top views of every episode in its door's frame, coloured by outcome."""
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 4.2), squeeze=False)
    for ax, run in zip(axes[0], runs, strict=True):
        for r, spec in zip(run.results, run.specs, strict=True):
            xy = _door_frame(spec, np.asarray(r.poses))
            ax.plot(xy[:, 0], xy[:, 1], color=_colour(r), lw=0.8, alpha=0.7)
            if r.outcome == "collision":
                ax.plot(xy[-1, 0], xy[-1, 1], "x", color=COLOURS["failed"], ms=5)
            w = spec.door.width / 2
            ax.plot([-w, -w], [0, spec.door.recess], color="0.3", lw=0.5, alpha=0.4)
            ax.plot([w, w], [0, spec.door.recess], color="0.3", lw=0.5, alpha=0.4)
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_title(f"{run.summary.perception}: success {run.summary.success}")
        ax.set_xlabel("along the corridor from the door centre (m)")
        ax.set_ylabel("beyond the door's wall plane (m)")
        ax.set_aspect("equal")
        for name, c in COLOURS.items():
            ax.plot([], [], color=c, label=name)
        ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    return _png(fig)


def margins_png(runs: Sequence[PerceptionRun], robot_width: float) -> bytes:
    """Clearance to the posts of passed episodes against the geometric margin."""
    fig, ax = plt.subplots(figsize=(5.2, 3.4))
    for run, marker in zip(runs, "os^", strict=False):
        t = run.summary.episodes
        p = t[t.outcome == "passed"]
        ax.scatter(p.door_width, p.min_clearance, s=12, marker=marker, label=run.summary.perception)
    widths = np.linspace(0.65, 1.85, 10)
    ax.plot(widths, (widths - robot_width) / 2, "k--", lw=0.8, label="(door - robot width) / 2")
    ax.set_xlabel("door width (m)")
    ax.set_ylabel("least clearance to a post (m)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _png(fig)


def _faces(spec: EpisodeSpec, params: TraverseParams) -> list[np.ndarray]:
    scene = compile_scene(spec.world)
    keep = (scene.z0 < params.robot.height) & (scene.z1 > params.robot.min_face)
    return [np.array([a, b]) for a, b in zip(scene.p0[keep], scene.p1[keep], strict=True)]


def animation_gif(
    result: EpisodeResult, spec: EpisodeSpec, recording: Path, params: TraverseParams
) -> bytes:
    """The omni view with the followed posts (orange) beside the top view, every
    :data:`ANIMATION_STEP`-th frame, as an animated GIF (Posada Fig. 5 B and C)."""
    rec = open_recording(recording)
    camera: Camera = rec.camera
    indices = list(range(0, result.frames, ANIMATION_STEP))
    images = {f.index: f.image for f in rec.frames(indices)}
    poses = np.asarray(result.poses)
    faces = _faces(spec, params)
    fig, (left, right) = plt.subplots(1, 2, figsize=(8.0, 4.0), dpi=60)
    fig.subplots_adjust(0.02, 0.08, 0.98, 0.92, 0.12)
    blank = np.zeros((camera.height, camera.width, 3), np.uint8)
    picture = left.imshow(blank)
    posts = [left.plot([], [], color="#ff8c00", lw=2)[0] for _ in range(2)]
    left.axis("off")
    for f in faces:
        right.plot(f[:, 0], f[:, 1], color="0.35", lw=0.8)
    trail = right.plot([], [], color=_colour(result), lw=1.2)[0]
    body = right.plot([], [], color="k", lw=1.0)[0]
    half = spec.world.corridor.width / 2
    right.set_xlim(spec.door.x - 2.5, spec.door.x + 2.0)
    right.set_ylim(-half - 1.8, half + 1.8)
    right.set_aspect("equal")
    right.set_title(f"episode {result.index}: {result.outcome}", fontsize=9)
    right.tick_params(labelsize=7)
    a, b = params.robot.length / 2, params.robot.width / 2
    corners = np.array([[a, b], [-a, b], [-a, -b], [a, -b], [a, b]])

    def draw(i: int) -> None:
        k = indices[i]
        img = images.get(k, blank)
        picture.set_data(img[..., ::-1] if img.ndim == 3 else np.dstack([img] * 3))
        for line, bearing in zip(posts, result.tracked[k], strict=True):
            if math.isfinite(bearing):
                ray = camera.pixel_of(np.array([bearing, bearing]), np.radians([-40.0, 40.0]))
                line.set_data(ray[:, 0], ray[:, 1])
            else:
                line.set_data([], [])
        left.set_title(f"t = {k * params.frame_period:.1f} s, {result.phases[k]}", fontsize=9)
        trail.set_data(poses[: k + 1, 0], poses[: k + 1, 1])
        x, y, th = poses[k]
        c, s = math.cos(th), math.sin(th)
        outline = corners @ np.array([[c, s], [-s, c]]) + (x, y)
        body.set_data(outline[:, 0], outline[:, 1])

    anim = FuncAnimation(fig, draw, frames=len(indices))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "episode.gif"
        anim.save(path, writer=PillowWriter(fps=round(1 / (params.frame_period * ANIMATION_STEP))))
        plt.close(fig)
        return path.read_bytes()


def _chosen(run: PerceptionRun) -> list[int]:
    """Episodes to animate: the first passed one with a person, the first passed, the first
    failure, the first refused (as many as :data:`ANIMATIONS`)."""
    picks: list[int] = []
    rules = (
        lambda r, s: r.outcome == "passed" and r.person,
        lambda r, s: r.outcome == "passed",
        lambda r, s: not r.correct,
        lambda r, s: r.outcome == "refused",
    )
    for rule in rules:
        for i, (r, s) in enumerate(zip(run.results, run.specs, strict=True)):
            if rule(r, s) and i not in picks and r.recording:
                picks.append(i)
                break
    return picks[:ANIMATIONS]


def _rates(runs: Sequence[PerceptionRun]) -> pd.DataFrame:
    rows = []
    for run in runs:
        s = run.summary
        rows.append(
            {
                "perception": s.perception,
                "episodes": len(s.episodes),
                "open doors passed": s.success.with_interval(),
                "closed/ajar doors refused": s.refused.with_interval(),
                "all correct": s.correct.with_interval(),
                "CPU s per episode": s.cpu_seconds / max(len(s.episodes), 1),
            }
        )
    k, n = PAPER_TRAVERSALS
    rows.append({"perception": "Posada §4", "episodes": n, "open doors passed": f"~{k}/~{n}"})
    return pd.DataFrame(rows)


def _causes(runs: Sequence[PerceptionRun]) -> pd.DataFrame:
    frames = []
    for run in runs:
        c = run.summary.causes.copy()
        c.insert(0, "perception", run.summary.perception)
        c["share of failures"] = c["share of failures"].map(str)
        frames.append(c)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _stats(runs: Sequence[PerceptionRun]) -> pd.DataFrame:
    frames = []
    for run in runs:
        st = run.summary.stats.copy()
        st.insert(0, "perception", run.summary.perception)
        m = run.summary.margin.to_numpy(float)
        frames.append(st)
        if m.size:
            frames.append(
                pd.DataFrame(
                    [
                        {
                            "perception": run.summary.perception,
                            "figure": "clearance - geometric margin",
                            "n": int(m.size),
                            "median": float(np.median(m)),
                            "p5": float(np.percentile(m, 5)),
                            "p95": float(np.percentile(m, 95)),
                            "min": float(m.min()),
                            "max": float(m.max()),
                        }
                    ]
                )
            )
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def traversal_sections(runs: Sequence[PerceptionRun], params: TraverseParams) -> list[Section]:
    """The report: one section of figures over the perceptions, one of animations."""
    intro = (
        "Posada §3-§4 in closed loop in the simulator: each frame is rendered at the pose the "
        "last command drove to; detector -> tracker and EKF (§3.1) -> approach, 90° turn, "
        "open-state check (texture, range scan as failsafe), visual-servo traversal (§3.2) -> "
        "unicycle with drifting wheel odometry. The oracle replaces the detector and the "
        "tracker by the true posts and the true robot pose in the door frame, to tell "
        "perception failures from control failures. Success: an open door passed (the whole "
        "footprint beyond the leaf plane); a closed or ajar door refused.",
        f"Robot: a Pioneer 3-DX footprint, {params.robot.length} x {params.robot.width} m; "
        f"camera at {1 / params.frame_period:g} Hz; servo forward velocity "
        f"{params.servo.forward_velocity} m/s, gains {params.servo.heading_gain} (heading), "
        f"{params.servo.symmetry_gain} (symmetry).",
        "Failure causes, the first stage that went wrong: missed door (no door stopped at), "
        "false door followed (the followed door's estimated centre over 0.6 m from the "
        "target's), open door refused / closed door attempted (the open-state check), EKF "
        f"off (the stop over {params.passing.ekf_off_m} m off the door centre and the "
        "traversal failed), collision with what was touched, servo oscillation (no pass "
        f"within {params.passing.timeout_s:g} s).",
    )
    tables = (
        Table(_rates(runs), "Outcomes with 95 % Wilson intervals"),
        Table(_causes(runs), "Failures by cause"),
        Table(
            _stats(runs),
            "Passed episodes: least clearance to a post (m), lateral offset (m) and heading "
            "error (deg) where the centre crosses the wall plane, time to pass (s)",
        ),
    )
    figures = (
        Figure(trajectories_png(runs), "Every episode's true path in its door's frame"),
        Figure(
            margins_png(runs, params.robot.width),
            "Least clearance to a post against the geometric margin",
        ),
    )
    animations = []
    for run in runs:
        if run.out is None:
            continue
        for i in _chosen(run):
            r = run.results[i]
            gif = animation_gif(r, run.specs[i], run.out / r.recording, params)
            animations.append(
                Figure(
                    gif,
                    f"{run.summary.perception}, episode {r.index} ({r.outcome}"
                    f"{', person in front' if r.person else ''}): omni view with the followed "
                    "posts, top view",
                    mime="image/gif",
                )
            )
    anim = Section(
        "traversal-animations",
        "Episodes as Posada's Fig. 5 shows them",
        figures=tuple(animations),
        skipped="" if animations else "no recordings were written",
    )
    return [
        Section("traversal", "Closed-loop traversal", intro, tables, figures, subsections=(anim,))
    ]
