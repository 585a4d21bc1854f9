"""The command-line options of every command that reads a recording (labels, topics, pairing,
frame rate, camera and rig files), one group so that ``inspect``, ``eval``, ``detect``,
``bayes``, ``tune`` and ``bench`` spell them the same way and each option does something:
they all end in one :class:`~doorbench.data.spec.RecordingSpec`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from doorbench.argtypes import non_negative_float, positive_float
from doorbench.camera import Camera, Rig
from doorbench.camera.files import assumed_warning, load_camera, load_rig
from doorbench.data.assembly import STAMP_POLICIES
from doorbench.data.reader import Recording
from doorbench.data.spec import RecordingSpec
from doorbench.data.streams import STREAMS
from doorbench.data.topics import CORE_NAMES, DEFAULT_TOPICS, Topics


def add_progress_argument(parser: argparse.ArgumentParser) -> None:
    """The one spelling of "no progress bars" (they are off by themselves anyway when
    stderr is not a terminal)."""
    parser.add_argument(
        "--no-progress", action="store_true", help="no progress bars (they are off by "
        "themselves when stderr is not a terminal)"
    )  # fmt: skip


def add_recording_arguments(parser: argparse.ArgumentParser, positional: bool = True) -> None:
    """The recording (positional unless ``positional`` is False) and how to read it."""
    if positional:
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
    parser.add_argument(
        "--rate",
        type=positive_float,
        metavar="HZ",
        help="frame rate of a folder of images or a video: frame i at i/HZ s (default: the "
        "file names' nanosecond stamps or stamps.csv; the video's own frame times)",
    )
    parser.add_argument(
        "--strict", action="store_true", help="exit with status 1 when the recording is "
        "damaged or frames were skipped (for CI); the results are written all the same"
    )  # fmt: skip
    parser.add_argument(
        "--on-stamp-conflict",
        choices=sorted(STAMP_POLICIES),
        default="skip",
        help="images whose stamps cannot all be right (two images with one stamp, a stamp "
        "going back in time): "
        + "; ".join(f"{k}: {v}" for k, v in STAMP_POLICIES.items())
        + " (default skip). An exact duplicate message is always counted once.",
    )
    add_camera_arguments(parser)
    add_label_tolerance(parser)
    add_progress_argument(parser)
    group = parser.add_argument_group("topic names (defaults: the simulator's)")
    for name in STREAMS:
        group.add_argument(
            f"--{name.replace('_', '-')}-topic",
            dest=f"topic_{name}",
            default=DEFAULT_TOPICS.of(name),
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
    core = {name: getattr(args, f"topic_{name}") for name in CORE_NAMES}
    extra = tuple(
        (name, getattr(args, f"topic_{name}"))
        for name in STREAMS
        if name not in CORE_NAMES and hasattr(args, f"topic_{name}")
    )
    return Topics(**core, extra=extra)


def add_camera_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--camera",
        metavar="FILE",
        help="camera calibration instead of the recording's: doorbench camera YAML, Kalibr "
        "camchain (FILE#cam1 picks a camera), OCamCalib calib_results.txt, OpenCV omnidir YAML",
    )
    parser.add_argument(
        "--rig",
        type=Path,
        metavar="FILE",
        help="rig YAML (a doorbench camera YAML or a file with only its 'rig' section): mount "
        "height, centre up/down, yaw, usable and blind radius, over the camera's",
    )


def camera_from_args(args: argparse.Namespace) -> tuple[Camera | None, Rig | None]:
    """The ``--camera`` file's camera on the ``--rig`` file's values (each assumed rig value
    named once on stderr), or no camera and the bare rig."""
    return camera_and_rig(args.camera, args.rig)


def camera_and_rig(
    camera_file: str | Path | None, rig_file: Path | None
) -> tuple[Camera | None, Rig | None]:
    """What :func:`camera_from_args` gives, from the two file names (a dataset file's too)."""
    rig = load_rig(rig_file) if rig_file is not None else None
    if camera_file is None:
        return None, rig
    camera, assumed = load_camera(camera_file, rig)
    warning = assumed_warning(camera_file, assumed)
    if warning:
        print(warning, file=sys.stderr)
    return camera, None


def spec_from_args(args: argparse.Namespace) -> RecordingSpec:
    camera, rig = camera_from_args(args)
    return RecordingSpec(
        path=args.recording,
        labels=args.labels,
        topics=topics_from_args(args),
        camera=camera,
        tolerance_s=args.tolerance,
        max_delay_s=args.max_delay,
        rig=rig,
        rate_hz=args.rate,
        label_tolerance_s=args.label_tolerance,
        on_stamp_conflict=args.on_stamp_conflict,
    )


def open_from_args(args: argparse.Namespace) -> Recording:
    return spec_from_args(args).open()
