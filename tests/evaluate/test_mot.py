"""CLEAR MOT, IDF1 and HOTA of doorbench's tracks, on a run built by hand whose figures are
counted here from the definitions (Bernardin & Stiefelhagen 2008; Ristani et al. 2016)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from doorbench.evaluate.matching import MatchParams
from doorbench.evaluate.mot import mot_table, sequence_data
from doorbench.evaluate.multiframe import RunTracks
from doorbench.evaluate.tables import FrameResult
from doorbench.records import Detection, DoorLabel, FrameLabels
from doorbench.track.tracker import FrameTracks, Track, TrackResult

POSTS = (0.5, 0.7)


def _run(errors_deg: tuple[float, ...], tracks_of: tuple[int, ...]) -> RunTracks:
    """One door 'A' in every frame; one detection per frame, ``errors_deg`` off both posts,
    given to track ``tracks_of[i]`` (each track confirmed at its first frame)."""
    door = DoorLabel("A", POSTS, pattern="d", distance=1.5)
    frames, per_frame = [], []
    for i, (err, track) in enumerate(zip(errors_deg, tracks_of, strict=True)):
        e = math.radians(err)
        det = Detection("d", (True, True), (POSTS[0] + e, POSTS[1] + e))
        labels = FrameLabels(doors=(door,), sequence="s")
        frames.append(FrameResult(i, i * 10**8, labels, None, None, False, (), {"split": (det,)}))
        per_frame.append(FrameTracks(i, i * 10**8, (track,), (), False))
    ids = sorted(set(tracks_of))
    tracks = tuple(
        Track(t, tuple(i for i, k in enumerate(tracks_of) if k == t),
              tuple(0 for k in tracks_of if k == t), tracks_of.index(t), False)
        for t in ids
    )  # fmt: skip
    return RunTracks("s", 0, tuple(frames), "d", TrackResult(tracks, tuple(per_frame)))


def test_an_identity_switch_by_hand() -> None:
    # four frames: track 1 follows door A twice, then track 2 takes over: one switch
    table = mot_table([_run((0, 0, 0, 0), (1, 1, 2, 2))], MatchParams())
    row = table[table.sequence == "COMBINED"].iloc[0]
    assert (row.CLR_TP, row.CLR_FN, row.CLR_FP, row.IDSW) == (4, 0, 0, 1)
    assert pytest.approx(1 - 1 / 4) == row.MOTA  # 1 - (FN + FP + IDSW) / truth
    assert pytest.approx(1.0) == row.MOTP  # exact bearings: similarity 1
    # IDF1: the best one-to-one track-door pairing keeps 2 of 4 frames of each side
    assert (row.IDTP, row.IDFN, row.IDFP) == (2, 2, 2)
    assert pytest.approx(2 * 2 / (2 * 4 + 2 * 4) * 2) == row.IDF1


def test_the_similarity_threshold_is_the_match_tolerance() -> None:
    params = MatchParams()  # 3 degrees
    data = sequence_data(_run((2.9, 3.1), (1, 1)), params)
    sims = [float(s[0, 0]) for s in data["similarity_scores"]]
    assert sims[0] > 0.5 > sims[1]  # within / beyond the 3 degree tolerance
    assert sims[0] == pytest.approx(1 - 2.9 / 6)
    table = mot_table([_run((2.9, 3.1), (1, 1))], params)
    row = table.iloc[-1]
    assert (row.CLR_TP, row.CLR_FN, row.CLR_FP) == (1, 1, 1)


def test_hota_of_a_perfect_track_is_one() -> None:
    row = mot_table([_run((0, 0, 0), (5, 5, 5))], MatchParams()).iloc[-1]
    assert pytest.approx(1.0) == row.HOTA and pytest.approx(1.0) == row.IDF1
    assert np.isclose(row.MOTA, 1.0)
