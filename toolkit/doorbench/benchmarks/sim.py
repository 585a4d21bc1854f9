"""Simulator speed: frames rendered per second on one core at 388x388 (the paper's size),
the renderer alone and with labels and the range scan, on the default world's corridor run;
then with labels and scan on each domain's example world (:mod:`doorbench.sim.domains`)."""

from __future__ import annotations

import time

import numpy as np

from doorbench.benchmarks import BenchRow
from doorbench.camera import OmniCamera
from doorbench.sim.domains import DOMAINS, example_world
from doorbench.sim.labels import Labeller
from doorbench.sim.rangefinder import RangeFinderParams, scan
from doorbench.sim.render import Renderer
from doorbench.sim.scenarios import ScenarioParams, corridor_runs
from doorbench.sim.world import World, default_world


def _times(world: World, frames: int) -> tuple[int, float, float]:
    """Frames of a corridor run, seconds rendering them, seconds labelling and scanning."""
    camera = OmniCamera()
    renderer = Renderer(world, camera)
    labeller = Labeller(world, renderer.scene, camera)
    poses = corridor_runs(world, frames, np.random.default_rng(0), ScenarioParams())[0].poses
    rng = np.random.default_rng(0)
    renderer.render(poses[0], rng)  # compile (numba cache) outside the timing
    labeller.frame_labels(poses[0], "bench")
    t0 = time.perf_counter()
    for pose in poses:
        renderer.render(pose, rng)
    t_render = time.perf_counter() - t0
    t0 = time.perf_counter()
    for i, pose in enumerate(poses):
        labeller.frame_labels(pose, "bench")
        scan(renderer.scene, pose, i, RangeFinderParams(), rng)
    return len(poses), t_render, time.perf_counter() - t0


def run(spec: object = None, frames: int = 200, **_: object) -> list[BenchRow]:
    """``spec`` (the recording) is not needed (the simulator makes its own frames)."""
    n, t_render, t_rest = _times(default_world(), frames)
    rows = [
        BenchRow("sim", "render 388x388, one core", n / t_render, "frames/s", f"{n} frames"),
        BenchRow(
            "sim",
            "render + labels + scan, one core",
            n / (t_render + t_rest),
            "frames/s",
            f"{n} frames",
        ),
        BenchRow("sim", "labels + scan share of the time", t_rest / (t_render + t_rest), "ratio"),
    ]
    for domain in DOMAINS:
        n, t_render, t_rest = _times(example_world(domain), frames)
        rows.append(
            BenchRow(
                "sim",
                f"{domain}: render + labels + scan, one core",
                n / (t_render + t_rest),
                "frames/s",
                f"{n} frames, {domain}-example.yaml",
            )
        )
    return rows
