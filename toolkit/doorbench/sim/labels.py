"""Labels from the world's geometry, never from a detector.

Per frame and door: the posts' bearings and image segments, the lintel's chord, which parts a
perfect line extractor would see (in the usable annulus, not hidden by anything nearer, long
enough) and whether each is a resolvable double line, hence the expected pattern a–j (the
pattern table, ``doorbench.frame_patterns.PATTERN_TABLE``: double lines first, a before j;
'' when fewer than two parts are visible). Post order, the length rule, the pattern and the
robot's door-frame pose come from :mod:`doorbench.label_rules`, the rules labels a person
writes are completed with.

A post's line lies where a perfect extractor finds the strong edges: a double-edged post
(architrave) has its outer edge against the wall and its inner edge where the case meets the
leaf or the room, i.e. the wall-plane corner or the jamb's back corner, whichever is more
inward as seen from the robot; the post is their centre (Posada §2.2: "the double line is
represented by the center of both lines"). A flush (single-edged) post is its inner edge only.
The lintel's two edges are the architrave's top (wall plane) and the leaf's top (leaf plane).

The door frame (Posada Fig. 4, eq. 7): origin at the door centre (midpoint of the opening in
the wall plane), x_D along the doorway from post 1 to post 0, where post 0 -> post 1 runs
counter-clockwise as seen by the robot, and y_D = x_D turned 90 deg counter-clockwise, which
points away from the robot's side: a robot in the corridor has robot_y < 0.

A robot inside the door's room (``robot_inside``) sees the door from the room side: the same
opening's posts and lintel in the room's face of the wall (the case is on both faces, the
leaf ``wall - recess`` behind that face, swung away from the robot or towards it), and the
door's centre, distance and frame are taken in that face, so robot_y < 0 there too.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from doorbench.camera import Camera
from doorbench.label_rules import (
    MIN_PART_FRACTION,
    counter_clockwise,
    expected_pattern,
    line_kind,
    long_enough,
    robot_in_door,
    wrap,
)
from doorbench.records import (
    DistractorLabel,
    DoorLabel,
    FrameLabels,
    Pose2D,
    Segment,
    WallArea,
    WallAreas,
)
from doorbench.sim.rangefinder import ray_distances
from doorbench.sim.scene import WOOD, DoorGeometry, Scene, wall_frame
from doorbench.sim.world import WALL_MOUNTED, World, luminance


@dataclass(frozen=True)
class LabelParams:
    # a part shorter than this fraction of the image radius is not a line (label_rules)
    min_part_fraction: float = MIN_PART_FRACTION
    double_px: float = 3.0  # case edges closer than this in the image merge into one line
    visible_fraction: float = 0.5  # a part hidden more than this is not visible
    max_distance: float = 15.0  # doors and distractors farther away are not labelled, m
    samples: int = 16  # points per part for the occlusion tests
    occlusion_height: float = 1.0  # m: height at which a door's bearing span is tested
    # the lintel band: where lintels of doors this far away (m) fall (design notes, Camera
    # model: 1-3 m, 17-28 % of the default rig's radius), and their height
    lintel_distances: tuple[float, float] = (1.0, 3.0)
    lintel_height: float = 2.05
    ceiling_step: float = 0.05  # m between samples of a wall-ceiling edge
    # a floor line imaged this close to radial is post-like (Posada §2.2: vertical lines are
    # within 15 deg of radial, detect.lines.vertical_max_deg)
    radial_tolerance_deg: float = 15.0


@njit(cache=True)
def _blockers(ox, oy, oz, pts, p0x, p0y, ex, ey, z0, z1, owner, skip):  # type: ignore[no-untyped-def]
    """Owner of the nearest face hiding each 3-D point from (ox, oy, oz), -1 if none."""
    out = np.full(pts.shape[0], -1, np.int64)
    for i in range(pts.shape[0]):
        dx = pts[i, 0] - ox
        dy = pts[i, 1] - oy
        dz = pts[i, 2] - oz
        best = 1.0 - 1e-4
        for j in range(p0x.size):
            if skip[owner[j]]:
                continue
            denom = dx * ey[j] - dy * ex[j]
            if abs(denom) < 1e-15:
                continue
            qx = p0x[j] - ox
            qy = p0y[j] - oy
            t = (qx * ey[j] - qy * ex[j]) / denom
            if t <= 1e-6 or t >= best:
                continue
            u = (qx * dy - qy * dx) / denom
            if u < 0.0 or u > 1.0:
                continue
            z = oz + dz * t
            if z0[j] <= z <= z1[j]:
                best = t
                out[i] = owner[j]
    return out


@dataclass(frozen=True)
class _Part:
    """A post or the lintel as a perfect line extractor would see it."""

    segment: Segment
    visible: bool
    double: bool
    bearing: float = 0.0
    world: np.ndarray = field(default_factory=lambda: np.zeros(2))  # a post's opening edge (xy)
    distance: float = 0.0


class Labeller:
    """Computes FrameLabels for poses in one world (scene and camera fixed)."""

    def __init__(
        self, world: World, scene: Scene, camera: Camera, params: LabelParams = LabelParams()
    ):
        self.world, self.scene, self.camera, self.params = world, scene, camera, params
        e = scene.p1 - scene.p0
        cols = (scene.p0[:, 0], scene.p0[:, 1], e[:, 0], e[:, 1], scene.z0, scene.z1, scene.owner)
        # Seen from inside the (convex) corridor, nothing in a room can hide a point of the
        # corridor, so those tests leave the rooms' faces out; and a door's leaves, swung away
        # from the corridor, never hide its own case. From a room they may: there the leaves
        # have an owner of their own (the last), never skipped.
        kinds = [o.kind for o in scene.owners]
        in_room = np.array([kinds[o] == "room" for o in scene.owner], bool)
        leaf = np.array([kinds[o] == "door" for o in scene.owner], bool) & (scene.kind == WOOD)
        self._faces = tuple(np.ascontiguousarray(c) for c in cols[:-1]) + (
            np.where(leaf, len(kinds), scene.owner).astype(scene.owner.dtype),
        )
        self._corridor_faces = tuple(np.ascontiguousarray(c[~in_room]) for c in cols)
        self._e_min, self._e_max = camera.elevation_range()
        self._kind = np.array([*kinds, "leaf"])
        self._room_owner = [i for i, o in enumerate(scene.owners) if o.kind == "room"]
        # per distractor: its faces' ends, and the points tested for being seen (the centre
        # first, then the ends; just in front of the wall for a flat one, at mid-height)
        wall_out = {
            scene.owner_index("distractor", d.id): wall_frame(world, d.side).out
            for d in world.distractors
            if d.cls in WALL_MOUNTED
        }
        self._distractor_probes = []
        for i, o in enumerate(scene.owners):
            if o.kind != "distractor":
                continue
            rows = np.flatnonzero(scene.owner == i)
            pts = np.concatenate([scene.p0[rows], scene.p1[rows]])
            probe = np.vstack([pts.mean(axis=0), pts]) - 0.01 * wall_out.get(i, np.zeros(2))
            zmid = float(np.median((scene.z0[rows] + scene.z1[rows]) / 2))
            probe = np.ascontiguousarray(np.column_stack([probe, np.full(len(probe), zmid)]))
            self._distractor_probes.append((i, pts, probe))
        self._no_skip = np.zeros(len(scene.owners) + 1, np.bool_)  # as _skip
        self._walls = {o.id: i for i, o in enumerate(scene.owners) if o.kind == "wall"}
        c, step = world.corridor, params.ceiling_step
        self._ceiling_edges = [
            (side, wall_frame(world, side).points(np.arange(a, b + 1e-9, step), 0.0))
            for side, (a, b) in (("left", (0.0, c.length)), ("right", (0.0, c.length)),
                                 ("start", (-c.width / 2, c.width / 2)),
                                 ("end", (-c.width / 2, c.width / 2)))
        ]  # fmt: skip
        # per room of the plan (the scene's order): the plane of its face of the wall to the
        # corridor (y) and its ceiling, which hide what lies above it seen from inside
        half = c.width / 2
        self._room_faces = [
            ((half + r.wall) if r.side == "left" else -(half + r.wall), world.ceiling(r))
            for r, _ in world.plan_rooms()
        ]

    # ---- geometry helpers ---------------------------------------------------------------
    def _robot(self, pose: Pose2D, p: np.ndarray) -> np.ndarray:
        """World xy -> robot frame xy."""
        c, s = np.cos(pose.theta), np.sin(pose.theta)
        d = np.asarray(p)[..., :2] - np.array([pose.x, pose.y])
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)

    def _bearing(self, pose: Pose2D, p: np.ndarray) -> np.ndarray:
        r = self._robot(pose, p)
        return np.arctan2(r[..., 1], r[..., 0])

    def _hidden_by(
        self, pose: Pose2D, pts: np.ndarray, skip: np.ndarray, every_face: bool = False
    ) -> np.ndarray:
        """Owner of the nearest face hiding each point, -1 if none; ``every_face`` for
        points that may lie in a room (else a robot in the corridor tests the corridor's)."""
        c = self.world.corridor
        in_corridor = 0.0 < pose.x < c.length and abs(pose.y) < c.width / 2
        corridor_only = in_corridor and not every_face
        p0x, p0y, ex, ey, z0, z1, owner = self._corridor_faces if corridor_only else self._faces
        return _blockers(
            pose.x,
            pose.y,
            self.camera.mount_height_m,
            np.ascontiguousarray(pts),
            p0x,
            p0y,
            ex,
            ey,
            z0,
            z1,
            owner,
            skip,
        )

    def _skip(self, *owners: int) -> np.ndarray:
        skip = np.zeros(len(self.scene.owners) + 1, np.bool_)  # + the leaves seen from a room
        skip[list(owners)] = True
        return skip

    def _elev(self, d: float, z: float | np.ndarray) -> np.ndarray:
        return np.arctan2(np.asarray(z) - self.camera.mount_height_m, d)

    # ---- one door -------------------------------------------------------------------------
    def door_label(self, pose: Pose2D, g: DoorGeometry) -> DoorLabel | None:
        """The door's label from ``pose``: seen from the corridor, or from the room side
        (:meth:`DoorGeometry.from_room`) when the robot is inside the door's room."""
        inside = self.scene.room_at(pose.x, pose.y) == g.room
        if inside:
            g = g.from_room()
        door, p = g.door, self.params
        cam = self.camera
        centre = g.centre
        robot_xy = np.array([pose.x, pose.y])
        distance = float(np.hypot(*(centre - robot_xy)))
        if distance > p.max_distance:
            return None
        # from the corridor nothing of the door's own room can hide its case; from inside,
        # the room's furniture can
        skip = self._skip(g.owner) if inside else self._skip(g.owner, self._room_owner[g.room])
        b_centre = float(self._bearing(pose, centre))
        into_corridor = -0.012 * g.frame.out  # test points just in front of the wall
        posts: list[_Part] = []
        for k in (0, 1):
            inner_pts = [g.opening_edge(k, 0.0), g.opening_edge(k, g.recess)]
            inner_b = [float(self._bearing(pose, q)) for q in inner_pts]
            k_in = int(np.argmin([abs(wrap(b - b_centre)) for b in inner_b]))
            inner, b_inner = inner_pts[k_in], inner_b[k_in]
            double_edged = door.post_edges[k] == "double"
            if double_edged:
                outer = g.outer_edge(k)
                b_outer = float(self._bearing(pose, outer))
                bearing = float(wrap(b_inner + wrap(b_outer - b_inner) / 2))
                line = (outer + g.opening_edge(k, 0.0)) / 2
            else:
                b_outer = b_inner
                bearing = b_inner
                line = inner
            d = float(np.hypot(*(line - robot_xy)))
            e_lo = max(float(self._elev(d, 0.0)), self._e_min)
            e_hi = min(float(self._elev(d, door.height)), self._e_max)
            seg, visible, dbl = Segment(), False, False
            if e_hi > e_lo:
                top, bot = cam.pixel_of(bearing, e_hi), cam.pixel_of(bearing, e_lo)
                seg = Segment(float(top[0]), float(top[1]), float(bot[0]), float(bot[1]))
                length = float(np.hypot(*(top - bot)))
                e = np.linspace(e_lo, e_hi, p.samples)
                z = cam.mount_height_m + d * np.tan(e)
                pts = np.column_stack([np.repeat(line[None] + into_corridor, p.samples, 0), z])
                free = float(np.mean(self._hidden_by(pose, pts, skip) < 0))
                visible = free >= p.visible_fraction and long_enough(
                    length * free, cam.radius, p.min_part_fraction
                )
                radius_mid = (cam.radius_of(top) + cam.radius_of(bot)) / 2
                dbl = (
                    double_edged and abs(float(wrap(b_outer - b_inner))) * radius_mid >= p.double_px
                )
            posts.append(_Part(seg, visible, dbl, bearing, g.opening_edge(k, 0.0), d))
        # order the posts so that post 0 -> post 1 runs counter-clockwise as seen by the robot
        if not counter_clockwise(posts[0].bearing, posts[1].bearing):
            posts = posts[::-1]
        lintel = self._lintel(pose, g, posts, skip)
        occlusion, occluder = self._occlusion(pose, g, skip)
        parts = [line_kind(q.double) for q in posts if q.visible]
        pattern = expected_pattern(parts, line_kind(lintel.double) if lintel.visible else None)
        edge_c = door.case_colour if "double" in door.post_edges else door.leaf_colour
        surfaces = self.world.surfaces
        wall_c = surfaces.room_wall if inside else surfaces.wall
        return DoorLabel(
            id=door.id,
            post_bearing=(posts[0].bearing, posts[1].bearing),
            post_segment=(posts[0].segment, posts[1].segment),
            post_visible=(bool(posts[0].visible), bool(posts[1].visible)),
            post_double=(bool(posts[0].double), bool(posts[1].double)),
            lintel_bearing=b_centre,
            lintel_segment=lintel.segment,
            lintel_visible=bool(lintel.visible),
            lintel_double=bool(lintel.double),
            double_door=door.leaves == 2,
            pattern=pattern,
            state=door.state,
            open_angle=float(np.radians(door.angle)),
            distance=distance,
            width=door.width,
            contrast=abs(luminance(edge_c) - luminance(wall_c)),
            occlusion=occlusion,
            occluded_by=occluder,
            robot_in_door=robot_in_door(pose, posts[0].world, posts[1].world),
            robot_inside=inside,
        )

    def _lintel(self, pose: Pose2D, g: DoorGeometry, posts: list[_Part], skip: np.ndarray) -> _Part:
        door, p, cam = g.door, self.params, self.camera
        h = door.height
        tops = []
        for q in posts:
            tops.append(cam.pixel_of(q.bearing, float(self._elev(q.distance, h))))
        seg = Segment(float(tops[0][0]), float(tops[0][1]), float(tops[1][0]), float(tops[1][1]))
        chord = float(np.hypot(*(tops[0] - tops[1])))
        s = np.linspace(g.lo, g.hi, p.samples)
        pts = g.frame.points(s, -0.012)
        d = np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y)
        elev = self._elev(d, h)  # type: ignore[arg-type]
        in_view = (elev >= self._e_min) & (elev <= self._e_max)
        hidden = self._hidden_by(pose, np.column_stack([pts, np.full(len(s), h)]), skip) >= 0
        free = float(np.mean(in_view & ~hidden))
        visible = free >= p.visible_fraction and long_enough(
            chord * free, cam.radius, p.min_part_fraction
        )
        dbl = False
        if door.lintel_edges == "double":
            mid = g.frame.point((g.lo + g.hi) / 2, 0.0)
            back = g.frame.point((g.lo + g.hi) / 2, g.recess)
            r_out = cam.radius_of_elevation(
                self._elev(float(np.hypot(*(mid - [pose.x, pose.y]))), h + door.case_width)
            )
            r_in = cam.radius_of_elevation(
                self._elev(float(np.hypot(*(back - [pose.x, pose.y]))), h)
            )
            dbl = abs(float(r_out - r_in)) >= p.double_px
        return _Part(seg, visible, dbl)

    def _occlusion(self, pose: Pose2D, g: DoorGeometry, skip: np.ndarray) -> tuple[float, str]:
        """Fraction of the door's bearing span hidden by a distractor, and the main one."""
        p = self.params
        cw = g.door.case_width
        s = np.linspace(g.lo - cw, g.hi + cw, p.samples)
        pts = g.frame.points(s, -0.012)
        owners = self._hidden_by(
            pose, np.column_stack([pts, np.full(len(s), p.occlusion_height)]), skip
        )
        by = [int(o) for o in owners if o >= 0 and self._kind[o] == "distractor"]
        if not by:
            return 0.0, ""
        main = Counter(by).most_common(1)[0][0]
        return len(by) / len(s), self.scene.owners[main].id

    # ---- distractors ----------------------------------------------------------------------
    def distractor_labels(self, pose: Pose2D) -> list[DistractorLabel]:
        """Every object the scene names a distractor (the world's, and a door's glazing
        mullions) that is in range and not wholly hidden, with its bearing span."""
        out = []
        owners = self.scene.owners
        for own, pts, probe in self._distractor_probes:
            centre = pts.mean(axis=0)
            dist = float(np.hypot(centre[0] - pose.x, centre[1] - pose.y))
            if dist > self.params.max_distance:
                continue
            if np.all(self._hidden_by(pose, probe, self._skip(own)) >= 0):
                continue
            out.append(self._span_label(pose, owners[own].id, owners[own].cls, pts, dist))
        return (
            out + self._corner_labels(pose) + self._ceiling_labels(pose) + self._board_labels(pose)
        )

    def _span_label(
        self, pose: Pose2D, ident: str, cls: str, pts: np.ndarray, dist: float
    ) -> DistractorLabel:
        b = self._bearing(pose, pts)
        b_c = float(self._bearing(pose, pts.mean(axis=0)))
        off = wrap(b - b_c)
        span = (float(wrap(b_c + off.min())), float(wrap(b_c + off.max())))
        return DistractorLabel(id=ident, cls=cls, bearing=span, distance=dist)

    def _corner_labels(self, pose: Pose2D) -> list[DistractorLabel]:
        """The corners (where two walls meet) seen from inside their angle, in range and not
        hidden at the camera's height: a floor-to-ceiling line like a post."""
        xy = np.array([pose.x, pose.y])
        near = [
            (c, dist)
            for c in self.scene.corners
            if (dist := float(np.hypot(*(c.point - xy)))) <= self.params.max_distance
            and c.seen_from(xy)
        ]
        if not near:
            return []
        probe = np.array([c.point + 0.02 * (xy - c.point) / max(d, 1e-9) for c, d in near])
        at = np.column_stack([probe, np.full(len(near), self.camera.mount_height_m)])
        hidden = self._hidden_by(pose, at, self._no_skip, every_face=True)
        out = []
        for (c, dist), h in zip(near, hidden, strict=True):
            if h < 0:
                b = float(self._bearing(pose, c.point))
                out.append(DistractorLabel(c.id, "room-corner", (b, b), dist))
        return out

    def _board_labels(self, pose: Pose2D) -> list[DistractorLabel]:
        """A board floor's seams are straight floor lines along the boards; near the robot
        they image within ``radial_tolerance_deg`` of radial (post-like) where their direction
        is within that of the ray's: the bearings along the boards, both ways, each a span
        reaching the corridor's walls."""
        pattern, c = self.world.surfaces.floor_pattern, self.world.corridor
        if pattern not in ("boards", "boards-across"):
            return []
        if not (0.0 < pose.x < c.length and abs(pose.y) < c.width / 2):
            return []
        tol = np.radians(self.params.radial_tolerance_deg)
        half = c.width / 2
        ways = (
            ((0.0, c.length - pose.x), (np.pi, pose.x))  # along the corridor: ahead, behind
            if pattern == "boards"
            else ((np.pi / 2, half - pose.y), (-np.pi / 2, half + pose.y))
        )
        out = []
        for k, (a, reach) in enumerate(ways):
            b = float(wrap(a - pose.theta))
            span = (float(wrap(b - tol)), float(wrap(b + tol)))
            out.append(DistractorLabel(f"floorboards-{k + 1}", "floorboard", span, float(reach)))
        return out

    def _ceiling_labels(self, pose: Pose2D) -> list[DistractorLabel]:
        """The stretches of the corridor's wall-ceiling edges whose image falls where the
        lintels of doors ``lintel_distances`` away fall (the lintel band, Posada §2.2), seen
        and in the camera's view: one label per stretch and wall. From inside a room the edge
        of the wall the robot is behind is never seen, and the others only where the line of
        sight leaves the room below its ceiling."""
        p, cam, H = self.params, self.camera, self.world.corridor.height
        near, far = p.lintel_distances
        h = cam.mount_height_m
        rise = p.lintel_height - h
        e_lo, e_hi = np.arctan2(rise, far), np.arctan2(rise, near)
        c = self.world.corridor
        behind = {"left": pose.y > c.width / 2, "right": pose.y < -c.width / 2,
                  "start": pose.x < 0.0, "end": pose.x > c.length}  # fmt: skip
        here = self.scene.room_at(pose.x, pose.y)
        out = []
        for wall, pts in self._ceiling_edges:
            if behind[wall]:
                continue
            d = np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y)
            e = np.arctan2(H - cam.mount_height_m, d)
            band = (e >= max(e_lo, self._e_min)) & (e <= min(e_hi, self._e_max))
            if not band.any():
                continue
            idx = np.flatnonzero(band)
            probe = np.column_stack([pts[idx], np.full(idx.size, H - 0.01)])
            seen = np.zeros(band.size, bool)
            seen[idx] = self._hidden_by(pose, probe, self._skip(self._walls[wall])) < 0
            if here >= 0:  # the height at which the line of sight crosses the room's face
                y_face, ceiling = self._room_faces[here]
                t = (pose.y - y_face) / (pose.y - probe[:, 1])
                seen[idx] &= h + t * (H - 0.01 - h) <= ceiling
            # contiguous runs of seen samples: ahead and behind are two stretches
            at = np.flatnonzero(seen)
            runs = np.split(at, np.flatnonzero(np.diff(at) > 1) + 1)
            for k, run in enumerate(r for r in runs if r.size >= 2):
                out.append(self._span_label(pose, f"ceiling-{wall}-{k + 1}", "wall-ceiling",
                                            pts[run], float(d[run].min())))  # fmt: skip
        return out

    def frame_labels(self, pose: Pose2D, sequence: str, pass_index: int = 0) -> FrameLabels:
        doors = [lab for g in self.scene.doors if (lab := self.door_label(pose, g)) is not None]
        return FrameLabels(
            doors=tuple(doors),
            distractors=tuple(self.distractor_labels(pose)),
            sequence=sequence,
            pass_index=pass_index,
        )


