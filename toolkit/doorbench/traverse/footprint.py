"""The robot's footprint against the scene: contact ends a run, clearance measures a pass.

The footprint is :class:`~doorbench.traverse.params.RobotParams`' rectangle about the robot
pose. Obstacles are the scene's vertical faces (:mod:`doorbench.sim.scene`, the same faces
the renderer draws and the range finder sees) that reach into the body's height range:
walls, the door's jambs and architraves (its posts), its leaves, the room's walls and
furniture, cabinets, shelves, people. Geometry by shapely (an STR tree for the contact test).
"""

from __future__ import annotations

import numpy as np
import shapely

from doorbench.records import Pose2D
from doorbench.sim.scene import ARCHITRAVE_OFFSET, WOOD, DoorGeometry, Scene
from doorbench.traverse.params import RobotParams

# What a contact is reported as, most specific first (a post is also where the wall ends).
CONTACTS = ("person", "leaf", "post", "wall", "room", "furniture")


def _what(scene: Scene, face: int, door_owner: int) -> str:
    owner = scene.owners[int(scene.owner[face])]
    if int(scene.owner[face]) == door_owner:
        return "leaf" if scene.kind[face] == WOOD else "post"
    if owner.kind == "door":  # another door's case or leaf is as hard as a wall
        return "wall"
    if owner.kind == "distractor":
        return "person" if owner.cls == "person" else "furniture"
    return owner.kind  # 'wall' or 'room'


class Footprint:
    """Contact and clearance of the robot's footprint in one scene, for the door ``door``."""

    def __init__(self, scene: Scene, robot: RobotParams, door: DoorGeometry):
        self.robot = robot
        keep = np.flatnonzero((scene.z0 < robot.height) & (scene.z1 > robot.min_face))
        self._faces = shapely.linestrings(np.stack([scene.p0[keep], scene.p1[keep]], axis=1))
        self._what = [_what(scene, int(i), door.owner) for i in keep]
        self._tree = shapely.STRtree(self._faces)
        # the posts: the opening's edges from the architrave's face to the leaf plane
        self.posts = shapely.linestrings(
            [
                [door.opening_edge(k, -ARCHITRAVE_OFFSET), door.opening_edge(k, door.door.recess)]
                for k in (0, 1)
            ]
        )

    def polygon(self, pose: Pose2D) -> shapely.Polygon:
        a, b = self.robot.length / 2, self.robot.width / 2
        c, s = np.cos(pose.theta), np.sin(pose.theta)
        local = np.array([[a, b], [-a, b], [-a, -b], [a, -b]])
        world = local @ np.array([[c, s], [-s, c]]) + np.array([pose.x, pose.y])
        return shapely.Polygon(world)

    def contact(self, pose: Pose2D) -> str:
        """What the footprint at ``pose`` touches ('' for nothing), see :data:`CONTACTS`."""
        hits = self._tree.query(self.polygon(pose), predicate="intersects")
        kinds = {self._what[int(i)] for i in hits}
        return next((k for k in CONTACTS if k in kinds), "")

    def post_clearance(self, pose: Pose2D) -> float:
        """Distance (m) from the footprint to the nearer post of the door."""
        return float(shapely.distance(self.polygon(pose), self.posts).min())
