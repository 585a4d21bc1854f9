"""Recordings in and out: the table of sensor streams, message definitions, containers (MCAP,
rosbag2, ROS 1, image folders, video), the writer, the streaming frame reader, the recording
spec every command builds, and external JSON Lines labels."""

from doorbench.data.reader import Recording, open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.data.topics import Topics
from doorbench.data.writer import RecordingWriter

__all__ = ["Recording", "RecordingSpec", "RecordingWriter", "Topics", "open_recording"]
