"""Camera models behind one interface (:class:`Camera`): the unified (Mei) model, Scaramuzza's
polynomial model, and Kalibr's double sphere and extended unified models."""

from doorbench.camera.mei import OmniCamera
from doorbench.camera.model import RIG_FIELDS, Camera, Rig
from doorbench.camera.scaramuzza import ScaramuzzaCamera
from doorbench.camera.sphere import DoubleSphereCamera, EucmCamera

__all__ = [
    "RIG_FIELDS",
    "Camera",
    "DoubleSphereCamera",
    "EucmCamera",
    "OmniCamera",
    "Rig",
    "ScaramuzzaCamera",
]
