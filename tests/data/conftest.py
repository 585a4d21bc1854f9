"""Fixtures of the data tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from data_recordings import Written, write_recording


@pytest.fixture
def recording(tmp_path: Path) -> Written:
    """A 40-frame labelled recording with PNG frames (lossless, so images compare exactly)."""
    return write_recording(tmp_path / "rec.mcap", 40)
