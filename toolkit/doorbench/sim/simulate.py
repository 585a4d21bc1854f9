"""Simulate labelled recordings: plan the runs, render frames in parallel, write in order.

Frame ``i`` is rendered from a generator seeded by ``(seed, i)`` and odometry is planned
before rendering, so the recording is byte-identical whatever the number of workers.
:func:`frames` yields the same frames in memory (for tests of other parts).
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml
from tqdm import tqdm

from doorbench.camera import Camera, OmniCamera
from doorbench.params import to_mapping
from doorbench.records import Frame, FrameLabels, Odometry, Scan
from doorbench.sim import rangefinder
from doorbench.sim.labels import Labeller, LabelParams, wall_areas
from doorbench.sim.odometry import OdometryParams
from doorbench.sim.rangefinder import RangeFinderParams
from doorbench.sim.render import Renderer, RenderParams
from doorbench.sim.scenarios import (
    SCENARIOS,
    Run,
    ScenarioParams,
    Shot,
    default_runs,
    plan,
    scenario_runs,
    variant_world,
)
from doorbench.sim.world import World, default_world, world_to_mapping
from doorbench.workers import leave_interrupts_to_parent

LABEL_SCHEMA = "3"  # 2: the confuser classes of real buildings; 3: robot_inside (issue #15)


@dataclass(frozen=True)
class SimParams:
    """All simulator stages' parameters."""

    render: RenderParams = field(default_factory=RenderParams)
    labels: LabelParams = field(default_factory=LabelParams)
    rangefinder: RangeFinderParams = field(default_factory=RangeFinderParams)
    odometry: OdometryParams = field(default_factory=OdometryParams)
    scenario: ScenarioParams = field(default_factory=ScenarioParams)
    jpeg_quality: int = 90  # the writer's JPEG quality (compression artefacts)


class _Stage:
    """Renderer, labeller and scene per world variant, built once per process."""

    def __init__(self, world: World, camera: Camera, params: SimParams, seed: int):
        self.world, self.camera, self.params, self.seed = world, camera, params, seed
        self._by_variant: dict[str, tuple[Renderer, Labeller]] = {}

    def tools(self, variant: str) -> tuple[Renderer, Labeller]:
        if variant not in self._by_variant:
            w = variant_world(self.world, variant)
            r = Renderer(w, self.camera, self.params.render)
            self._by_variant[variant] = (r, Labeller(w, r.scene, self.camera, self.params.labels))
        return self._by_variant[variant]

    def shoot(self, shot: Shot) -> tuple[np.ndarray, FrameLabels, Scan]:
        renderer, labeller = self.tools(shot.variant)
        rng = np.random.default_rng([self.seed, 2, shot.index])
        image = renderer.render(shot.pose, rng)
        labels = labeller.frame_labels(shot.pose, shot.sequence, shot.pass_index)
        scan = rangefinder.scan(
            renderer.scene, shot.pose, shot.stamp_ns, self.params.rangefinder, rng
        )
        return image, labels, scan


_STAGE: _Stage | None = None


def _init(world: World, camera: Camera, params: SimParams, seed: int) -> None:
    global _STAGE
    _STAGE = _Stage(world, camera, params, seed)


def _init_pool_worker(world: World, camera: Camera, params: SimParams, seed: int) -> None:
    leave_interrupts_to_parent()
    _init(world, camera, params, seed)


def _shoot(shot: Shot) -> tuple[np.ndarray, FrameLabels, Scan]:
    assert _STAGE is not None
    return _STAGE.shoot(shot)


def _frame(shot: Shot, result: tuple[np.ndarray, FrameLabels, Scan]) -> Frame:
    image, labels, scan = result
    return Frame(
        index=shot.index,
        stamp_ns=shot.stamp_ns,
        image=image,
        labels=labels,
        odom=Odometry(shot.stamp_ns, shot.odom),
        scan=scan,
        ground_truth=shot.pose,
    )


def _results(
    shots: Sequence[Shot], stage: _Stage, workers: int
) -> Iterator[tuple[np.ndarray, FrameLabels, Scan]]:
    if workers <= 1:
        yield from (stage.shoot(s) for s in shots)
        return
    with ProcessPoolExecutor(
        workers,
        initializer=_init_pool_worker,
        initargs=(stage.world, stage.camera, stage.params, stage.seed),
    ) as ex:
        yield from ex.map(_shoot, shots, chunksize=4)


