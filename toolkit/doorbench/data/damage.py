"""What a damaged recording lost: chunks, messages per topic, time ranges, skipped frames.

The reader fills this in while it scans the file, so ``doorbench inspect`` and the
evaluation report can say exactly what could not be evaluated instead of silently
evaluating less.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

# the start of every stamp-conflict skip reason (doorbench.data.assembly), by cause
STAMP_CAUSES = {
    "exact_duplicate_messages": "exact duplicate of frame",
    "duplicate_stamps": "duplicate stamp",
    "non_monotonic_stamps": "stamp goes back",
}


@dataclass(frozen=True)
class LostBlock:
    """A chunk (or the unreadable tail of the file) whose messages could not be recovered."""

    offset: int
    reason: str
    start_ns: int | None = None  # log-time range the chunk header or index claims
    end_ns: int | None = None
    counts: dict[str, int] | None = None  # messages per topic, when an index survived
    complete: bool = True  # False: counts are only what could be seen of a cut chunk
    place: str = ""  # where, in containers without byte offsets (e.g. "after log time 3.2 s")


@dataclass(frozen=True)
class SkippedFrame:
    """An image that was read but not yielded as a frame, and why."""

    index: int
    stamp_ns: int
    topic: str
    reason: str


@dataclass
class Damage:
    """Everything lost from one recording; empty when the file is intact."""

    path: str
    summary: str = "present"  # present | missing (writer never finished) | corrupt | none
    lost: list[LostBlock] = field(default_factory=list)
    lost_messages: dict[str, int] = field(default_factory=dict)  # exact per-topic losses
    counts_exact: bool = True  # False when some lost chunk's message counts are unknown
    notes: list[str] = field(default_factory=list)
    skipped: dict[int, SkippedFrame] = field(default_factory=dict)
    metadata_doubt: str = ""  # why the metadata records cannot be trusted (also in notes)

    @property
    def damaged(self) -> bool:
        """True when anything was lost, skipped or unreadable, or the file was never finished."""
        return bool(
            self.lost or self.skipped or self.notes or self.summary in ("missing", "corrupt")
        )

    def lost_ranges(self) -> list[tuple[int, int]]:
        """Log-time ranges (ns) known to be lost, merged where they touch."""
        spans = sorted(
            (b.start_ns, b.end_ns)
            for b in self.lost
            if b.start_ns is not None and b.end_ns is not None
        )
        merged: list[tuple[int, int]] = []
        for lo, hi in spans:
            if merged and lo <= merged[-1][1]:
                merged[-1] = (merged[-1][0], max(hi, merged[-1][1]))
            else:
                merged.append((lo, hi))
        return merged

    def lines(self) -> list[str]:
        """Plain sentences for a terminal or a report."""
        if not self.damaged:
            return ["no damage found"]
        out: list[str] = []
        if self.summary == "missing":
            out.append("no summary section: the writer never finished the file")
        elif self.summary == "corrupt":
            out.append("summary section fails its CRC; indexes ignored")
        for b in self.lost:
            span = (
                f" (log time {b.start_ns / 1e9:.3f}-{b.end_ns / 1e9:.3f} s)"
                if b.start_ns is not None and b.end_ns is not None
                else ""
            )
            least = "" if b.complete else "at least "
            what = (
                ", ".join(f"{least}{n} on {t}" for t, n in sorted(b.counts.items()))
                if b.counts
                else "message count unknown"
            )
            where = b.place or f"at byte {b.offset}"
            out.append(f"lost block {where}: {b.reason}{span}: {what}")
        if self.lost_messages:
            total = ", ".join(f"{n} on {t}" for t, n in sorted(self.lost_messages.items()))
            exact = "" if self.counts_exact else " (at least: some counts are not known)"
            out.append(f"messages lost: {total}{exact}")
        out.extend(self.notes)
        for s in self.skipped.values():
            out.append(f"skipped frame {s.index} (stamp {s.stamp_ns} ns, {s.topic}): {s.reason}")
        return out


def stamp_counts(lines: Iterable[str]) -> dict[str, int]:
    """Frames skipped for each kind of stamp conflict, from :meth:`Damage.lines` (the lines
    travel between processes; each conflict's reason starts with its cause)."""
    counts = dict.fromkeys(STAMP_CAUSES, 0)
    for line in lines:
        if line.startswith("skipped frame"):
            for cause, start in STAMP_CAUSES.items():
                counts[cause] += f": {start}" in line
    return counts
