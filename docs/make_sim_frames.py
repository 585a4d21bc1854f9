"""Make docs/sim_frames.png: six frames of the default dataset, raw (top row) and with their
labels drawn by the contact sheet (bottom row).

    .venv/bin/doorbench simulate --default --out data/default.mcap --workers 2
    .venv/bin/python docs/make_sim_frames.py
"""

from pathlib import Path

import cv2
import numpy as np

from doorbench.data.contact_sheet import draw_frame
from doorbench.data.reader import open_recording
from doorbench.sim.scenarios import Shot, default_runs, plan
from doorbench.sim.world import default_world

TILE = 256


def _pick(
    shots: list[Shot], sequence: str, x: float | None = None, k: int = -1, pass_index: int = 0
) -> int:
    """A frame of a run: the one nearest to ``x`` along the corridor, else the k-th."""
    run = [s for s in shots if s.sequence == sequence and s.pass_index == pass_index]
    return min(run, key=lambda s: abs(s.pose.x - x)).index if x is not None else run[k].index


def main(recording: str = "data/default.mcap", out: str = "docs/sim_frames.png") -> None:
    world = default_world()
    shots = plan(world, default_runs(world, 0), 0)
    picks = [
        _pick(shots, "corridor-forward", x=11.5),  # mid-corridor, doors at every distance
        _pick(shots, "approach-D1", k=20),  # turned towards a recessed double-edged door
        _pick(shots, "approach-D7", k=19),  # a person standing in front of the door
        _pick(shots, "approach-D9", k=-6),  # an ajar door beside a pillar
        _pick(shots, "two-pass", x=8.0, pass_index=0),  # all doors closed ...
        _pick(shots, "two-pass", x=8.0, pass_index=1),  # ... D8 opened (Lee §4.3)
    ]
    rec = open_recording(recording)
    frames = {f.index: f for f in rec.frames(sorted(picks))}
    top, bottom = [], []
    for i in picks:
        f = frames[i]
        raw = cv2.resize(f.image, (TILE, TILE), interpolation=cv2.INTER_AREA)
        name = f"{f.labels.sequence} pass {f.labels.pass_index}" if f.labels else ""
        cv2.putText(
            raw, name, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA
        )
        top.append(raw)
        bottom.append(draw_frame(f, rec.camera, TILE))
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(out, np.vstack([np.hstack(top), np.hstack(bottom)]))


if __name__ == "__main__":
    main()
