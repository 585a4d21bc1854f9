"""``doorbench traverse``: Posada's whole task in closed loop, N seeded episodes, a report."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from doorbench.data.arguments import add_progress_argument
from doorbench.errors import DoorbenchError
from doorbench.evaluate.traversal import metrics, summarise
from doorbench.params import load_yaml, read_yaml, save_yaml
from doorbench.report.html import write_html
from doorbench.report.outputs import write_metrics
from doorbench.report.pdf import write_pdf
from doorbench.report.traversal import PerceptionRun, traversal_sections
from doorbench.traverse.episodes import draw_episode
from doorbench.traverse.params import PERCEPTIONS, TraverseParams
from doorbench.traverse.run import Execution, run_episodes
from doorbench.tune import tuning
from doorbench.tune.store import JsonlStore
from doorbench.tune.sweep import Execution as TuneExecution
from doorbench.tune.sweep import SearchSpace
from doorbench.tune.traversal import Episodes

DESCRIPTION = """\
Posada §3-§4 in closed loop: each frame is rendered at the pose the last command drove to;
the detector and the tracker with its EKF (§3.1) find the door, the robot drives along the
corridor until level with the door centre, turns 90°, checks the door is open (texture, range
scan as failsafe) and passes it by visual servoing on the tracked posts (§3.2). A Pioneer
3-DX footprint; contact with a post, leaf, wall or person ends the episode as a failure.

Episodes are drawn from --seed: single and double doors 0.7-1.8 m, flush and recessed, case
contrast, starts 1-3 m before the door with lateral offsets and headings, lighting, a person
in front of the door for part of the approach (Fig. 5 B), some doors closed or ajar (to be
refused). --perception oracle puts the true posts and pose in place of detector and
tracker, to tell perception failures from control ones; give both to compare them.
--params takes a YAML of TraverseParams (servo gains, approach, detector, ...; only the keys
that change).

Writes to --out: episodes/<perception>/episode-NNN.mcap (images, labels, odometry, true
pose, /cmd_vel Twist, /doors/tracks, /doors/detections; `doorbench eval` takes any of them),
episodes.csv, metrics.json, params.yaml, report.html, report.pdf.

With --space SPACE.yaml it searches instead (the search machinery of `doorbench tune`: YAML
of dotted TraverseParams names to domains, --method grid|random|optuna, resumable): each
configuration runs the --runs episodes of --seed with the first --perception, the objective
(--objective traverse_success: open doors passed; traverse_correct: all episodes right) is
maximised, and the best ones and the defaults are checked on the episodes of --holdout-seed.
Writes results.csv, best.yaml (takes --params) and results.jsonl (the store) to --out.

examples:
  doorbench traverse --runs 100 --out reports/traverse --workers 2
  doorbench traverse --runs 100 --perception oracle --out reports/traverse-oracle
  doorbench traverse --runs 20 --params gains.yaml --scheduler tcp://10.0.0.5:8786 --out t
  doorbench traverse --runs 30 --perception oracle --space gains-space.yaml --out t-gains
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", type=int, default=100, help="episodes (default 100)")
    p.add_argument("--seed", type=int, default=0, help="series of episodes (default 0)")
    p.add_argument(
        "--perception", nargs="+", choices=PERCEPTIONS, default=["detector"],
        help="detector (default), oracle, or both",
    )  # fmt: skip
    p.add_argument("--params", type=Path, help="TraverseParams YAML (only the keys that change)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--no-recordings", action="store_true", help="write no episode MCAPs")
    p.add_argument("--space", type=Path, help="search space YAML: tune instead (see above)")
    p.add_argument(
        "--objective", default="traverse_success", choices=("traverse_success", "traverse_correct")
    )
    p.add_argument("--method", choices=("grid", "random", "optuna"), default="grid")
    p.add_argument("--trials", type=int, default=20, help="configurations for random/optuna")
    p.add_argument(
        "--holdout-seed", type=int, help="series the best ones are checked on (default seed + 1)"
    )
    add_progress_argument(p)


