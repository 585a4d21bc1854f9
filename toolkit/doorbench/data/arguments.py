"""The command-line options of every command that reads a recording (labels, topics, pairing,
camera and rig files), one group so that ``inspect``, ``eval``, ``detect``, ``bayes``,
``tune`` and ``bench`` spell them the same way and each option does something: they all end
in one :class:`~doorbench.data.spec.RecordingSpec`."""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields
from pathlib import Path

from doorbench.camera import Camera, Rig
from doorbench.camera.files import assumed_warning, load_camera, load_rig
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
    add_camera_arguments(parser)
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
    rig = load_rig(args.rig) if args.rig is not None else None
    if args.camera is None:
        return None, rig
    camera, assumed = load_camera(args.camera, rig)
    warning = assumed_warning(args.camera, assumed)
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
    )


def open_from_args(args: argparse.Namespace) -> Recording:
    return spec_from_args(args).open()
