"""What is in a recording: topics, counts, rates, time gaps, label statistics, damage.

The library half of ``doorbench inspect``: one pass over the intact chunks gathers the
timing of every topic and the label statistics; a second, through :meth:`Recording.frames`,
finds images that do not decode. A plain ROS 2 recording (image, scan, odometry) is
described just as well: it is simply reported as unlabelled.
"""

from __future__ import annotations

import heapq
from collections import Counter
from dataclasses import dataclass, field

from doorbench.data.reader import Recording
from doorbench.errors import DoorbenchError
from doorbench.records import DOOR_STATES, PATTERNS

GAPS_SHOWN = 3
SIDE_NAMES = {True: "inside", False: "outside", None: "unknown"}


@dataclass
class TopicTiming:
    topic: str
    type: str
    count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    gaps: list[tuple[int, int]] = field(default_factory=list)  # largest (gap_ns, at_ns)

    @property
    def duration_s(self) -> float:
        if self.first_ns is None or self.last_ns is None:
            return 0.0
        return (self.last_ns - self.first_ns) / 1e9

    @property
    def rate_hz(self) -> float:
        return (self.count - 1) / self.duration_s if self.count > 1 and self.duration_s else 0.0


@dataclass
class LabelStats:
    frames: int = 0
    doors: int = 0
    door_ids: set[str] = field(default_factory=set)
    patterns: Counter[str] = field(default_factory=Counter)  # '' = not detectable
    states: Counter[str] = field(default_factory=Counter)
    distractors: Counter[str] = field(default_factory=Counter)
    sequences: Counter[str] = field(default_factory=Counter)
    sides: Counter[str] = field(default_factory=Counter)  # the robot inside the door's room?
    frames_inside: int = 0  # frames with a door labelled from inside its room
    source: str = ""


@dataclass
class Inspection:
    path: str
    kind: str
    description: dict[str, str]
    camera: str
    topics: list[TopicTiming]
    labels: LabelStats
    damage: list[str]
    damaged: bool
    frames: int
    frames_read: int
    unmatched_labels: int | None = None  # external label records whose stamp has no image
    label_notes: tuple[str, ...] = ()  # what the external labels did (overrides, unmatched)


def _timings(recording: Recording) -> dict[str, TopicTiming]:
    out = {topic: TopicTiming(topic, kind) for topic, kind in recording.topic_types().items()}
    previous: dict[str, int] = {}
    for topic, log_time, _payload in recording.container.read(set(out)):
        t = out[topic]
        t.count += 1
        t.first_ns = log_time if t.first_ns is None else min(t.first_ns, log_time)
        t.last_ns = log_time if t.last_ns is None else max(t.last_ns, log_time)
        if topic in previous:
            heapq.heappush(t.gaps, (log_time - previous[topic], previous[topic]))
            if len(t.gaps) > GAPS_SHOWN:
                heapq.heappop(t.gaps)
        previous[topic] = log_time
    for t in out.values():
        t.gaps.sort(reverse=True)
    return out


def label_stats(recording: Recording) -> LabelStats:
    stats = LabelStats(
        source="external JSON Lines"
        if recording.external_labels is not None
        else recording.topics.labels
    )
    for _stamp, labels in recording.labels():
        stats.frames += 1
        stats.sequences[labels.sequence] += 1
        for door in labels.doors:
            stats.doors += 1
            stats.door_ids.add(door.id)
            stats.patterns[door.pattern] += 1
            stats.states[door.state or "unknown"] += 1
            stats.sides[SIDE_NAMES[door.robot_inside]] += 1
        stats.frames_inside += any(door.robot_inside for door in labels.doors)
        for d in labels.distractors:
            stats.distractors[d.cls] += 1
    return stats


def inspect(recording: Recording, decode: bool = True) -> Inspection:
    """Describe ``recording``; ``decode`` also decodes every frame to find bad images."""
    timings = _timings(recording)
    labels = label_stats(recording)
    read = [f.stamp_ns for f in recording.frames()] if decode else []
    frames_read = len(read)
    match = recording.label_match
    unmatched = len(match.unmatched) if match is not None else None
    try:
        cam = recording.camera
        camera = cam.describe()
    except (DoorbenchError, TypeError, ValueError) as exc:  # reported here, not fatal
        camera = f"none ({exc})"
    return Inspection(
        path=str(recording.path),
        kind=recording.kind,
        description=recording.description,
        camera=camera,
        topics=sorted(timings.values(), key=lambda t: t.topic),
        labels=labels,
        damage=recording.damage.lines(),
        damaged=recording.damage.damaged,
        frames=len(recording),
        frames_read=frames_read,
        unmatched_labels=unmatched,
        label_notes=recording.label_notes,
    )


def _counts(counter: Counter[str], always: tuple[str, ...] = ()) -> str:
    """``key: n`` pairs; keys in ``always`` are listed (in that order) even when zero."""
    keys = list(always) + sorted(k for k in counter if k not in always)
    return ", ".join(f"{k or 'none'}: {counter[k]}" for k in keys) or "none"


def _short(value: str, width: int = 60) -> str:
    """A description value on one line: long or multi-line values are abbreviated."""
    if "\n" in value.strip():
        return f"({len(value.strip().splitlines())} lines)"
    return value if len(value) <= width else value[: width - 3] + "..."


def format_inspection(r: Inspection) -> str:
    """Plain text for the terminal."""
    lines = [f"recording: {r.path}", f"container: {r.kind}", f"camera: {r.camera}"]
    if r.description:
        lines.append(
            "dataset: " + ", ".join(f"{k}={_short(v)}" for k, v in sorted(r.description.items()))
        )
    lines.append("topics:")
    for t in r.topics:
        gaps = ", ".join(f"{g / 1e9:.3f} s after {at / 1e9:.3f} s" for g, at in t.gaps) or "-"
        lines.append(
            f"  {t.topic}  [{t.type}]  {t.count} msgs  {t.duration_s:.2f} s  {t.rate_hz:.2f} Hz"
            f"  largest gaps: {gaps}"
        )
    lines.append(
        f"frames: {r.frames} images"
        + (f", {r.frames_read} read and decoded" if r.frames_read else "")
    )
    s = r.labels
    if s.frames == 0:
        lines.append("labels: none — this recording has no door labels (pass --labels FILE.jsonl)")
    else:
        lines += [
            f"labels ({s.source}): {s.frames} labelled frames, {s.doors} door labels of "
            f"{len(s.door_ids)} doors",
            f"  patterns: {_counts(s.patterns, tuple(PATTERNS))}  (none = not detectable)",
            f"  states: {_counts(s.states, DOOR_STATES)}",
            f"  robot: {_counts(s.sides, tuple(SIDE_NAMES.values()))} (door labels; inside the "
            f"door's room in {s.frames_inside} frames)",
            f"  distractors: {_counts(s.distractors)}",
            f"  sequences: {_counts(s.sequences)}",
        ]
    lines += [f"  {note}" for note in r.label_notes]
    lines.append("damage:" if r.damaged else "damage: none")
    lines += [f"  {line}" for line in r.damage] if r.damaged else []
    return "\n".join(lines)


__all__ = ["Inspection", "format_inspection", "inspect", "label_stats"]
