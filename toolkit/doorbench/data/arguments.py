"""Command-line options every command that reads a recording shares (labels, topics,
tolerance, frame rate), so ``inspect``, ``eval``, ``detect`` ... spell them the same way."""

from __future__ import annotations

import argparse
from pathlib import Path

from doorbench.data.reader import Recording
from doorbench.data.spec import RecordingSpec
from doorbench.data.streams import STREAMS
from doorbench.data.topics import CORE_NAMES, DEFAULT_TOPICS, Topics


def add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "recording",
        type=Path,
        metavar="REC",
        help="the recording: an MCAP file, a rosbag2 directory, a ROS 1 .bag, a folder of "
        "images or a video file",
    )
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
        "--rate",
        type=float,
        metavar="HZ",
        help="frame rate of a folder of images or a video: frame i at i/HZ s (default: the "
        "file names' nanosecond stamps or stamps.csv; the video's own frame times)",
    )
    group = parser.add_argument_group("topic names (defaults: the simulator's)")
    for name in STREAMS:
        group.add_argument(
            f"--{name.replace('_', '-')}-topic",
            dest=f"topic_{name}",
            default=DEFAULT_TOPICS.of(name),
            metavar="TOPIC",
        )


def topics_from_args(args: argparse.Namespace) -> Topics:
    core = {name: getattr(args, f"topic_{name}") for name in CORE_NAMES}
    extra = tuple(
        (name, getattr(args, f"topic_{name}"))
        for name in STREAMS
        if name not in CORE_NAMES and hasattr(args, f"topic_{name}")
    )
    return Topics(**core, extra=extra)


def spec_from_args(args: argparse.Namespace) -> RecordingSpec:
    return RecordingSpec(
        path=args.recording,
        labels=args.labels,
        topics=topics_from_args(args),
        tolerance_s=args.tolerance,
        max_delay_s=args.max_delay,
        rate_hz=args.rate,
    )


def open_from_args(args: argparse.Namespace) -> Recording:
    return spec_from_args(args).open()