def wall_areas(
    world: World,
    scene: Scene,
    stamp_ns: int,
    sequence: str,
    pass_index: int,
    scan_height: float = 0.3,
) -> WallAreas:
    """Lee §2's areas of both side walls, cut at door-case edges and at the edges of what stands
    against the wall, with their truth. Leaves are doors (two for a double door, each beside
    one case); the case strips (< ~50 mm, Lee's "door frames") and wall stretches are not.
    ``depth`` is what a range finder at ``scan_height`` sees behind the wall plane (the recess
    of a closed door, the room through an open one; negative in front of it)."""
    areas: list[WallArea] = []
    half = world.corridor.width / 2
    for side in ("left", "right"):
        f = wall_frame(world, side)
        cuts: list[tuple[float, float, dict]] = []
        for d in (d for d in world.doors if d.side == side):
            lo, hi, cw = d.x - d.width / 2, d.x + d.width / 2, d.case_width
            knob = d.knob != "none"
            base = dict(door_id=d.id, state=d.state)
            dbl = [e == "double" for e in d.post_edges]
            if dbl[0]:
                cuts.append((lo - cw, lo, dict(is_door=False, **base)))
            if d.leaves == 2:
                cuts.append((lo, d.x, dict(is_door=True, frames=int(dbl[0]), knob=knob, **base)))
                cuts.append((d.x, hi, dict(is_door=True, frames=int(dbl[1]), knob=knob, **base)))
            else:
                cuts.append((lo, hi, dict(is_door=True, frames=int(sum(dbl)), knob=knob, **base)))
            if dbl[1]:
                cuts.append((hi, hi + cw, dict(is_door=False, **base)))
        for item in world.distractors:
            if item.side == side and item.cls in ("pillar", "cabinet", "shelf"):
                cuts.append((item.x - item.width / 2, item.x + item.width / 2, dict(is_door=False)))
        cuts.sort(key=lambda c: c[0])
        spans: list[tuple[float, float, dict]] = []
        s = 0.0
        for lo, hi, info in cuts:
            if lo > s + 1e-6:
                spans.append((s, lo, dict(is_door=False)))
            spans.append((lo, hi, info))
            s = hi
        if world.corridor.length > s + 1e-6:
            spans.append((s, world.corridor.length, dict(is_door=False)))
        mids = np.array([f.point((a + b) / 2, -half + 0.05) for a, b, _ in spans])
        angle = float(np.arctan2(f.out[1], f.out[0]))
        t = ray_distances(scene, mids, np.full(len(spans), angle), scan_height)
        for i, ((a, b, info), ti) in enumerate(zip(spans, t, strict=True)):
            p0, p1 = f.point(a, 0.0), f.point(b, 0.0)
            areas.append(
                WallArea(
                    id=f"{side}-{i:02d}",
                    x0=float(p0[0]),
                    y0=float(p0[1]),
                    x1=float(p1[0]),
                    y1=float(p1[1]),
                    width=float(b - a),
                    depth=float(ti - (half - 0.05)),
                    is_door=bool(info.get("is_door", False)),
                    door_id=str(info.get("door_id", "")),
                    state=str(info.get("state", "")) if info.get("is_door") else "",
                    frames=int(info.get("frames", 0)),
                    knob=bool(info.get("knob", False)),
                )
            )
    return WallAreas(
        stamp_ns=stamp_ns, sequence=sequence, pass_index=pass_index, areas=tuple(areas)
    )
