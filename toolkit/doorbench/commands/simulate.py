"""``doorbench simulate``: write a simulated, labelled recording (or the default dataset)."""

from __future__ import annotations

import argparse
from pathlib import Path

from doorbench.argtypes import non_negative_int, positive_int
from doorbench.camera import Camera, OmniCamera
from doorbench.data.arguments import add_camera_arguments, add_progress_argument, camera_from_args
from doorbench.errors import DoorbenchError
from doorbench.sim.domains import DOMAINS, domain_world
from doorbench.sim.rangefinder import RangeFinderParams
from doorbench.sim.scenarios import SCENARIOS
from doorbench.sim.simulate import SimParams, simulate
from doorbench.sim.suite import SUITE_FILE, write_suite
from doorbench.sim.world import World, default_world, load_world, random_world

DESCRIPTION = """\
Render an office floor (a corridor and the rooms off it) with the omni camera, a range
finder and drifting wheel odometry, and write a labelled MCAP recording. Labels come from
the world's geometry: post bearings and image segments, the lintel, visible parts, the
expected pattern a-j, door state, occlusion, the robot pose in the door frame, whether the
robot is inside the door's room, distractors; and per pass of a two-pass run
the wall areas with door/wall truth.

Scenarios: corridor (midline run), approach (Posada: drive, stop level with the door, turn
90 deg), two-pass (Lee: all doors closed, then some opened), inside (views from inside
offices: stand in the room, turn, drive towards the door), cross (from the corridor into a
room through an open door, across it and back out). --default writes the embedded default
dataset (default world: ~1100 frames of corridor, approach and two-pass, plus ~400 inside
and cross frames; more than a fifth of all frames inside offices).

examples:
  doorbench simulate --default --out data/default.mcap --workers 2
  doorbench simulate --world my.yaml --scenario approach --frames 200 --out approach.mcap
  doorbench simulate --random-world 5 --scenario corridor two-pass --out random5.mcap
  doorbench simulate --camera calib_results.txt --rig rig.yaml --frames 300 --out mine.mcap
  doorbench simulate --domain home --seed 3 --frames 200 --out home3.mcap
  doorbench simulate --suite data/suite --workers 2     (then: doorbench eval data/suite/suite.yaml)

--domain draws a world of a kind of building (office: glass fronts with mullions; home: a
hallway with a low ceiling, wooden doors, furniture, a rug, windows by the doors; lab: wide
double doors, handrails, signs, trolleys) from --random-world SEED, else from --seed.
--suite DIR writes a held-out suite: --suite-seeds recordings per domain (seeds from 1000),
alternating rigs, --frames each (default 150), and DIR/suite.yaml, the dataset file that
`doorbench eval` reads and that gives the per-domain table.

--camera renders through any camera model doorbench reads (Mei, Scaramuzza, double sphere,
EUCM; see `doorbench camera --help`), --rig sets the mount height, centre up or down, yaw and
radii; the labels are projected through the same camera.
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, help="MCAP file to write")
    p.add_argument(
        "--suite", type=Path, metavar="DIR", help="write the held-out suite into DIR instead"
    )
    p.add_argument(
        "--suite-seeds", type=positive_int, default=2, help="recordings per domain (default 2)"
    )
    p.add_argument("--domain", choices=DOMAINS, help="a random world of this kind of building")
    p.add_argument("--world", type=Path, help="world YAML (default: the packaged office floor)")
    p.add_argument(
        "--random-world", type=non_negative_int, metavar="SEED", help="a random world from SEED"
    )
    p.add_argument(
        "--scenario",
        nargs="+",
        choices=SCENARIOS,
        default=list(SCENARIOS),
        help="scenarios to run (default: all)",
    )
    p.add_argument("--frames", type=positive_int, help="frames in all (default: ~0.1 m apart)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--workers", type=positive_int, default=1, help="rendering processes (default 1)"
    )
    p.add_argument(
        "--size", type=positive_int, help="image width = height in px, the default rig scaled (388)"
    )
    add_camera_arguments(p)
    add_progress_argument(p)
    p.add_argument(
        "--range-finder",
        choices=("laser", "sonar"),
        default="laser",
        help="laser (720 beams, default) or a ring of 16 sonars (Lee §4.1)",
    )
    p.add_argument("--jpeg-quality", type=int, default=90, help="JPEG quality 1-100 (default 90)")
    p.add_argument("--default", action="store_true", help="write the embedded default dataset")


def _camera(args: argparse.Namespace) -> Camera:
    """--camera (on --rig), else the default rig (scaled by --size, on --rig)."""
    if args.size is not None and args.camera is not None:
        raise DoorbenchError("--size and --camera: choose one (the camera file has its size)")
    if args.size is not None and args.size < 32:
        raise DoorbenchError(f"--size: expected at least 32 px, got {args.size}")
    camera, rig = camera_from_args(args)
    if camera is not None:
        return camera
    base = OmniCamera() if args.size in (None, 388) else OmniCamera.fitted(args.size)
    return base if rig is None else base.with_rig(rig)


def _world(args: argparse.Namespace) -> World:
    if args.world and (args.random_world is not None or args.domain):
        raise DoorbenchError("--world and --random-world/--domain: choose one")
    if args.domain:
        seed = args.seed if args.random_world is None else args.random_world
        return domain_world(args.domain, seed)
    if args.world:
        return load_world(args.world)
    return random_world(args.random_world) if args.random_world is not None else default_world()


def _suite(args: argparse.Namespace, params: SimParams) -> int:
    given = [o for o, v in (("--out", args.out), ("--world", args.world), ("--domain",
             args.domain), ("--random-world", args.random_world), ("--camera", args.camera),
             ("--rig", args.rig), ("--size", args.size), ("--default", args.default or None))
             if v is not None]  # fmt: skip
    if given:
        raise DoorbenchError(f"--suite: it chooses its own worlds, rigs and files; drop {given[0]}")
    written = write_suite(
        args.suite,
        seeds=args.suite_seeds,
        frames=args.frames or 150,
        workers=args.workers,
        progress=not args.no_progress,
        params=params,
    )
    for r in written:
        print(f"wrote {r.path}: {r.frames} frames ({r.domain}, seed {r.seed}, rig {r.rig})")
    print(f"wrote {args.suite / SUITE_FILE}: {len(written)} recordings")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.frames is not None and args.frames < 1:
        raise DoorbenchError(f"--frames: expected a positive number, got {args.frames}")
    if not 1 <= args.jpeg_quality <= 100:
        raise DoorbenchError(f"--jpeg-quality: expected 1..100, got {args.jpeg_quality}")
    ranges = RangeFinderParams.sonar_ring() if args.range_finder == "sonar" else RangeFinderParams()
    params = SimParams(rangefinder=ranges, jpeg_quality=args.jpeg_quality)
    if args.suite is not None:
        return _suite(args, params)
    if args.out is None:
        raise DoorbenchError("--out FILE (or --suite DIR): where to write")
    world = _world(args)
    camera = _camera(args)
    summary = simulate(
        args.out,
        world=world,
        scenarios=args.scenario,
        frames=args.frames,
        seed=args.seed,
        workers=args.workers,
        progress=not args.no_progress,
        camera=camera,
        params=params,
        default=args.default,
        domain=args.domain or "",
    )
    print(
        f"wrote {summary.path}: {summary.frames} frames, sequences {', '.join(summary.sequences)}"
    )
    return 0
