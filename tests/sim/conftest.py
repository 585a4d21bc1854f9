"""Fixtures of the simulator tests (helpers live in sim_worlds.py: conftest modules of other
test folders would clash with an import of this one)."""

import pytest
from sim_worlds import flush_door as _flush_door

from doorbench.sim.world import Door


@pytest.fixture
def flush_door() -> Door:
    return _flush_door()
