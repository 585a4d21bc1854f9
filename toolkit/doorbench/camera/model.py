"""What every stage may ask of an omni camera, whatever its model: pixel <-> ray, bearing,
elevation, and the rig (image size, usable ring, mount height, which way the centre looks,
yaw).

Frames. The *robot* frame has x forward, y left, z up. The camera axis is vertical; the rig
says which end of it the image centre sees (``centre_up``) and how the image is turned about
it (``yaw``: the bearing seen along the image's +u axis). A model's own *camera* frame has x
along +u, y along +v and z along the ray seen at the image centre, so a vertical world line
images as a radial line through the centre and a pixel's angle about the centre gives the
bearing of its ray. In Posada's rig the centre sees upward: lintels lie nearer the centre than
the posts' feet, and the paper's radius thresholds (§2.2, 17-28 % of the radius) assume it.

A model implements :meth:`Camera.lift` and :meth:`Camera.project` in its camera frame and
names its centre; everything else (the rig's turn, bearings, elevations, the usable ring)
is here, once. All methods are vectorised over arrays of any shape (last axis =
coordinates).
"""

from __future__ import annotations

import dataclasses
import json
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from doorbench.errors import DoorbenchError

#: Every concrete model, by its metadata name (filled as the model classes are defined).
MODELS: dict[str, type[Camera]] = {}

#: The rig fields every model carries, in the order a person reads them.
RIG_FIELDS = ("width", "height", "mount_height_m", "centre_up", "yaw", "radius", "blind_radius")


@dataclass(frozen=True)
class Rig:
    """What a calibration file does not say about the robot: any field may be unknown (None).

    ``yaw`` in radians; lengths in pixels unless named ``_m``.
    """

    width: int | None = None
    height: int | None = None
    mount_height_m: float | None = None  # the single viewpoint above the floor
    centre_up: bool | None = None  # the image centre sees upward (Posada's rig)
    yaw: float | None = None  # bearing (rad) of the ray seen along the image's +u axis
    radius: float | None = None  # usable image radius (outer border of the mirror), px
    blind_radius: float | None = None  # the catadioptric blind centre, px

    def given(self) -> dict[str, Any]:
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}

    def over(self, other: Rig) -> Rig:
        """This rig's known values, the other's where this one does not know."""
        return dataclasses.replace(other, **self.given())


