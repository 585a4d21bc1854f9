"""``doorbench detect``: run the omni door detector (Posada §2) on a recording."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import yaml
from tqdm import tqdm

from doorbench.argtypes import non_negative_int
from doorbench.data.arguments import add_recording_arguments, open_from_args
from doorbench.data.writer import RecordingWriter
from doorbench.detect.pipeline import DetectorParams, detect, run_stages
from doorbench.detect.registry import LINE_EXTRACTORS
from doorbench.errors import DoorbenchError
from doorbench.params import to_mapping
from doorbench.records import Detection

DESCRIPTION = """\
Run the single-frame door detector of Posada et al. §2 (image processing, edge linking,
line processing, door-frame patterns a-h) on the frames of a recording.

  --stages OUT.png   draws the panels of the paper's Fig. 2 for the frame --frame N
                     (original, edges, linked contours, segments, classified, selected,
                     merged, double lines, detected doors)
  --out RESULTS.mcap writes doorbench_msgs/DoorDetections and foxglove_msgs/ImageAnnotations
                     overlays stamped like their images (with the images, unless
                     --no-images), to scrub through in Foxglove

Without either, prints the detections of frame --frame N. Parameters come from the
composite YAML (--params, its `detector:` part); --extractor picks the line stage: the
paper's split segmentation, or the LSD / probabilistic Hough baselines.

examples:
  doorbench detect data/default.mcap --frame 120 --stages fig2.png
  doorbench detect data/default.mcap --out reports/detections.mcap
  doorbench detect data/default.mcap --extractor hough --out reports/hough.mcap
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_recording_arguments(parser)
    parser.add_argument(
        "--frame", type=non_negative_int, default=0, metavar="N", help="frame index (default 0)"
    )
    parser.add_argument("--stages", type=Path, metavar="OUT.png", help="draw Fig. 2 for --frame")
    parser.add_argument("--out", type=Path, metavar="RESULTS.mcap", help="detect on every frame")
    parser.add_argument("--params", type=Path, metavar="PARAMS.yaml", help="composite parameters")
    parser.add_argument(
        "--extractor", choices=tuple(LINE_EXTRACTORS), help="line extractor (the registered ones)"
    )
    parser.add_argument("--no-images", action="store_true", help="--out without copying the images")


def _params(args: argparse.Namespace) -> DetectorParams:
    if args.params:
        from doorbench.config import load

        params = load(args.params).detector
    else:
        params = DetectorParams()
    if args.extractor:
        params = dataclasses.replace(params, extractor=args.extractor)
    return params


def _describe(d: Detection) -> str:
    posts = ", ".join(
        f"post{k} {'D' if d.post_double[k] else 'S'} {d.post_bearing[k]:+.4f} rad"
        if d.post_present[k]
        else f"post{k} (at lintel end) {d.post_bearing[k]:+.4f} rad"
        for k in range(2)
    )
    lintel = f", lintel {'D' if d.lintel_double else 'S'}" if d.has_lintel else ""
    return f"  pattern {d.pattern}: {posts}{lintel}, score {d.score:.2f}"


def run(args: argparse.Namespace) -> int:
    recording = open_from_args(args)
    camera = recording.camera
    params = _params(args)
    if args.stages or not args.out:
        if not 0 <= args.frame < len(recording):
            raise DoorbenchError(
                f"{args.recording}: --frame {args.frame} is out of range "
                f"(the recording has {len(recording)} frames)"
            )
        frames = list(recording.frames([args.frame]))
        if not frames:
            raise DoorbenchError(f"{args.recording}: frame {args.frame} could not be read")
        stages = run_stages(frames[0].image, camera, params)
        print(f"frame {args.frame}: {len(stages.matches)} door(s), extractor {params.extractor}")
        for m in stages.matches:
            print(_describe(m.detection))
        if args.stages:
            from doorbench.report.detect_stages import stages_figure

            title = f"{args.recording.name} frame {args.frame} ({params.extractor})"
            args.stages.parent.mkdir(parents=True, exist_ok=True)
            args.stages.write_bytes(stages_figure(stages, title))
            print(f"stages: {args.stages}")
    if args.out:
        if args.out.resolve() == args.recording.resolve():
            raise DoorbenchError(f"{args.out}: --out must not overwrite the input recording")
        description = {
            "source": str(args.recording),
            "detector": f"posada-{params.extractor}",
            "detector_params": yaml.safe_dump(to_mapping(params), sort_keys=True),
        }
        doors = frames_done = 0
        with RecordingWriter(args.out, camera, description) as writer:
            for frame in tqdm(
                recording.frames(), total=len(recording), unit="frame", file=sys.stderr,
                disable=True if args.no_progress else None,
            ):
                detections = detect(frame.image, camera, params)
                if not args.no_images:
                    writer.write_image(frame.stamp_ns, frame.image)
                writer.write_detections(frame.stamp_ns, detections, f"posada-{params.extractor}")
                writer.write_annotations(frame.stamp_ns, detections, frame.labels)
                doors += len(detections)
                frames_done += 1
        skipped = len(recording.skipped)
        note = f", {skipped} frame(s) skipped (see doorbench inspect)" if skipped else ""
        print(f"detections: {doors} door(s) in {frames_done} frame(s){note} -> {args.out}")
    if recording.damage.damaged:
        print(f"damage: {'; '.join(recording.damage.lines()[:3])}", file=sys.stderr)
    return 1 if args.strict and recording.damage.damaged else 0
