"""Posada §3: door localisation and tracking, door state, traversal.

- :mod:`.motion`: odometry motion model, eq. (3) (Thrun et al. 2005, §5.4).
- :mod:`.triangulation`: door posts and door pose from two views, eqs. (4)-(7); door-frame
  conventions shared with the labels.
- :mod:`.ekf`: the EKF of the robot pose in the door frame, eq. (8).
- :mod:`.tracker`: door hypotheses over frames, confirmation and rejection (§4), one EKF each.
- :mod:`.state`: open or closed from texture, range scan as failsafe (§3.2).
- :mod:`.servo`: the visual-servo turn-rate law for the traversal (§3.2).
"""

from doorbench.track.ekf import DoorEkf, EkfParams
from doorbench.track.state import DoorStateParams, door_state
from doorbench.track.tracker import TrackerParams, TrackResult, track_sequence

__all__ = [
    "DoorEkf",
    "DoorStateParams",
    "EkfParams",
    "TrackResult",
    "TrackerParams",
    "door_state",
    "track_sequence",
]