def run(args: argparse.Namespace) -> int:
    if args.params is not None and not args.params.exists():
        raise DoorbenchError(f"{args.params}: no such parameters file")
    params = load_yaml(TraverseParams, args.params) if args.params else TraverseParams()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    if args.space is not None:
        return _tune(args, params, out)
    execution = Execution(args.workers, args.scheduler, not args.no_progress)
    start = time.perf_counter()
    specs = tuple(draw_episode(args.seed, i, params.episodes) for i in range(args.runs))
    runs, seconds = [], {}
    for perception in dict.fromkeys(args.perception):
        t0 = time.perf_counter()
        results = run_episodes(
            args.runs, args.seed, params, perception,
            None if args.no_recordings else out, execution,
        )  # fmt: skip
        seconds[perception] = time.perf_counter() - t0
        summary = summarise(results, params.passing, params.robot.width)
        summary.episodes.to_csv(out / f"episodes-{perception}.csv", index=False)
        runs.append(
            PerceptionRun(summary, tuple(results), specs, None if args.no_recordings else out)
        )
    save_yaml(params, out / "params.yaml")
    figures = {run.summary.perception: metrics(run.summary) for run in runs}
    t0 = time.perf_counter()
    write_metrics(  # before the report, so that no figure waits on a drawing
        out / "metrics.json",
        {
            "runs": args.runs,
            "seed": args.seed,
            "execution": execution.describe(),
            "perception": figures,
            "wall_seconds": dict(seconds),
        },
    )
    sections = traversal_sections(runs, params)
    meta = [
        ("episodes", f"{args.runs}, seed {args.seed}"),
        ("execution", execution.describe()),
        ("params", str(args.params) if args.params else "defaults"),
    ]
    title = "doorbench closed-loop traversal"
    write_html(out / "report.html", title, sections, meta)
    write_pdf(out / "report.pdf", title, sections, meta)
    seconds["report"] = time.perf_counter() - t0
    seconds["total"] = time.perf_counter() - start
    for run in runs:
        s = run.summary
        causes = ", ".join(f"{c.cause} {c.episodes}" for c in s.causes.itertuples()) or "none"
        print(
            f"{s.perception}: open doors passed {s.success.with_interval()}, closed/ajar "
            f"refused {s.refused.with_interval()}; failures: {causes}"
        )
    print(json.dumps({k: round(v, 1) for k, v in seconds.items()}), f"-> {out}")
    return 0


def _tune(args: argparse.Namespace, base: TraverseParams, out: Path) -> int:
    """``--space``: search TraverseParams on episodes (doorbench.tune.traversal)."""
    if not args.space.exists():
        raise DoorbenchError(f"{args.space}: no such search space file")
    if args.runs < 1:
        raise DoorbenchError(f"--runs: expected at least 1, got {args.runs}")
    space = SearchSpace.from_mapping(
        read_yaml(args.space, "the search space"), where=str(args.space), base=base
    )
    perception = args.perception[0]
    held_seed = args.seed + 1 if args.holdout_seed is None else args.holdout_seed
    store = JsonlStore(out / "results.jsonl")
    settings = tuning.TuneSettings(method=args.method, trials=args.trials, seed=args.seed)
    execution = TuneExecution(args.workers, args.scheduler, progress=not args.no_progress)
    objective = tuning.Objective.parse(args.objective)
    with store.locked():
        result = tuning.tune(
            space, objective, base, Episodes(args.seed, args.runs, perception), store,
            Episodes(held_seed, args.runs, perception), settings, execution,
        )  # fmt: skip
    result.table.to_csv(out / "results.csv", index=False)
    save_yaml(result.best, out / "best.yaml")
    base_hash = result.table.config[result.table.paper_default].iloc[0]
    for name, config in (("defaults", base_hash), ("best", result.best_hash)):
        train, held = result.score(config, "train"), result.score(config, "holdout")
        print(
            f"{name} ({config}): {objective.name} {train:.2f} on episodes of seed {args.seed}, "
            f"{held:.2f} on seed {held_seed} ({args.runs} {perception} episodes each)"
        )
    print(f"best parameters: {out / 'best.yaml'}; every configuration: {out / 'results.csv'}")
    return 0
