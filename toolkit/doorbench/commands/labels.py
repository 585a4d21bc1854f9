"""``doorbench labels``: exchange labels with CVAT and Label Studio, and check them."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

DESCRIPTION = """\
  doorbench labels export REC LABELS.jsonl --format cvat --out annotations.xml [--images DIR]
  doorbench labels import REC annotations.xml --format cvat --out LABELS.jsonl
  doorbench labels check REC LABELS.jsonl

export/import: CVAT for images 1.1 XML (posts and lintel as polylines with attributes) or
Label Studio JSON (ends as keypoints; the matching labelling interface is written beside
the export as *.label-config.xml). Images are named {stamp_ns}.png; --images writes the
recording's labelled frames (or all, with --all-frames) under those names for a new task.
Import derives the bearings through the recording's camera and writes doorbench's JSON
Lines records (labels/README.md).

check: posts that are not radial, a door id whose bearing jumps between consecutive
labelled frames (after the odometry's turn), a frame labelled twice, a door id used twice
in a frame, records of no image of the recording. Exit status 1 if it finds any.
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from doorbench.data.arguments import add_recording_arguments

    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    for name, what in (
        ("export", "JSON Lines labels to CVAT XML or Label Studio JSON"),
        ("import", "CVAT XML or Label Studio JSON to JSON Lines labels"),
        ("check", "report inconsistencies in a JSON Lines label file"),
    ):
        p = sub.add_parser(name, help=what, description=what)
        add_recording_arguments(p)
        p.add_argument("source", type=Path, metavar="LABELS", help="the labels to read")
        if name != "check":
            p.add_argument("--format", choices=("cvat", "labelstudio"), required=True)
            p.add_argument("--out", type=Path, required=True, help="file to write")
        if name == "export":
            p.add_argument("--images", type=Path, metavar="DIR", help="write the frames here")
            p.add_argument("--all-frames", action="store_true", help="--images: every frame")


def _export(args: argparse.Namespace) -> int:
    import cv2

    from doorbench.data.arguments import open_from_args
    from doorbench.data.exchange.cvat import to_cvat
    from doorbench.data.exchange.labelstudio import LABEL_CONFIG, to_labelstudio
    from doorbench.data.hand_labels import read_hand_labels

    recording = open_from_args(args)
    camera = recording.camera
    frames = list(read_hand_labels(args.source).values())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if args.format == "cvat":
        args.out.write_text(to_cvat(frames, camera.width, camera.height), encoding="utf-8")
    else:
        tasks, dropped = to_labelstudio(frames, camera.width, camera.height)
        args.out.write_text(json.dumps(tasks, indent=1) + "\n", encoding="utf-8")
        config = args.out.with_suffix(".label-config.xml")
        config.write_text(LABEL_CONFIG, encoding="utf-8")
        print(f"labelling interface: {config}")
        if dropped:
            print(f"note: {dropped} door(s) with no part drawn are not in the export")
    print(f"{len(frames)} labelled frame(s) -> {args.out}")
    if args.images:
        args.images.mkdir(parents=True, exist_ok=True)
        stamps = {f.stamp_ns for f in frames}
        n = 0
        for frame in recording.frames():
            if args.all_frames or frame.stamp_ns in stamps:
                cv2.imwrite(str(args.images / f"{frame.stamp_ns}.png"), frame.image)
                n += 1
        print(f"{n} image(s) -> {args.images}")
    return 0


def _import(args: argparse.Namespace) -> int:
    from doorbench.data.arguments import open_from_args
    from doorbench.data.exchange.cvat import from_cvat
    from doorbench.data.exchange.labelstudio import from_labelstudio
    from doorbench.data.hand_labels import records_text
    from doorbench.errors import DoorbenchError

    recording = open_from_args(args)
    try:
        text = args.source.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DoorbenchError(f"{args.source}: cannot read ({exc})") from exc
    reader = from_cvat if args.format == "cvat" else from_labelstudio
    frames = reader(text, str(args.source))
    stamps = [f.stamp_ns for f in frames]
    if len(set(stamps)) != len(stamps):
        raise DoorbenchError(f"{args.source}: a frame is labelled twice (same stamp_ns)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(records_text(frames, recording.camera), encoding="utf-8")
    print(f"{len(frames)} labelled frame(s) -> {args.out}")
    return 0


def _check(args: argparse.Namespace) -> int:
    from doorbench.data.arguments import open_from_args
    from doorbench.data.label_check import check_labels

    recording = open_from_args(args)
    problems = check_labels(recording, args.source)
    for p in problems:
        print(p)
    print(f"{args.source}: {len(problems)} inconsistenc{'y' if len(problems) == 1 else 'ies'}")
    return 1 if problems else 0


def run(args: argparse.Namespace) -> int:
    from doorbench.errors import DoorbenchError

    if args.labels is not None:
        raise DoorbenchError(
            "give the label file as LABELS (the positional argument), not --labels"
        )
    return {"export": _export, "import": _import, "check": _check}[args.action](args)
