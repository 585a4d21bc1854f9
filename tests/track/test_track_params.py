"""The track stage's parameter objects load from YAML mappings and reject bad values."""

import pytest

from doorbench.errors import DoorbenchError
from doorbench.params import from_mapping, to_mapping
from doorbench.track.ekf import EkfParams
from doorbench.track.servo import ServoParams
from doorbench.track.state import DoorStateParams
from doorbench.track.tracker import TrackerParams


@pytest.mark.parametrize("cls", [EkfParams, TrackerParams, DoorStateParams, ServoParams])
def test_round_trip(cls):
    assert from_mapping(cls, to_mapping(cls())) == cls()


def test_paper_defaults():
    assert EkfParams().measurement_noise == (1.0, 1.0, 0.5)  # Posada §3.1


@pytest.mark.parametrize(
    ("cls", "data", "word"),
    [
        (EkfParams, {"measurement_noise": [1, 0, 1]}, "measurement_noise"),
        (TrackerParams, {"confirm_frames": 0}, "confirm_frames"),
        (DoorStateParams, {"texture_measure": "colour"}, "texture_measure"),
        (ServoParams, {"forward_velocity": -1.0}, "forward_velocity"),
    ],
)
def test_bad_values_name_the_field(cls, data, word):
    with pytest.raises(DoorbenchError, match=word):
        from_mapping(cls, data)
