"""Small worlds built by the tests: geometry known by construction."""

from doorbench.sim.world import Corridor, Distractor, Door, World


def corridor_world(
    doors: tuple[Door, ...] = (), distractors: tuple[Distractor, ...] = (), length: float = 10.0
) -> World:
    """A 2 m wide, 2.7 m high corridor along +x with the given doors and distractors."""
    return World(
        name="test",
        corridor=Corridor(length=length, width=2.0, height=2.7),
        doors=doors,
        distractors=distractors,
    )


def flush_door() -> Door:
    """A flush door (no architrave, no recess): its posts are exactly the opening's edges."""
    return Door(
        id="F",
        side="left",
        x=4.0,
        width=0.9,
        post_edges=("single", "single"),
        lintel_edges="single",
        recess=0.0,
        case_colour="#303030",
        leaf_colour="#303030",
    )
