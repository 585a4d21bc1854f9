"""``doorbench inspect``: what a recording holds, whether it is damaged, and a contact sheet."""

from __future__ import annotations

import argparse
from pathlib import Path

from doorbench.argtypes import positive_int
from doorbench.camera.files import camera_yaml
from doorbench.data.arguments import add_recording_arguments, open_from_args
from doorbench.data.contact_sheet import save_contact_sheet
from doorbench.data.inspect import format_inspection, inspect
from doorbench.data.jsonl import write_labels

DESCRIPTION = """\
Describe an MCAP recording: every topic with its type, message count, duration, rate and
largest time gaps; label statistics (doors, patterns a-j, states, distractor classes); and
any damage (chunks failing their CRC, a truncated file, a missing summary, frames that do
not decode). Exit status 1 when the file is damaged, 2 when it cannot be read at all.

examples:
  doorbench inspect data/default.mcap
  doorbench inspect data/default.mcap --contact-sheet sheet.png --sheet-frames 12
  doorbench inspect run.mcap --image-topic /camera/omni/compressed --export-labels run.jsonl
  doorbench inspect run.mcap --export-camera cam.yaml
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_recording_arguments(parser)
    parser.add_argument(
        "--contact-sheet",
        type=Path,
        metavar="OUT.png",
        help="draw evenly spaced frames with their labels overlaid",
    )
    parser.add_argument(
        "--sheet-frames",
        type=positive_int,
        default=16,
        metavar="N",
        help="frames on the contact sheet (default 16)",
    )
    parser.add_argument(
        "--sheet-columns",
        type=positive_int,
        default=4,
        metavar="N",
        help="columns of the contact sheet (default 4)",
    )
    parser.add_argument(
        "--export-labels",
        type=Path,
        metavar="OUT.jsonl",
        help="write the recording's labels as JSON Lines",
    )
    parser.add_argument(
        "--export-camera",
        type=Path,
        metavar="OUT.yaml",
        help="write the recording's camera (intrinsics and rig) as a doorbench camera YAML",
    )
    parser.add_argument(
        "--no-decode",
        action="store_true",
        help="do not decode every image (faster; bad images go unnoticed)",
    )


def run(args: argparse.Namespace) -> int:
    recording = open_from_args(args)
    print(format_inspection(inspect(recording, decode=not args.no_decode)))
    if args.export_camera:
        args.export_camera.write_text(camera_yaml(recording.camera))
        print(f"camera: wrote {args.export_camera}")
    if args.export_labels:
        n = write_labels(args.export_labels, recording.labels())
        print(f"labels: wrote {n} records to {args.export_labels}")
    if args.contact_sheet:
        save_contact_sheet(
            recording, str(args.contact_sheet), args.sheet_frames, args.sheet_columns
        )
        print(f"contact sheet: {args.contact_sheet}")
    return 1 if recording.damage.damaged else 0
