"""``doorbench camera``: check a rig on a recording's frame; fit a polynomial camera."""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2

from doorbench.camera import OmniCamera
from doorbench.camera.files import camera_yaml, ocamcalib_text
from doorbench.camera.scaramuzza import fitted_to
from doorbench.config import load
from doorbench.data.arguments import (
    add_camera_arguments,
    add_recording_arguments,
    camera_from_args,
    open_from_args,
)
from doorbench.detect.pipeline import DetectorParams
from doorbench.errors import DoorbenchError
from doorbench.report.camera_check import draw_camera_check

DESCRIPTION = """\
check: draw on one frame of the recording what the camera model and rig predict: the usable
ring, the blind disc, the horizon, where a 2.0 m lintel and the floor fall 1, 2 and 3 m
away, and the detector's lintel and post-top bands. If the rig is right, door tops lie near
the lintel curves and the walls' feet near the floor curves, inside the bands.

fit-scaramuzza: write a Scaramuzza (OCamCalib) polynomial camera that sees as the given one
does (default: doorbench's default Mei rig), e.g. to simulate through a polynomial model.
A .txt output is OCamCalib's calib_results.txt, anything else a doorbench camera YAML.

examples:
  doorbench camera check run.mcap --out check.png
  doorbench camera check run.mcap --camera calib_results.txt --rig rig.yaml --out check.png
  doorbench inspect run.mcap --export-camera cam.yaml
  doorbench camera fit-scaramuzza --out scaramuzza.txt
  doorbench simulate --camera scaramuzza.txt --rig cam.yaml --frames 300 --out poly.mcap
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="camera_command", metavar="SUBCOMMAND", required=True)
    check = sub.add_parser("check", help="draw the rig's predictions on a frame")
    add_recording_arguments(check)
    check.add_argument("--out", type=Path, required=True, help="image to write (PNG)")
    check.add_argument("--frame", type=int, default=0, help="frame index (default 0)")
    check.add_argument("--params", type=Path, help="composite parameters (its detector bands)")
    fit = sub.add_parser("fit-scaramuzza", help="fit the polynomial model to a camera")
    add_camera_arguments(fit)
    fit.add_argument("--out", type=Path, required=True, help=".txt (OCamCalib) or .yaml")
    fit.add_argument("--degree", type=int, default=4, help="DIRECT polynomial degree (4)")


def run(args: argparse.Namespace) -> int:
    if args.camera_command == "check":
        return _check(args)
    return _fit(args)


def _check(args: argparse.Namespace) -> int:
    recording = open_from_args(args)
    camera = recording.camera
    frame = next(recording.frames([args.frame]), None)
    if frame is None:
        raise DoorbenchError(
            f"--frame: {args.frame} is not a frame of {args.recording} (it has {len(recording)})"
        )
    if frame.image.shape[:2] != (camera.height, camera.width):
        raise DoorbenchError(
            f"{args.recording}: frames are {frame.image.shape[1]}x{frame.image.shape[0]}, the "
            f"camera {camera.width}x{camera.height}"
        )
    params = load(args.params).detector if args.params else DetectorParams()
    if not cv2.imwrite(str(args.out), draw_camera_check(frame.image, camera, params)):
        raise DoorbenchError(f"{args.out}: cannot write the image")
    print(f"wrote {args.out}: frame {args.frame}, {camera.describe()}")
    return 0


def _fit(args: argparse.Namespace) -> int:
    if args.degree < 2:
        raise DoorbenchError(f"--degree: expected at least 2, got {args.degree}")
    camera, rig = camera_from_args(args)
    base = OmniCamera() if camera is None else camera
    base = base if rig is None else base.with_rig(rig)
    poly = fitted_to(base, degree=args.degree)
    g = poly.pixel_grid()[poly.usable_mask()]
    err = float(abs(poly.ray_to_pixel(base.pixel_to_ray(g)) - g).max())
    text = ocamcalib_text(poly) if args.out.suffix == ".txt" else camera_yaml(poly)
    args.out.write_text(text)
    print(f"wrote {args.out}: {poly.describe()}; off the source camera by at most {err:.3f} px")
    return 0
