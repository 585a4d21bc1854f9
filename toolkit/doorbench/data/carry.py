"""A person's labelled door seen again from another pose, by the odometry.

With odometry on both frames, each post is put in the world by its foot (the lower end's ray
met with the floor, the camera ``mount_height_m`` above it), moved by the robot's motion
between the two frames and projected again; a point whose ray does not reach the floor turns
with the robot only (bearing minus the change of heading). Without odometry the door stays
where it was. A post whose foot is cut by the mirror's border is placed too far, so its
predicted motion is too small: this is a proposal for a person to check, not a measurement.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from doorbench.camera import Camera
from doorbench.data.hand_labels import HandDoor, Points
from doorbench.records import Pose2D


def _motion(before: Pose2D, after: Pose2D) -> tuple[np.ndarray, float]:
    """The 2x3 matrix taking robot-frame points (x, y, 1) at ``before`` into the robot frame
    at ``after``, and the change of heading."""
    c, s = math.cos(before.theta), math.sin(before.theta)
    world = np.array([[c, -s, before.x], [s, c, before.y], [0.0, 0.0, 1.0]])
    c, s = math.cos(after.theta), math.sin(after.theta)
    inv = np.array([[c, s, -(c * after.x + s * after.y)], [-s, c, s * after.x - c * after.y]])
    return inv @ world, after.theta - before.theta


def carry_points(
    pts: np.ndarray, foot: np.ndarray | None, camera: Camera, motion: tuple[np.ndarray, float]
) -> np.ndarray:
    """Pixels ``pts`` (n, 2) of one vertical line, seen again after the robot's ``motion``.

    ``foot`` is the pixel of the line's lower end: where its ray meets the floor gives the
    line's place; without one (or a ray above the horizon) the points turn with the robot."""
    transform, dtheta = motion
    rays = camera.pixel_to_ray(pts)
    if foot is not None:
        f = camera.pixel_to_ray(np.asarray(foot, float))
        if f[2] < -1e-6:
            t = camera.mount_height_m / -f[2]
            xy = t * f[:2]  # the line's place on the floor, robot frame
            horiz = np.hypot(rays[:, 0], rays[:, 1])
            z = camera.mount_height_m + np.hypot(*xy) * rays[:, 2] / np.maximum(horiz, 1e-9)
            moved = transform @ np.array([xy[0], xy[1], 1.0])
            world = np.column_stack([np.full(len(pts), moved[0]), np.full(len(pts), moved[1]), z])
            return camera.point_to_pixel(world)
    c, s = math.cos(-dtheta), math.sin(-dtheta)
    turned = rays @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return camera.ray_to_pixel(turned)


def in_view(pts: Points, camera: Camera) -> Points | None:
    """The part of a segment's ends inside the usable ring (each end moved radially onto
    it), or None when the whole segment lies beyond one border."""
    out = []
    radii = []
    cx, cy = camera.centre
    for u, v in ((pts[0], pts[1]), (pts[2], pts[3])):
        r = math.hypot(u - cx, v - cy)
        k = min(max(r, camera.blind_radius), camera.radius) / r if r > 0 else 1.0
        out += [cx + (u - cx) * k, cy + (v - cy) * k]
        radii.append(min(max(r, camera.blind_radius), camera.radius))
    if radii[0] == radii[1] and radii[0] in (camera.blind_radius, camera.radius):
        return None
    return (out[0], out[1], out[2], out[3])


def carry(
    door: HandDoor, before: Pose2D | None, after: Pose2D | None, camera: Camera
) -> HandDoor:
    """A labelled door of an earlier frame where it should appear now (module docstring),
    cut to the usable ring of the image."""
    if before is None or after is None:
        return door
    motion = _motion(before, after)
    posts: list[Points | None] = []
    feet: list[np.ndarray] = []
    for p in door.posts:
        if p is None:
            posts.append(None)
            continue
        ends = np.array([[p[0], p[1]], [p[2], p[3]]], float)
        foot = ends[int(np.argmin(camera.elevation(ends)))]
        q = carry_points(ends, foot, camera, motion)
        posts.append(
            in_view((float(q[0, 0]), float(q[0, 1]), float(q[1, 0]), float(q[1, 1])), camera)
        )
        feet.append(foot)
    lintel = door.lintel
    if lintel is not None:
        ends = np.array([[lintel[0], lintel[1]], [lintel[2], lintel[3]]], float)
        moved = []
        for end in ends:  # each end stands on the post nearest it in bearing
            b = float(camera.bearing(end))
            near = min(
                feet,
                key=lambda f: abs(math.remainder(float(camera.bearing(f)) - b, 2 * math.pi)),
                default=None,
            )
            moved.append(carry_points(end[None], near, camera, motion)[0])
        lintel = in_view(
            (float(moved[0][0]), float(moved[0][1]), float(moved[1][0]), float(moved[1][1])),
            camera,
        )
    return replace(door, posts=(posts[0], posts[1]), lintel=lintel)
