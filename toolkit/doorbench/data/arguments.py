"""The command-line options of every command that reads a recording (labels, topics, pairing),
one group so that ``inspect``, ``eval``, ``detect``, ``bayes``, ``tune`` and ``bench`` spell
them the same way and each option does something: they all end in one
:class:`~doorbench.data.spec.RecordingSpec`."""

from __future__ import annotations

import argparse
from dataclasses import fields
from pathlib import Path

from doorbench.data.reader import Recording
from doorbench.data.spec import RecordingSpec
from doorbench.data.topics import DEFAULT_TOPICS, Topics


def add_recording_arguments(parser: argparse.ArgumentParser, positional: bool = True) -> None:
    """The recording (positional unless ``positional`` is False) and how to read it."""
    if positional:
        parser.add_argument("recording", type=Path, metavar="REC", help="the recording")
    parser.add_argument(
        "--labels", type=Path, metavar="LABELS.jsonl", help="external labels (override in-file)"
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=0.05,
        metavar="S",
        help="max time between an image and its odometry/scan/ground truth (default 0.05 s)",
    )
    parser.add_argument(
        "--max-delay",
        type=float,
        default=1.0,
        metavar="S",
        help="how late a message may be logged after its header stamp (default 1 s)",
    )
    parser.add_argument(
        "--strict", action="store_true", help="exit with status 1 when the recording is "
        "damaged or frames were skipped (for CI); the results are written all the same"
    )  # fmt: skip
    group = parser.add_argument_group("topic names (defaults: the simulator's)")
    for f in fields(Topics):
        group.add_argument(
            f"--{f.name.replace('_', '-')}-topic",
            dest=f"topic_{f.name}",
            default=getattr(DEFAULT_TOPICS, f.name),
            metavar="TOPIC",
        )


def topics_from_args(args: argparse.Namespace) -> Topics:
    return Topics(**{f.name: getattr(args, f"topic_{f.name}") for f in fields(Topics)})


def spec_from_args(args: argparse.Namespace) -> RecordingSpec:
    return RecordingSpec(
        path=args.recording,
        labels=args.labels,
        topics=topics_from_args(args),
        tolerance_s=args.tolerance,
        max_delay_s=args.max_delay,
    )


def open_from_args(args: argparse.Namespace) -> Recording:
    return spec_from_args(args).open()
