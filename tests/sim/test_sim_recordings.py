"""Recordings: determinism across workers, door-free worlds, two passes, default composition."""

from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from sim_worlds import corridor_world

from doorbench.camera import OmniCamera
from doorbench.data.reader import open_recording
from doorbench.records import DOOR_STATES, PATTERNS, POSADA_CLASSES, Pose2D
from doorbench.sim.labels import wall_areas
from doorbench.sim.odometry import OdometryParams, drift
from doorbench.sim.scenarios import variant_world
from doorbench.sim.scene import compile_scene
from doorbench.sim.simulate import default_labels, simulate
from doorbench.sim.world import default_world

SMALL = OmniCamera.fitted(128)


def test_one_and_two_workers_write_identical_bytes(tmp_path: Path) -> None:
    kw = dict(scenarios=("approach", "two-pass"), frames=12, seed=7, camera=SMALL, progress=False)
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    simulate(a, workers=1, **kw)  # type: ignore[arg-type]
    simulate(b, workers=2, **kw)  # type: ignore[arg-type]
    assert a.read_bytes() == b.read_bytes()
    simulate(tmp_path / "c.mcap", workers=1, **{**kw, "seed": 8})  # type: ignore[arg-type]
    assert (tmp_path / "c.mcap").read_bytes() != a.read_bytes()


def test_a_door_free_world_gives_no_door_labels(tmp_path: Path) -> None:
    world = corridor_world(length=8.0)
    out = tmp_path / "empty.mcap"
    simulate(
        out, world=world, scenarios=("corridor", "two-pass"), frames=8, camera=SMALL, progress=False
    )
    rec = open_recording(out)
    frames = list(rec.frames())
    assert len(frames) == len(rec) >= 8
    assert all(f.labels is not None and f.labels.doors == () for f in frames)
    passes = rec.areas()
    assert [a.pass_index for a in passes] == [0, 1]
    assert all(not area.is_door for p in passes for area in p.areas)
    assert all(
        f.scan is not None and f.odom is not None and f.ground_truth is not None for f in frames
    )


def test_two_passes_share_areas_and_open_doors_deepen() -> None:
    world = default_world()
    p0, p1 = (
        wall_areas(
            variant_world(world, v), compile_scene(variant_world(world, v)), 0, "two-pass", i
        )
        for i, v in enumerate(("closed", "opened"))
    )
    assert [a.id for a in p0.areas] == [a.id for a in p1.areas]
    doors0 = {a.id: a for a in p0.areas if a.is_door}
    for a in p1.areas:
        if not a.is_door:
            continue
        assert doors0[a.id].state == "closed"
        if a.door_id in world.two_pass_open:
            assert a.state == "open" and a.depth > doors0[a.id].depth + 0.5
        else:
            assert a.state == "closed" and a.depth == pytest.approx(doors0[a.id].depth, abs=1e-9)
    cases = [a for a in p0.areas if a.door_id and not a.is_door]
    assert cases and all(a.width <= 0.05 + 1e-9 for a in cases)  # Lee's door frames, < ~50 mm
    by_door = Counter(a.door_id for a in p0.areas if a.is_door)
    assert all(by_door[d.id] == d.leaves for d in world.doors)
    assert {a.frames for a in p0.areas if a.is_door} == {0, 1, 2}


def test_default_dataset_composition_from_its_labels() -> None:
    patterns: Counter[str] = Counter()
    states: Counter[str] = Counter()
    classes: Counter[str] = Counter()
    sequences, passes, n = set(), set(), 0
    world = default_world()
    inside, from_inside = 0, Counter[str]()
    room_of = {d.id: world.room_of(d.id) for d in world.doors}
    for shot, labels in default_labels():
        n += 1
        sequences.add(shot.sequence.split("-")[0])
        if shot.sequence == "two-pass":
            passes.add(labels.pass_index)
        patterns.update(d.pattern for d in labels.doors)
        states.update(d.state for d in labels.doors)
        classes.update(d.cls for d in labels.distractors)
        room = world.room_at(shot.pose.x, shot.pose.y)
        inside += room is not None
        for d in labels.doors:
            assert d.robot_inside == (room is not None and room_of[d.id] == room)
            from_inside.update([d.id] if d.robot_inside and d.detectable else [])
    assert n >= 1000
    assert sequences == {"corridor", "approach", "two", "inside", "cross"}
    assert inside >= 0.2 * n  # Posada §4: views from the corridor and from inside offices
    assert len(from_inside) >= 9 and sum(from_inside.values()) >= 200, from_inside
    assert passes == {0, 1}
    assert set(PATTERNS) <= set(patterns), patterns
    assert set(DOOR_STATES) <= set(states)
    assert set(POSADA_CLASSES) <= set(classes)


def test_odometry_drift_follows_the_motion_model_noise() -> None:
    """Straight steps: each rotation gets variance alpha2 trans^2 (Thrun Table 5.6), so the
    heading error after n steps has variance 2 n alpha2 trans^2."""
    truth = [Pose2D(0.1 * k, 0.0, 0.0) for k in range(41)]
    assert drift(truth, OdometryParams(alphas=(0, 0, 0, 0)), np.random.default_rng(0)) == truth
    a2 = 0.004
    params = OdometryParams(alphas=(0.0, a2, 0.0, 0.0))
    final = np.array([drift(truth, params, np.random.default_rng(s))[-1].theta for s in range(600)])
    want = 2 * 40 * a2 * 0.1**2
    assert np.var(final) == pytest.approx(want, rel=0.2)
    assert abs(np.mean(final)) < 3 * np.sqrt(want / 600)
