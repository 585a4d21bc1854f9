"""Recordings in and out: topics and message definitions, the writer, the damage-surviving
streaming reader, the recording spec every command builds, and external JSON Lines labels."""

from doorbench.data.reader import Recording, open_recording
from doorbench.data.spec import RecordingSpec
from doorbench.data.topics import Topics
from doorbench.data.writer import RecordingWriter

__all__ = ["Recording", "RecordingSpec", "RecordingWriter", "Topics", "open_recording"]
