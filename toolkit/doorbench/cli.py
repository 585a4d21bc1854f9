"""The ``doorbench`` command: parse arguments, call the library, print. No logic of its own.

Each subcommand lives in ``doorbench.commands.<name>`` and provides ``DESCRIPTION`` (the
help text), ``add_arguments(parser)`` and ``run(args) -> int``; its one-line help is in
:data:`COMMANDS`. Only the command being run is imported, so ``doorbench --help`` and
``--version`` load nothing heavy.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

from doorbench import __version__
from doorbench.errors import DoorbenchError

COMMANDS = {
    "inspect": "describe a recording: topics, rates, gaps, labels, damage (exit 1 if damaged)",
    "simulate": "write a simulated labelled recording (omni frames, scans, odometry, door labels)",
    "detect": "run the omni door detector: Fig. 2 stage panels of a frame, or detections of a "
    "recording",
    "eval": "evaluate door detection on a labelled recording; write HTML and PDF reports",
    "bayes": "Lee et al.'s Bayesian door/wall classifier: p(door) and entropy before/after doors "
    "open",
    "tune": "tune thresholds (grid, random, Optuna) and sweep the papers' choices",
    "bench": "measure speed: simulator, detector stages, evaluation, tuning",
    "compare": "report folders side by side, with paired bootstrap intervals of differences",
    "camera": "check a recording's camera and rig: draw the rings, bands and horizon on a frame",
    "label": "label a recording in the browser: accept, adjust or draw doors, saved at once to "
    "JSONL",
    "labels": "labels: import/export CVAT XML and Label Studio JSON, check a label file",
    "traverse": "Posada's whole task in closed loop in the simulator: detect, localise, "
    "approach and pass doors",
}


def command_module(name: str) -> ModuleType:
    """The module of command ``name``, imported now (and only it)."""
    match name:
        case "inspect":
            from doorbench.commands import inspect

            return inspect
        case "simulate":
            from doorbench.commands import simulate

            return simulate
        case "detect":
            from doorbench.commands import detect

            return detect
        case "eval":
            from doorbench.commands import eval

            return eval
        case "bayes":
            from doorbench.commands import bayes

            return bayes
        case "tune":
            from doorbench.commands import tune

            return tune
        case "bench":
            from doorbench.commands import bench

            return bench
        case "compare":
            from doorbench.commands import compare

            return compare
        case "camera":
            from doorbench.commands import camera

            return camera
        case "label":
            from doorbench.commands import label

            return label
        case "labels":
            from doorbench.commands import labels

            return labels
        case "traverse":
            from doorbench.commands import traverse

            return traverse
    raise KeyError(name)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser; given ``argv``, only the command named in it gets its options, so only
    its module is imported (None: every command's, for a caller that parses later)."""
    parser = argparse.ArgumentParser(
        prog="doorbench",
        description="Evaluate vision-based door detection (Posada et al., Lee et al.) offline "
        "on labelled recordings of omni frames, range scans and odometry.",
    )
    parser.add_argument("--version", action="version", version=f"doorbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    chosen = None if argv is None else next((a for a in argv if not a.startswith("-")), "")
    for name, help_text in COMMANDS.items():
        if chosen is not None and name != chosen:
            sub.add_parser(name, help=help_text)
            continue
        module = command_module(name)
        p = sub.add_parser(
            name,
            help=help_text,
            description=module.DESCRIPTION,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


COMPILED = ("detect", "eval", "simulate", "bayes", "tune", "bench", "label", "camera")


def say_if_compiling(command: str) -> None:
    """A first run after a plain ``pip install`` compiles the numba kernels (``make install``
    does it ahead): say so once, rather than sit at 0 % for a minute."""
    cache = Path(__file__).parent / "detect" / "__pycache__"
    if command in COMPILED and not any(cache.glob("*.nbi")):
        print(
            f"doorbench {command}: compiling the detector's kernels, once (a minute or two); "
            "later runs reuse them",
            file=sys.stderr,
        )


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(argv).parse_args(argv)
    say_if_compiling(args.command)
    try:
        return int(args._run(args) or 0)
    except DoorbenchError as exc:
        print(f"doorbench {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"doorbench {args.command}: interrupted", file=sys.stderr)
        return 130
    except SystemError as exc:  # Ctrl-C inside a compiled (numba) kernel surfaces as this
        if isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            print(f"doorbench {args.command}: interrupted", file=sys.stderr)
            return 130
        raise


def entry() -> None:
    """The ``doorbench`` command. After Ctrl-C it leaves at once with status 130: the
    interpreter's own clean-up (joining worker pools) would take a second Ctrl-C as a
    crash, exit by the signal, and print a traceback."""
    code = main()
    if code == 130:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":
    entry()