def frames(
    world: World | None = None,
    scenario: str = "corridor",
    n: int = 20,
    seed: int = 0,
    camera: Camera | None = None,
    params: SimParams = SimParams(),
    jpeg: bool = True,
) -> Iterator[Frame]:
    """``n`` simulated frames of one scenario in memory, as a reader would return them
    (JPEG round trip at the writer's quality unless ``jpeg`` is false)."""
    world = default_world() if world is None else world
    camera = OmniCamera() if camera is None else camera
    shots = plan(
        world,
        scenario_runs(world, [scenario], n, seed, params.scenario),
        seed,
        params.odometry,
        params.scenario,
    )
    stage = _Stage(world, camera, params, seed)
    for shot in shots:
        frame = _frame(shot, stage.shoot(shot))
        if jpeg:
            buf = cv2.imencode(
                ".jpg", frame.image, [cv2.IMWRITE_JPEG_QUALITY, params.jpeg_quality]
            )[1]
            frame.image = np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR))
        yield frame


@dataclass(frozen=True)
class SimSummary:
    path: Path
    frames: int
    sequences: tuple[str, ...]
    counts: dict[str, int]


def simulate(
    out: str | Path,
    world: World | None = None,
    scenarios: Sequence[str] = SCENARIOS,
    frames: int | None = None,
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
    camera: Camera | None = None,
    params: SimParams = SimParams(),
    default: bool = False,
    domain: str = "",
) -> SimSummary:
    """Write a labelled recording to ``out``. ``default`` writes the embedded default dataset
    (default world, :func:`default_runs`, ~1500 frames; ``scenarios``/``frames`` ignored);
    ``domain`` names the kind of building the world is (:mod:`doorbench.sim.domains`)."""
    from doorbench.data.writer import RecordingWriter

    world = default_world() if world is None else world
    camera = OmniCamera() if camera is None else camera
    runs: list[Run] = (
        default_runs(world, seed, params.scenario)
        if default
        else scenario_runs(world, scenarios, frames, seed, params.scenario)
    )
    shots = plan(world, runs, seed, params.odometry, params.scenario)
    description = {
        "simulator": "doorbench.sim",
        "seed": str(seed),
        "world": world.name,
        "world_yaml": yaml.safe_dump(world_to_mapping(world), sort_keys=False),
        "scenarios": ",".join(dict.fromkeys(r.sequence for r in runs)),
        "frames": str(len(shots)),
        "label_schema": LABEL_SCHEMA,
        "params": json.dumps(to_mapping(params), sort_keys=True),
        "default_dataset": "true" if default else "false",
    }
    if domain:
        description["domain"] = domain
    stage = _Stage(world, camera, params, seed)
    first_of_pass: dict[int, Shot] = {}
    for s in shots:
        if s.sequence == "two-pass":
            first_of_pass.setdefault(s.pass_index, s)
    bar: Any = tqdm(
        total=len(shots),
        desc="simulate",
        unit="frame",
        file=None,
        disable=None if progress else True,  # None: off when stderr is no terminal
    )
    with RecordingWriter(out, camera, description, jpeg_quality=params.jpeg_quality) as writer:
        for shot, result in zip(shots, _results(shots, stage, workers), strict=True):
            first = first_of_pass.get(shot.pass_index)
            if first is not None and first.index == shot.index:
                w = variant_world(world, shot.variant)
                writer.write_areas(
                    wall_areas(
                        w,
                        stage.tools(shot.variant)[0].scene,
                        shot.stamp_ns,
                        shot.sequence,
                        shot.pass_index,
                    )
                )
            writer.write_frame(_frame(shot, result))
            bar.update(1)
        counts = dict(writer.counts)
    bar.close()
    return SimSummary(Path(out), len(shots), tuple(dict.fromkeys(r.sequence for r in runs)), counts)


def default_labels(
    seed: int = 0, params: SimParams = SimParams(), camera: Camera | None = None
) -> Iterator[tuple[Shot, FrameLabels]]:
    """The default dataset's labels without rendering a pixel (labels are pure geometry)."""
    world = default_world()
    stage = _Stage(world, OmniCamera() if camera is None else camera, params, seed)
    for shot in plan(
        world, default_runs(world, seed, params.scenario), seed, params.odometry, params.scenario
    ):
        labeller = stage.tools(shot.variant)[1]
        yield shot, labeller.frame_labels(shot.pose, shot.sequence, shot.pass_index)
