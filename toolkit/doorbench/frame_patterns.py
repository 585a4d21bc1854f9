"""The door-frame pattern table a-j (Posada §2.3, Fig. 3 as reconstructed in the design notes).

Data shared by the detector (:mod:`doorbench.detect.patterns` matches lines against it) and
by labelling (:mod:`doorbench.label_rules` derives a label's expected pattern from it, for the
simulator and for labels a person writes), so it sits below both.
"""

from __future__ import annotations

from dataclasses import dataclass

from doorbench.errors import DoorbenchError


@dataclass(frozen=True)
class PatternSpec:
    """One door-frame pattern: its posts ("DD", "SS", "D", "S" or "") and lintel ("D", "S", "")."""

    name: str
    posts: str
    lintel: str

    def __post_init__(self) -> None:
        if (
            len(self.posts) > 2
            or set(self.posts + self.lintel) - {"D", "S"}
            or len(self.lintel) > 1
        ):
            raise DoorbenchError(
                f"patterns.table: pattern {self.name!r}: posts must be up to two of D/S and "
                f"lintel one of D, S or empty, got posts={self.posts!r} lintel={self.lintel!r}"
            )
        if len(self.posts) + len(self.lintel) < 2:
            raise DoorbenchError(f"patterns.table: pattern {self.name!r} needs at least two parts")


# Posada §2.3 / Fig. 3 as reconstructed in the design notes, in priority order.
PATTERN_TABLE: tuple[PatternSpec, ...] = (
    PatternSpec("a", "DD", "D"),
    PatternSpec("b", "DD", "S"),
    PatternSpec("c", "SS", "D"),
    PatternSpec("d", "SS", "S"),
    PatternSpec("e", "DD", ""),
    PatternSpec("f", "D", "D"),
    PatternSpec("g", "D", "S"),
    PatternSpec("h", "S", "D"),
    PatternSpec("i", "SS", ""),
    PatternSpec("j", "S", "S"),
)
