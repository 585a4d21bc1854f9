"""Command-line options every command that reads a recording shares (labels, topics, tolerance),
so ``inspect``, ``eval``, ``detect`` ... spell them the same way."""

from __future__ import annotations

import argparse
from dataclasses import fields
from pathlib import Path

from doorbench.argtypes import non_negative_float
from doorbench.data.reader import Recording
from doorbench.data.spec import RecordingSpec
from doorbench.data.topics import DEFAULT_TOPICS, Topics


def add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recording", type=Path, metavar="REC.mcap", help="the recording")
    parser.add_argument(
        "--labels", type=Path, metavar="LABELS.jsonl", help="external labels (override in-file)"
    )
    parser.add_argument(
        "--tolerance",
        type=non_negative_float,
        default=0.05,
        metavar="S",
        help="max time between an image and its odometry/scan/ground truth (default 0.05 s)",
    )
    parser.add_argument(
        "--max-delay",
        type=non_negative_float,
        default=1.0,
        metavar="S",
        help="how late a message may be logged after its header stamp (default 1 s)",
    )
    add_label_tolerance(parser)
    group = parser.add_argument_group("topic names (defaults: the simulator's)")
    for f in fields(Topics):
        group.add_argument(
            f"--{f.name.replace('_', '-')}-topic",
            dest=f"topic_{f.name}",
            default=getattr(DEFAULT_TOPICS, f.name),
            metavar="TOPIC",
        )


def add_label_tolerance(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--label-tolerance",
        type=non_negative_float,
        default=None,
        metavar="S",
        help="max time between an external label's stamp and its image's "
        "(default half a frame period)",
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
        label_tolerance_s=args.label_tolerance,
    )


def open_from_args(args: argparse.Namespace) -> Recording:
    return spec_from_args(args).open()
