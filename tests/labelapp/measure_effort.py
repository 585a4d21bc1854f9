"""Clicks and key presses per frame to label a simulated recording to the simulator's labels,
with proposals on and off, scripted through the browser test's machinery (the figure in the
README's "Labelling" part).

    doorbench simulate --scenario corridor --frames 50 --out /tmp/c50.mcap
    python tests/labelapp/measure_effort.py /tmp/c50.mcap

The scripted labeller labels every door the evaluation counts (``evaluate.matching.counted``:
one a perfect line extractor would see, ``pattern != ''``, within ``max_distance_m``, 3 m;
farther doors are neither hits nor misses, so a team labels what counts): its visible posts
and lintel, with each post's bearing within ``TOLERANCE_DEG`` of the simulator's, its state,
double door and double lines, and one id per simulated door across the recording. It does
what a careful person would: with proposals, it accepts those that already fit (Enter when
all do, else a click on each), accepts and drags a post end where a proposal is off, draws
the doors nobody proposed, and fixes attributes with their keys; without proposals it draws
every door. A mouse action (click or drag) counts one, so does a key press; moving to the
next frame counts too. At the end the label file is checked against the simulator's labels,
and any mismatch is printed.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from labelapp_browser import Labeller, Server, browser_page  # noqa: E402

from doorbench.camera import OmniCamera  # noqa: E402
from doorbench.data.hand_labels import read_hand_labels  # noqa: E402
from doorbench.data.reader import open_recording  # noqa: E402
from doorbench.evaluate.matching import MatchParams  # noqa: E402
from doorbench.records import DoorLabel  # noqa: E402

TOLERANCE_DEG = 1.0
STATE_KEYS = {"closed": "1", "open": "2", "ajar": "3"}


def bearing(camera: OmniCamera, seg: list[float] | tuple[float, ...]) -> float:
    b = camera.bearing(np.array([[seg[0], seg[1]], [seg[2], seg[3]]], float))
    return float(math.atan2(np.sin(b).sum(), np.cos(b).sum()))


def gap(a: float, b: float) -> float:
    return abs(math.degrees(math.remainder(a - b, 2 * math.pi)))


def parts(t: DoorLabel) -> tuple[list[tuple[float, ...] | None], tuple[float, ...] | None]:
    posts = [
        (s.u0, s.v0, s.u1, s.v1) if t.post_visible[k] else None
        for k, s in enumerate(t.post_segment)
    ]
    s = t.lintel_segment
    return posts, (s.u0, s.v0, s.u1, s.v1) if t.lintel_visible else None


def fit(camera: OmniCamera, t: DoorLabel, door: dict[str, Any]) -> list[int] | None:
    """Posts of a page door to move for it to be ``t`` (``[]``: it fits), None if its parts
    differ (another number of posts, a lintel more or less)."""
    posts, lintel = parts(t)
    if [p is None for p in posts] != [p is None for p in door["post_segment"]]:
        return None
    if (lintel is None) != (door["lintel_segment"] is None):
        return None
    return [
        k
        for k, p in enumerate(posts)
        if p is not None
        and gap(bearing(camera, p), bearing(camera, door["post_segment"][k])) > TOLERANCE_DEG * 0.8
    ]


def cycle_presses(have: bool | None, want: bool) -> int:
    order = [False, True, None]  # the page's cycle
    return (order.index(want) - order.index(have)) % 3


def label_frame(
    lab: Labeller, camera: OmniCamera, targets: list[DoorLabel], ids: dict[str, str]
) -> None:
    proposals = lab.state("S.proposals")
    chosen: dict[int, tuple[str, list[int]]] = {}  # target -> (proposal id, posts to move)
    used: set[str] = set()
    for i, t in enumerate(targets):
        best = None
        for p in proposals:
            if p["door"]["id"] in used:
                continue
            moves = fit(camera, t, p["door"])
            if moves is None:
                continue
            err = max(
                (
                    gap(bearing(camera, a), bearing(camera, b))
                    for a, b in zip(parts(t)[0], p["door"]["post_segment"], strict=True)
                    if a is not None
                ),
                default=0.0,
            )
            if err < 15 and (best is None or err < best[0]):
                best = (err, p["door"]["id"], moves)
        if best is not None:
            chosen[i] = (best[1], best[2])
            used.add(best[1])
    page_door: dict[int, str] = {}  # target -> page door id
    if len(chosen) == len(targets) == len(proposals) and not any(m for _, m in chosen.values()):
        lab.key("Enter")  # everything offered is right (or nothing offered, nothing there)
        page_door = {i: pid for i, (pid, _) in chosen.items()}
    else:
        if not targets:
            for _ in proposals:
                lab.key("x")
            lab.key("Enter")
        for i, (pid, moves) in chosen.items():
            offered = [p["door"]["id"] for p in lab.state("S.proposals")]
            lab.button(f"#proposals li:nth-child({offered.index(pid) + 1}) button >> nth=0")
            page_door[i] = pid
            door = lab.state("S.doors")[-1]
            for k in moves:  # drag the post's foot onto the simulator's
                want = parts(targets[i])[0][k]
                have = door["post_segment"][k]
                assert want is not None
                lab.drag((have[2], have[3]), (want[2], want[3]))
        for i, t in enumerate(targets):
            if i in chosen:
                continue
            posts, lintel = parts(t)
            lab.key("p")
            for seg in (*posts, lintel):
                if seg is None:
                    lab.key("s")
                else:
                    lab.click(seg[0], seg[1])
                    lab.click(seg[2], seg[3])
            page_door[i] = lab.state("S.doors")[-1]["id"]
    # attributes and ids, door by door
    for i, t in enumerate(targets):
        doors = lab.state("S.doors")
        at = [d["id"] for d in doors].index(page_door[i])
        d = doors[at]
        if lab.state("S.selected") != {"kind": "door", "i": at}:
            lab.button(f"#doors li:nth-child({at + 1}) > span >> nth=0")
        want_id = ids.get(t.id)
        if want_id is None:
            taken = set(ids.values())
            want_id = d["id"] if d["id"] not in taken else f"door{len(taken) + 100}"
            ids[t.id] = want_id
        if d["id"] != want_id:
            holder = (
                [x["id"] for x in doors].index(want_id)
                if want_id in [x["id"] for x in doors]
                else -1
            )
            if holder >= 0:  # another door here has that id for now: give it a spare one
                spare = f"spare{i}"
                lab.type_id(holder, spare)
                page_door.update({j: spare for j, pid in page_door.items() if pid == want_id})
            lab.type_id(at, want_id)
            page_door[i] = want_id
        if d["state"] != t.state:
            lab.key(STATE_KEYS[t.state])
        for key, have, want in [
            ("b", d["double_door"], t.double_door),
            *[
                ("jk"[k], d["post_double"][k], t.post_double[k])
                for k in range(2)
                if t.post_visible[k]
            ],
            *([("l", d["lintel_double"], t.lintel_double)] if t.lintel_visible else []),
        ]:
            for _ in range(cycle_presses(have, want)):
                lab.key(key)


def mismatches(
    camera: OmniCamera, labels: Path, truth: dict[int, list[DoorLabel]], ids: dict[str, str]
) -> list[str]:
    got = read_hand_labels(labels)
    out = []
    for stamp, targets in truth.items():
        if stamp not in got:
            out.append(f"{stamp}: not labelled")
            continue
        doors = {d.id: d for d in got[stamp].doors}
        if len(doors) != len(targets):
            out.append(f"{stamp}: {len(doors)} doors, the simulator has {len(targets)}")
        for t in targets:
            d = doors.get(ids.get(t.id, ""))
            if d is None:
                out.append(f"{stamp}: {t.id} missing")
                continue
            posts, lintel = parts(t)
            for k in range(2):
                if (posts[k] is None) != (d.posts[k] is None):
                    out.append(f"{stamp}: {t.id} post {k} visibility")
                elif posts[k] is not None:
                    e = gap(bearing(camera, posts[k]), bearing(camera, d.posts[k]))  # type: ignore[arg-type]
                    if e > TOLERANCE_DEG:
                        out.append(f"{stamp}: {t.id} post {k} off by {e:.2f} deg")
                    if d.post_double[k] != t.post_double[k]:
                        out.append(f"{stamp}: {t.id} post {k} double")
            if (lintel is None) != (d.lintel is None):
                out.append(f"{stamp}: {t.id} lintel visibility")
            elif lintel is not None and d.lintel_double != t.lintel_double:
                out.append(f"{stamp}: {t.id} lintel double")
            if d.state != t.state or d.double_door != t.double_door:
                out.append(f"{stamp}: {t.id} state or double door")
    return out


def measure(recording: Path, proposals: bool, workdir: Path) -> dict[str, Any]:
    rec = open_recording(recording)
    camera = rec.camera
    frames = [(f.index, f.stamp_ns, f.labels) for f in rec.frames()]
    counted = MatchParams().max_distance_m
    truth = {
        stamp: [d for d in (labels.doors if labels else ()) if d.pattern and d.distance <= counted]
        for _, stamp, labels in frames
    }
    out = workdir / f"labels-{'on' if proposals else 'off'}.jsonl"
    server = Server(recording, out, *([] if proposals else ["--no-proposals"]))
    ids: dict[str, str] = {}
    try:
        with browser_page() as page:
            lab = Labeller(page, server.url)
            for pos, (_, stamp, _) in enumerate(frames):
                if pos:
                    lab.key("ArrowRight")
                label_frame(lab, camera, truth[stamp], ids)
            lab.saved()
            errors = list(page.errors)  # type: ignore[attr-defined]
    finally:
        server.stop()
    n = len(frames)
    return {
        "frames": n,
        "doors": sum(len(v) for v in truth.values()),
        "clicks": lab.clicks,
        "keys": lab.keys,
        "per_frame": (lab.clicks + lab.keys) / n,
        "mismatches": mismatches(camera, out, truth, ids),
        "page_errors": errors,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("recording", type=Path)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for proposals in (True, False):
            r = measure(args.recording, proposals, Path(tmp))
            print(
                f"proposals {'on ' if proposals else 'off'}: {r['frames']} frames, "
                f"{r['doors']} door labels: {r['clicks']} clicks + {r['keys']} keys = "
                f"{r['per_frame']:.2f} per frame; mismatches with the simulator's labels: "
                f"{len(r['mismatches'])}; page errors: {len(r['page_errors'])}",
                flush=True,
            )
            for m in r["mismatches"][:10] + r["page_errors"][:5]:
                print("   ", m)
    return 0


if __name__ == "__main__":
    sys.exit(main())
