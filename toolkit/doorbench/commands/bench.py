"""``doorbench bench``: speed figures of every part, measured side by side in one run."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from doorbench.argtypes import positive_int
from doorbench.benchmarks import BenchRow, data, detect, evaluate, memory, sim, tune
from doorbench.data.arguments import add_recording_arguments, spec_from_args
from doorbench.errors import DoorbenchError

DESCRIPTION = """\
Measure the speed of each part of doorbench in one run, on the given recording
(388x388 frames of the default dataset by default), and print figures and ratios.
The machines are shared and noisy: compare figures of one run, not across runs.

examples:
  doorbench bench data/default.mcap --only detect
  doorbench bench data/default.mcap --only tune --frames 1000 --sweep-configs 1000
  doorbench bench data/default.mcap --only memory --frames 1000   # eval on 1k and 10k frames
"""

PARTS: dict[str, Callable[..., list[BenchRow]]] = {
    "data": data.run,
    "sim": sim.run,
    "detect": detect.run,
    "evaluate": evaluate.run,
    "tune": tune.run,
    "memory": memory.run,
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_recording_arguments(p)
    p.add_argument(
        "--only", choices=tuple(PARTS), action="append", help="measure only this part (repeatable)"
    )
    p.add_argument(
        "--frames", type=positive_int, default=200, help="frames to measure on (default 200)"
    )
    p.add_argument(
        "--sweep-configs",
        type=positive_int,
        default=40,
        help="configurations of the tuning part's real sweep (default 40; 1000 with "
        "--frames 1000 measures the tuning goal itself, about 5 min)",
    )


def format_rows(rows: list[BenchRow]) -> str:
    width = max((len(r.what) for r in rows), default=10)
    lines = []
    group = None
    for r in rows:
        if r.group != group:
            group = r.group
            lines.append(f"\n[{group}]")
        note = f"  ({r.note})" if r.note else ""
        lines.append(f"  {r.what:<{width}}  {r.value:>10.3f} {r.unit}{note}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if not args.recording.exists():
        raise DoorbenchError(f"{args.recording}: no such recording")
    spec = spec_from_args(args)
    for part in args.only or PARTS:
        kw = {"sweep_configs": args.sweep_configs} if part == "tune" else {}
        print(format_rows(PARTS[part](spec, frames=args.frames, **kw)), flush=True)
    return 0
