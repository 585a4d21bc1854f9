"""Simulator speed: frames rendered per second on one core at 388x388 (the paper's size),
the renderer alone and with labels and the range scan, on the default world's corridor run and
on its paths inside rooms (views from inside offices and paths across them); then with labels
and scan on a corridor run of each domain's example world (:mod:`doorbench.sim.domains`)."""

from __future__ import annotations

import time

import numpy as np

from doorbench.benchmarks import BenchRow
from doorbench.camera import OmniCamera
from doorbench.records import Pose2D
from doorbench.sim.domains import DOMAINS, example_world
from doorbench.sim.labels import Labeller
from doorbench.sim.rangefinder import RangeFinderParams, scan
from doorbench.sim.render import Renderer
from doorbench.sim.scenarios import ScenarioParams, corridor_runs, cross_runs, inside_runs
from doorbench.sim.world import World, default_world


def run(spec: object = None, frames: int = 200, **_: object) -> list[BenchRow]:
    """``spec`` (the recording) is not needed (the simulator makes its own frames)."""
    world = default_world()
    renderer, labeller = _tools(world)
    rng = np.random.default_rng(0)
    p = ScenarioParams()
    corridor = corridor_runs(world, frames, rng, p)[0].poses
    rooms = inside_runs(world, frames * 3 // 4, rng, p) + cross_runs(world, frames // 4, rng, p)
    _compile(renderer, labeller, corridor[0], rng)
    rows = []
    for where, poses in (("corridor", corridor), ("rooms", [q for r in rooms for q in r.poses])):
        t_render, t_rest = _time(renderer, labeller, poses, rng)
        n = len(poses)
        note = f"{n} frames, {where}"
        rows += [
            BenchRow("sim", f"render 388x388, one core, {where}", n / t_render, "frames/s", note),
            BenchRow(
                "sim",
                f"render + labels + scan, one core, {where}",
                n / (t_render + t_rest),
                "frames/s",
                note,
            ),
            BenchRow(
                "sim",
                f"labels + scan share of the time, {where}",
                t_rest / (t_render + t_rest),
                "ratio",
            ),
        ]
    for domain in DOMAINS:
        world = example_world(domain)
        renderer, labeller = _tools(world)
        rng = np.random.default_rng(0)
        poses = corridor_runs(world, frames, rng, p)[0].poses
        _compile(renderer, labeller, poses[0], rng)
        t_render, t_rest = _time(renderer, labeller, poses, rng)
        n = len(poses)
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


def _tools(world: World) -> tuple[Renderer, Labeller]:
    camera = OmniCamera()
    renderer = Renderer(world, camera)
    return renderer, Labeller(world, renderer.scene, camera)


def _compile(
    renderer: Renderer, labeller: Labeller, pose: Pose2D, rng: np.random.Generator
) -> None:
    """One frame outside the timing (numba's cache, the world's textures)."""
    renderer.render(pose, rng)
    labeller.frame_labels(pose, "bench")


def _time(
    renderer: Renderer,
    labeller: Labeller,
    poses: list[Pose2D] | tuple[Pose2D, ...],
    rng: np.random.Generator,
) -> tuple[float, float]:
    """Seconds rendering the poses, and seconds labelling and scanning them."""
    t0 = time.perf_counter()
    for pose in poses:
        renderer.render(pose, rng)
    t_render = time.perf_counter() - t0
    t0 = time.perf_counter()
    for i, pose in enumerate(poses):
        labeller.frame_labels(pose, "bench")
        scan(renderer.scene, pose, i, RangeFinderParams(), rng)
    return t_render, time.perf_counter() - t0
