"""A sensor stream added in this file alone (a sonar range, ``sensor_msgs/msg/Range``) is
written by the writer, read back into frames by the reader and named on the command line,
with no edit to doorbench's files."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from data_recordings import make_frame

from doorbench.camera import OmniCamera
from doorbench.data import messages as m
from doorbench.data.arguments import add_recording_arguments, topics_from_args
from doorbench.data.reader import open_recording
from doorbench.data.streams import STREAMS, Stream, register_stream
from doorbench.data.writer import RecordingWriter
from doorbench.errors import DoorbenchError

RANGE = "sensor_msgs/msg/Range"


def range_msg(stamp_ns: int, metres: float) -> Any:
    return m.typestore().types[RANGE](
        header=m.header(stamp_ns, "sonar"), radiation_type=0, field_of_view=0.5,
        min_range=0.1, max_range=4.0, range=metres,
    )  # fmt: skip


@pytest.fixture
def sonar() -> Iterator[Stream]:
    stream = register_stream(
        Stream(
            "sonar",
            "/sonar/front",
            RANGE,
            "side",
            decode=lambda msg, stamp: (stamp, float(msg.range)),
            encode=lambda t, value: (value[0], range_msg(value[0], value[1])),
        )
    )
    yield stream
    del STREAMS["sonar"]


def test_registered_stream_is_written_and_read_into_frames(tmp_path: Path, sonar: Stream) -> None:
    path = tmp_path / "sonar.mcap"
    frames = [make_frame(i) for i in range(6)]
    for i, f in enumerate(frames):
        if i != 3:  # frame 3 has no sonar reading near it
            f.extra = {"sonar": (f.stamp_ns + 10_000_000, 0.5 + 0.25 * i)}
    with RecordingWriter(path, OmniCamera.fitted(64), {}, image_format="png") as w:
        for f in frames:
            w.write_frame(f)
    rec = open_recording(path)
    assert rec.topic_counts()["/sonar/front"] == 5
    assert rec.topic_types()["/sonar/front"] == RANGE
    got = list(rec.frames())
    assert [f.extra.get("sonar") for f in got] == [f.extra.get("sonar") for f in frames]
    assert "no-sonar-within-tolerance" in got[3].flags and not got[2].flags
    assert got[2].odom == frames[2].odom  # the core streams are untouched


def test_registered_stream_topic_is_an_option(tmp_path: Path, sonar: Stream) -> None:
    parser = argparse.ArgumentParser()
    add_recording_arguments(parser)
    args = parser.parse_args([str(tmp_path), "--sonar-topic", "/rear/sonar"])
    topics = topics_from_args(args)
    assert topics.of("sonar") == "/rear/sonar"
    assert topics.types()["/rear/sonar"] == RANGE


def test_a_stream_needs_a_known_type_and_a_free_name() -> None:
    with pytest.raises(DoorbenchError, match="unknown message type"):
        register_stream(Stream("x", "/x", "nobody_msgs/msg/X", "side", decode=lambda m, s: m))
    with pytest.raises(DoorbenchError, match="already declared"):
        register_stream(Stream("odom", "/o", RANGE, "side", decode=lambda m, s: m))