class Camera(ABC):
    """The camera-model interface. Concrete models are frozen dataclasses that carry the rig
    fields (:data:`RIG_FIELDS`) beside their intrinsics."""

    model: ClassVar[str]  # the name in metadata records and camera files
    width: int
    height: int
    mount_height_m: float
    centre_up: bool
    yaw: float
    radius: float
    blind_radius: float

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "model" in cls.__dict__:
            MODELS[cls.model] = cls

    # ---- the model -------------------------------------------------------------------------
    @property
    @abstractmethod
    def centre(self) -> tuple[float, float]:
        """The image centre (u, v): where the camera axis lands; bearings are angles about it."""

    @abstractmethod
    def lift(self, uv: np.ndarray) -> np.ndarray:
        """Rays (camera frame, any length > 0) of pixels ``uv[..., 2]``."""

    @abstractmethod
    def project(self, v: np.ndarray) -> np.ndarray:
        """Pixels of camera-frame rays ``v[..., 3]``."""

    @abstractmethod
    def intrinsics(self) -> dict[str, Any]:
        """The model's own parameters (JSON-able), as the model's constructor names them."""

    def describe(self) -> str:
        """One line for a person: the model and its size."""
        return f"{self.width}x{self.height} {self.model} model, radius {self.radius:g} px"

    # ---- the rig ---------------------------------------------------------------------------
    @property
    def rig(self) -> Rig:
        return Rig(**{k: getattr(self, k) for k in RIG_FIELDS})

    def with_rig(self, rig: Rig) -> Camera:
        """The same intrinsics on another rig (the rig's known values replace this one's)."""
        return dataclasses.replace(self, **rig.given())  # type: ignore[type-var]

    def to_camera(self, v: np.ndarray) -> np.ndarray:
        """Robot-frame vectors into the camera frame (turn by -yaw, flip if centre down)."""
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        x, y = c * x + s * y, -s * x + c * y
        if not self.centre_up:
            y, z = -y, -z
        return np.stack([x, y, z], axis=-1)

    def to_robot(self, v: np.ndarray) -> np.ndarray:
        """Camera-frame vectors into the robot frame: the inverse of :meth:`to_camera`."""
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        if not self.centre_up:
            y, z = -y, -z
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.stack([c * x - s * y, s * x + c * y, z], axis=-1)

    # ---- pixel <-> ray ---------------------------------------------------------------------
    def pixel_to_ray(self, uv: np.ndarray) -> np.ndarray:
        """Unit rays (robot frame) of pixels ``uv[..., 2]``."""
        v = self.lift(np.asarray(uv, dtype=float))
        return self.to_robot(v / np.linalg.norm(v, axis=-1, keepdims=True))

    def ray_to_pixel(self, rays: np.ndarray) -> np.ndarray:
        """Pixels of rays or points ``rays[..., 3]`` (robot frame, from the viewpoint)."""
        return self.project(self.to_camera(np.asarray(rays, dtype=float)))

    def point_to_pixel(self, p_robot: np.ndarray) -> np.ndarray:
        """Pixels of 3-D points in the robot frame with z measured from the floor."""
        p = np.array(p_robot, dtype=float, copy=True)
        p[..., 2] -= self.mount_height_m
        return self.ray_to_pixel(p)

    def bearing(self, uv: np.ndarray) -> np.ndarray:
        """Bearing (rad, robot frame, CCW from forward, in (-pi, pi]) of pixels."""
        ray = self.pixel_to_ray(uv)
        return np.arctan2(ray[..., 1], ray[..., 0])

    def elevation(self, uv: np.ndarray) -> np.ndarray:
        """Elevation (rad above the horizontal) of the rays of pixels."""
        ray = self.pixel_to_ray(uv)
        return np.arcsin(np.clip(ray[..., 2], -1.0, 1.0))

    def pixel_of(self, bearing: np.ndarray | float, elevation: np.ndarray | float) -> np.ndarray:
        """Pixel of the ray with this bearing and elevation."""
        b, e = np.broadcast_arrays(np.asarray(bearing, float), np.asarray(elevation, float))
        ray = np.stack([np.cos(e) * np.cos(b), np.cos(e) * np.sin(b), np.sin(e)], axis=-1)
        return self.ray_to_pixel(ray)

    # ---- radii (the paper's thresholds are fractions of the image radius) -------------------
    def radius_of(self, uv: np.ndarray) -> np.ndarray:
        """Distance (px) of pixels from the image centre."""
        uv = np.asarray(uv, dtype=float)
        cx, cy = self.centre
        return np.hypot(uv[..., 0] - cx, uv[..., 1] - cy)

    def radius_of_elevation(self, elevation: np.ndarray | float) -> np.ndarray:
        """Image radius (px) at which rays of this elevation land, for the bearing seen along
        the image's +u axis (the same all round for a radially symmetric model)."""
        e = np.asarray(elevation, dtype=float)
        return self.radius_of(self.pixel_of(np.full_like(e, self.yaw), e))

    def elevation_of_radius(self, radius: np.ndarray | float) -> np.ndarray:
        """Inverse of :meth:`radius_of_elevation`."""
        r = np.asarray(radius, dtype=float)
        cx, cy = self.centre
        uv = np.stack([cx + r, np.full_like(r, cy)], axis=-1)
        return self.elevation(uv)

    def elevation_range(self) -> tuple[float, float]:
        """Lowest and highest elevation (rad) the usable ring sees."""
        a = float(self.elevation_of_radius(self.radius))
        b = float(self.elevation_of_radius(self.blind_radius))
        return min(a, b), max(a, b)

    def pixel_grid(self) -> np.ndarray:
        """(height, width, 2) array of pixel centres (u, v)."""
        v, u = np.mgrid[0 : self.height, 0 : self.width].astype(float)
        return np.stack([u, v], axis=-1)

    def usable_mask(self) -> np.ndarray:
        """Pixels between the blind centre and the outer border."""
        r = self.radius_of(self.pixel_grid())
        return (r >= self.blind_radius) & (r <= self.radius)

    # ---- serialisation (MCAP metadata record: str -> str) ----------------------------------
    def to_metadata(self) -> dict[str, str]:
        params = {**self.intrinsics(), **dataclasses.asdict(self.rig)}
        return {"model": self.model, "params": json.dumps(params, sort_keys=True)}

    @staticmethod
    def from_metadata(meta: dict[str, str], where: str = "camera metadata") -> Camera:
        """The camera of a metadata record (any model), or a clear error naming ``where``."""
        name = meta.get("model")
        if name not in MODELS:
            raise DoorbenchError(
                f"{where}: camera model {name!r} is not supported (expected one of "
                f"{', '.join(sorted(MODELS))})"
            )
        try:
            raw = json.loads(meta["params"])
        except (KeyError, json.JSONDecodeError) as exc:
            raise DoorbenchError(f"{where}: camera parameters do not parse ({exc})") from exc
        return build(MODELS[name], raw, where)


def build(cls: type[Camera], raw: dict[str, Any], where: str) -> Camera:
    """``cls(**raw)`` with lists made tuples, or an error naming unknown or missing keys."""
    known = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(raw) - known)
    if unknown:
        raise DoorbenchError(f"{where}: unknown camera parameter(s) {', '.join(unknown)}")
    args = {k: tuple(v) if isinstance(v, list) else v for k, v in raw.items()}
    try:
        camera = cls(**args)
    except TypeError as exc:
        raise DoorbenchError(f"{where}: {cls.model} camera: {exc}") from exc
    check_rig(camera, where)
    return camera


def check_rig(camera: Camera, where: str) -> None:
    """A clear error for a rig no stage can work with."""
    problems = []
    if camera.width < 1 or camera.height < 1:
        problems.append(f"image size {camera.width}x{camera.height}")
    if not 0.0 <= camera.blind_radius < camera.radius:
        problems.append(
            f"blind radius {camera.blind_radius:g} px must be >= 0 and below the usable radius "
            f"{camera.radius:g} px"
        )
    if not camera.mount_height_m > 0.0:
        problems.append(f"mount height {camera.mount_height_m:g} m must be above the floor")
    if not problems:
        t = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
        cx, cy = camera.centre
        rim = np.stack([cx + camera.radius * np.cos(t), cy + camera.radius * np.sin(t)], -1)
        if not np.isfinite(camera.pixel_to_ray(rim)).all():
            problems.append(
                f"the usable radius {camera.radius:g} px reaches beyond where the "
                f"{camera.model} model has rays (give a smaller radius)"
            )
    if problems:
        raise DoorbenchError(f"{where}: bad rig: {'; '.join(problems)}")
