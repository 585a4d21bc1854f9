"""A small labelled recording built by the tests: a robot driving past one door.

The door is a dark case (posts and lintel, 6 cm wide, so each part shows two edges) on a
light wall 1.2 m to the robot's left; the robot drives along x with true odometry. Labels
(post bearings, distance, the robot pose in the door frame) come from this geometry, not
from any detector.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from doorbench.camera import OmniCamera
from doorbench.data.writer import RecordingWriter
from doorbench.records import DoorLabel, Frame, FrameLabels, Odometry, Pose2D

CAMERA = OmniCamera()
WALL_Y = 1.2
POST0_X, POST1_X = 2.5, 1.6  # post 0 -> post 1 counter-clockwise as seen from y < WALL_Y
CASE = 0.06
HEIGHT = 2.05


def _quad(robot_x: float, x0: float, x1: float, z0: float, z1: float) -> np.ndarray:
    """Image polygon of a wall rectangle, its edges sampled so curvature shows."""
    t = np.linspace(0.0, 1.0, 24)
    xs = np.concatenate(
        [x0 + (x1 - x0) * t, np.full_like(t, x1), x1 + (x0 - x1) * t, np.full_like(t, x0)]
    )
    zs = np.concatenate(
        [np.full_like(t, z0), z0 + (z1 - z0) * t, np.full_like(t, z1), z1 + (z0 - z1) * t]
    )
    pts = np.stack([xs - robot_x, np.full_like(xs, WALL_Y), zs], axis=-1)
    return CAMERA.point_to_pixel(pts)


def image_at(robot_x: float, rng: np.random.Generator) -> np.ndarray:
    img = np.full((CAMERA.height, CAMERA.width), 185, np.uint8)
    for x0, x1, z0, z1 in (
        (POST0_X, POST0_X + CASE, 0.0, HEIGHT + CASE),
        (POST1_X - CASE, POST1_X, 0.0, HEIGHT + CASE),
        (POST1_X - CASE, POST0_X + CASE, HEIGHT, HEIGHT + CASE),
    ):
        poly = np.round(_quad(robot_x, x0, x1, z0, z1) * 16).astype(np.int32)
        cv2.fillPoly(img, [poly], 45, lineType=cv2.LINE_AA, shift=4)
    noise = rng.normal(0.0, 3.0, img.shape)
    img = np.clip(img + noise, 0, 255).astype(np.uint8)
    img[~CAMERA.usable_mask()] = 0
    return img


def label_at(robot_x: float) -> DoorLabel:
    b0 = math.atan2(WALL_Y, POST0_X - robot_x)
    b1 = math.atan2(WALL_Y, POST1_X - robot_x)
    cx = (POST0_X + POST1_X) / 2
    return DoorLabel(
        id="door<1>",  # a dataset string the reports must escape
        post_bearing=(b0, b1),
        post_double=(True, True),
        lintel_bearing=math.atan2(WALL_Y, cx - robot_x),
        lintel_double=True,
        pattern="a",
        distance=math.hypot(cx - robot_x, WALL_Y),
        width=POST0_X - POST1_X,
        robot_in_door=Pose2D(robot_x - cx, -WALL_Y, 0.0),  # x_D along +x, origin at the centre
    )


def stamp(i: int) -> int:
    return 10**9 + i * 10**8


def labels(i: int) -> FrameLabels:
    return FrameLabels((label_at(0.2 + 0.12 * i),), sequence="corridor <a>")


def write_recording(
    path: Path, frames: int = 8, odometry: bool = True, labelled: bool = True, seed: int = 0
) -> Path:
    rng = np.random.default_rng(seed)
    description = {"name": "test <script>alert(1)</script>", "seed": str(seed)}
    with RecordingWriter(path, CAMERA, description, image_format="png") as w:
        for i in range(frames):
            x = 0.2 + 0.12 * i
            pose = Pose2D(x, 0.0, 0.0)
            w.write_frame(
                Frame(
                    index=i,
                    stamp_ns=stamp(i),
                    image=image_at(x, rng),
                    labels=labels(i) if labelled else None,
                    odom=Odometry(stamp(i), pose) if odometry else None,
                    ground_truth=pose if odometry else None,
                )
            )
    return path
