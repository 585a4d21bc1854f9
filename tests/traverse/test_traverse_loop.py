"""Closed-loop episodes against geometry the tests build: a corridor with one door."""

from __future__ import annotations

import dataclasses
import io
import json
import math
from pathlib import Path

import pytest
from PIL import Image
from rosbags.highlevel import AnyReader

from doorbench.cli import main
from doorbench.evaluate.traversal import summarise
from doorbench.records import Pose2D
from doorbench.report.html import render_html
from doorbench.report.traversal import ANIMATION_STEP, PerceptionRun, traversal_sections
from doorbench.sim.world import Corridor, Door, World
from doorbench.track.servo import ServoParams
from doorbench.traverse.episodes import EpisodeSpec
from doorbench.traverse.loop import EpisodeResult, run_episode, unicycle
from doorbench.traverse.params import TraverseParams
from doorbench.traverse.recording import CMD_TOPIC, TRACKS_TOPIC

DOOR_X, WIDTH = 2.6, 0.9
PARAMS = TraverseParams()
START = Pose2D(1.6, 0.0, 0.0)  # 1 m before the door centre, on the midline, along the corridor


def spec(state: str = "open", start: Pose2D = START, phase: str = "approach") -> EpisodeSpec:
    door = Door(id="T", side="left", x=DOOR_X, width=WIDTH, recess=0.12, state=state)
    world = World(name="test", corridor=Corridor(length=6.0, width=2.0), doors=(door,))
    return EpisodeSpec(0, 0, world, "T", start, None, phase)


@pytest.fixture(scope="module")
def closed(tmp_path_factory: pytest.TempPathFactory) -> tuple[EpisodeResult, Path]:
    out = tmp_path_factory.mktemp("closed")
    result = run_episode(spec("closed"), PARAMS, "oracle", out=out, recording="closed.mcap")
    return result, out / "closed.mcap"


def test_unicycle_arc_by_hand() -> None:
    # a quarter circle of radius 1 m: from the origin heading +x to (1, 1) heading +y
    end = unicycle(Pose2D(0.0, 0.0, 0.0), math.pi / 2, math.pi / 2, 1.0)
    assert end.x == pytest.approx(1.0) and end.y == pytest.approx(1.0)
    assert end.theta == pytest.approx(math.pi / 2)


def test_aligned_start_passes_with_the_geometric_margin() -> None:
    r = run_episode(spec(), PARAMS, "oracle")
    assert r.outcome == "passed" and r.correct and r.contact == ""
    margin = (WIDTH - PARAMS.robot.width) / 2
    assert r.min_clearance == pytest.approx(margin, abs=0.03)
    assert abs(r.stop_offset) < 0.02  # stopped level with the door centre (§3.2)
    assert r.phases[-1] == "traverse"


def test_start_off_the_centreline_converges() -> None:
    # facing the door (Fig. 5 C), 0.3 m along the wall off its centre, 1 m from the wall
    r = run_episode(
        spec(start=Pose2D(DOOR_X + 0.3, 0.0, math.pi / 2), phase="check"), PARAMS, "oracle"
    )
    assert r.outcome == "passed"
    assert abs(r.threshold_offset) < 0.05


def test_closed_door_is_refused(closed: tuple[EpisodeResult, Path]) -> None:
    r, _ = closed
    assert r.outcome == "refused" and r.verdict == "closed" and r.correct
    assert math.isnan(r.min_clearance)  # never traversed


def test_no_servo_collides() -> None:
    still = dataclasses.replace(PARAMS, servo=ServoParams(heading_gain=0.0, symmetry_gain=0.0))
    start = Pose2D(DOOR_X + 0.2, 0.0, math.pi / 2 - math.radians(25))  # heading 25° off
    r = run_episode(spec(start=start, phase="check"), still, "oracle")
    assert r.outcome == "collision" and r.contact in ("post", "wall")
    assert not r.correct


def test_episode_recording_opens_in_rosbags(closed: tuple[EpisodeResult, Path]) -> None:
    r, path = closed
    with AnyReader([path]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert topics[CMD_TOPIC] == "geometry_msgs/msg/Twist"
        assert topics[TRACKS_TOPIC] == "doorbench_msgs/msg/DoorTracks"
        assert topics["/omni/image/compressed"] == "sensor_msgs/msg/CompressedImage"
        twists = [
            reader.deserialize(raw, c.msgtype)
            for c, _, raw in reader.messages(
                [c for c in reader.connections if c.topic == CMD_TOPIC]
            )
        ]
        phases = [
            reader.deserialize(raw, c.msgtype).phase
            for c, _, raw in reader.messages(
                [c for c in reader.connections if c.topic == TRACKS_TOPIC]
            )
        ]
    # one command a frame, the ones the loop drove with; the phases it went through
    assert [(t.linear.x, t.angular.z) for t in twists] == list(r.commands)
    assert tuple(phases) == r.phases


def test_doorbench_eval_reads_an_episode(
    closed: tuple[EpisodeResult, Path], tmp_path: Path
) -> None:
    r, path = closed
    assert main(["eval", str(path), "--out", str(tmp_path), "--workers", "1", "--no-progress"]) == 0
    figures = json.loads((tmp_path / "metrics.json").read_text())
    assert figures["frames"] == figures["labelled_frames"] == r.frames


def test_report_animates_a_recorded_episode(closed: tuple[EpisodeResult, Path]) -> None:
    r, path = closed
    summary = summarise([r], PARAMS.passing, PARAMS.robot.width)
    run = PerceptionRun(summary, (r,), (spec("closed"),), path.parent)
    (section,) = traversal_sections([run], PARAMS)
    (animation,) = section.subsections[0].figures
    assert animation.mime == "image/gif" and animation.png.startswith(b"GIF8")
    with Image.open(io.BytesIO(animation.png)) as gif:  # every third frame of the episode
        assert gif.n_frames == len(range(0, r.frames, ANIMATION_STEP))
    assert "data:image/gif;base64," in render_html("t", [section], [])
