"""The labelling page in a real browser: a person's session ends up, exactly, in the file.

The recording is the small one of tests/evaluate (one door, odometry), written unlabelled.
The expected records are built from what the person did, independently of the page: the
detector's doors on the frames whose proposals were accepted, the points clicked (posts
snapped to the radial line through the centre by the mean of their two angles), the state
keys pressed; ``data.hand_labels`` turns them into records.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from eval_recording import CAMERA, write_recording
from labelapp_browser import CHROMIUM, Labeller, Server, browser_page

from doorbench.data.hand_labels import HandDoor, HandFrame, frame_record, read_hand_labels
from doorbench.data.reader import open_recording
from doorbench.detect.pipeline import DetectorParams, detect
from doorbench.labelling.proposals import detection_door

pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason=f"no Chromium at {CHROMIUM}")


def radial(seg, cx=CAMERA.cx, cy=CAMERA.cy):
    """The page's rule for a post, computed here: both ends at the mean of their angles."""
    a0 = math.atan2(seg[1] - cy, seg[0] - cx)
    a1 = math.atan2(seg[3] - cy, seg[2] - cx)
    a = math.atan2(math.sin(a0) + math.sin(a1), math.cos(a0) + math.cos(a1))
    r0, r1 = math.hypot(seg[0] - cx, seg[1] - cy), math.hypot(seg[2] - cx, seg[3] - cy)
    return (
        cx + r0 * math.cos(a),
        cy + r0 * math.sin(a),
        cx + r1 * math.cos(a),
        cy + r1 * math.sin(a),
    )


def close(actual, expected, where="record"):
    """Parsed JSON equal, image points to the 1/1000 px they are kept to."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and actual.keys() == expected.keys(), where
        for k in expected:
            close(actual[k], expected[k], f"{where}.{k}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            close(a, e, f"{where}[{i}]")
    elif isinstance(expected, float) and not isinstance(expected, bool):
        assert actual == pytest.approx(expected, abs=2e-3), where
    else:
        assert actual == expected, where


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    return write_recording(tmp_path_factory.mktemp("rec") / "rec.mcap", frames=6, labelled=False)


def test_a_labelling_session_in_the_browser(recording: Path, tmp_path: Path) -> None:
    labels = tmp_path / "hand.jsonl"
    rec = open_recording(recording)
    frames = list(rec.frames())
    dets = [detect(f.image, CAMERA, DetectorParams()) for f in frames[:3]]
    assert len(dets[0]) == 1 and len(dets[1]) == 1, "the test door is found on frames 0 and 1"
    server = Server(recording, labels)
    try:
        with browser_page() as page:
            lab = Labeller(page, server.url)
            assert lab.frame == 0
            # frame 0: accept the detector's door; frame 1: accept it again (carried id)
            lab.key("a")
            lab.key("ArrowRight")
            assert lab.frame == 1
            assert lab.state("S.proposals.map(p => [p.door.id, p.source])") == [
                ["door1", "detector+previous"]
            ]
            lab.key("a")
            lab.key("0")  # its state: unknown
            # frame 2: draw a door by clicks on the other side, try "ajar", undo it
            lab.key("ArrowRight")
            clicks = [
                (120.0, 150.0),
                (60.0, 110.0),
                (135.0, 230.0),
                (70.0, 270.0),
                (118.0, 160.0),
                (131.0, 222.0),
            ]
            lab.key("p")
            img = [lab.click(u, v) for u, v in clicks]
            lab.key("3")
            lab.key("z")
            assert lab.state("S.doors.map(d => d.state)") == ["closed"]
            # step about with the keyboard: back, forward, next unlabelled
            lab.key("ArrowLeft")
            assert lab.frame == 1
            lab.key("ArrowRight")
            lab.key("n")
            assert lab.frame == 3
            assert page.locator("#progress").text_content() == "rec: 3/6"
            assert page.errors == []  # type: ignore[attr-defined]

            # the file holds exactly what was done
            drawn = HandDoor(
                "door2",
                (radial((*img[0], *img[1])), radial((*img[2], *img[3]))),
                (*img[4], *img[5]),
                state="closed",
            )
            accepted = [detection_door(dets[k][0], "door1") for k in (0, 1)]
            accepted = [
                HandDoor(
                    d.id,
                    tuple(radial(p) if p else None for p in d.posts),
                    d.lintel,
                    d.post_double,
                    d.lintel_double,
                    d.double_door,
                    state,
                )
                for d, state in zip(accepted, ("closed", None), strict=True)
            ]
            expected = [
                frame_record(HandFrame(frames[0].stamp_ns, (accepted[0],), "rec"), CAMERA),
                frame_record(HandFrame(frames[1].stamp_ns, (accepted[1],), "rec"), CAMERA),
                frame_record(HandFrame(frames[2].stamp_ns, (drawn,), "rec"), CAMERA),
            ]
            written = [json.loads(line) for line in labels.read_text().splitlines()]
            close(written, expected)
            assert written[1]["doors"][0]["state"] is None

            # one more change, acknowledged, then the server is killed at once
            lab.key("Enter")  # frame 3: accept all it offers
            lab.saved()
            shown = lab.state("S.doors.map(d => d.id)")
            server.kill()
        after = read_hand_labels(labels)
        assert len(after) == 4
        assert [d.id for d in after[frames[3].stamp_ns].doors] == shown != []
    finally:
        server.stop()
