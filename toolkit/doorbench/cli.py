"""The ``doorbench`` command: parse arguments, call the library, print. No logic of its own.

Each subcommand lives in ``doorbench.commands.<name>`` and provides ``HELP`` (one line),
``DESCRIPTION`` (the help text), ``add_arguments(parser)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from doorbench import __version__
from doorbench.errors import DoorbenchError

COMMANDS = ("inspect", "simulate", "detect", "eval", "bayes", "tune", "bench", "traverse")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="doorbench",
        description="Evaluate vision-based door detection (Posada et al., Lee et al.) offline "
        "on labelled MCAP recordings of omni frames, range scans and odometry.",
    )
    parser.add_argument("--version", action="version", version=f"doorbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        module = importlib.import_module(f"doorbench.commands.{name.replace('-', '_')}")
        p = sub.add_parser(
            name,
            help=module.HELP,
            description=module.DESCRIPTION,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except DoorbenchError as exc:
        print(f"doorbench {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"doorbench {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
