"""The detector's rig-bound thresholds derived from the camera and door geometry in metres
(``detector.geometry: rig``), so the paper's detector means the same on any omni rig.

Posada's thresholds are fractions of the image radius and pixel counts for the 388 px rig of
§4 (the default :class:`~doorbench.camera.OmniCamera`). :func:`effective_params` turns them,
once per recording, into the thresholds of another camera through the :class:`Camera`
interface only (``radius_of_elevation``, ``elevation_range``):

* the lintel band (§2.2, 17-28 % of the radius): where a lintel at ``door_height_m`` above
  the floor lands seen from the "vicinity" of §3.2 (``vicinity_m``, 1-3 m); the post-top band
  (a lone post's top, §2.3) is that band widened by the corner distance, as the paper's is;
* pixel sizes (split tolerance, minimum length, merge offset, double spacing, Gaussian
  kernel, the margin kept clear of the rim and the blind disc, the spur length pruned)
  scaled by the image's angular resolution at the lintel band against the paper rig's at
  its band; fractions of the radius (lintel lengths, corner tolerances, post length)
  likewise, so they keep their angle.

With ``geometry: paper`` the parameters are used as given (today's detector, bit for bit).
The result is always ``geometry: paper`` (its thresholds are the concrete ones), so applying
it twice changes nothing. Bands the camera cannot see are warned about (:func:`band_warnings`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from doorbench.camera import Camera, OmniCamera
from doorbench.errors import DoorbenchError
from doorbench.params import NonNegative, Positive

if TYPE_CHECKING:
    from doorbench.detect.pipeline import DetectorParams

#: The rig the paper's pixel and radius thresholds were chosen for (Posada §4: 388x388).
PAPER_CAMERA: Camera = OmniCamera()


@dataclass(frozen=True)
class DoorGeometry:
    """Doors and rooms in metres: what the rig derivation and the geometric check assume
    (not in the paper, except the vicinity of §3.2)."""

    vicinity_m: tuple[Positive, Positive] = (1.0, 3.0)  # Posada §3.2: doors 1-3 m away
    lintel_height_m: tuple[Positive, Positive] = (1.9, 2.3)  # door heads (design notes: 2.05)
    single_width_m: tuple[Positive, Positive] = (0.6, 1.15)  # post to post, cases included
    double_width_m: tuple[Positive, Positive] = (1.15, 2.0)
    max_room_height_m: Positive = 3.2  # a post foot "on the floor" implying more: not a floor
    foot_margin_deg: NonNegative = 3.0  # a post's lower end this near the lowest elevation: cut

    def __post_init__(self) -> None:
        for name in ("vicinity_m", "lintel_height_m", "single_width_m", "double_width_m"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise DoorbenchError(f"rig.{name}: expected (low, high), got ({lo}, {hi})")


@dataclass(frozen=True)
class Band:
    """A band of the image named for a warning: its radii (fractions) and elevations (deg)."""

    name: str
    radius: tuple[float, float]
    elevation_deg: tuple[float, float]


def _resolution(camera: Camera, elevation: float) -> float:
    """Image radius per radian of elevation (px/rad) at ``elevation``: the angular
    resolution where lintels are sought."""
    h = 1e-3
    r = camera.radius_of_elevation(np.array([elevation - h, elevation + h]))
    return float(abs(r[1] - r[0]) / (2 * h))


def lintel_elevations(camera: Camera, door_height_m: float, geo: DoorGeometry) -> np.ndarray:
    """Elevations (rad) of a lintel at ``door_height_m`` seen from the vicinity's two ends."""
    rise = door_height_m - camera.mount_height_m
    return np.arctan2(rise, np.array(geo.vicinity_m, float))


def _band(camera: Camera, elevations: np.ndarray) -> tuple[float, float]:
    r = np.sort(camera.radius_of_elevation(elevations)) / camera.radius
    return float(r[0]), float(r[1])


def _scale(camera: Camera, det: DetectorParams) -> float:
    """Angular resolution of ``camera`` at its lintel band over the paper rig's at its own."""
    p, geo = det.patterns, det.rig

    def at_band(cam: Camera) -> float:
        return _resolution(cam, float(lintel_elevations(cam, p.door_height_m, geo).mean()))

    return at_band(camera) / at_band(PAPER_CAMERA)


def _odd(x: float) -> int:
    return max(1, 2 * round((x - 1) / 2) + 1)


def effective_params(det: DetectorParams, camera: Camera) -> DetectorParams:
    """The concrete thresholds the detector uses on ``camera`` (see the module docstring)."""
    if det.geometry == "paper":
        return det
    s = _scale(camera, det)
    frac = s * PAPER_CAMERA.radius / camera.radius  # a paper radius fraction, kept in angle
    ln, pt, ed = det.lines, det.patterns, det.edges
    lo, hi = _band(camera, lintel_elevations(camera, pt.door_height_m, det.rig))
    corner = pt.corner_distance * frac
    lines = dataclasses.replace(
        ln,
        split_tolerance=ln.split_tolerance * s,
        min_length=ln.min_length * s,
        merge_offset=ln.merge_offset * s,
        double_distance=(ln.double_distance[0] * s, ln.double_distance[1] * s),
        lintel_length=(ln.lintel_length[0] * frac, min(1.0, ln.lintel_length[1] * frac)),
        lintel_band="radius",
        lintel_radius=(lo, hi),
    )
    patterns = dataclasses.replace(
        pt,
        corner_distance=corner,
        corner_gap=pt.corner_gap * frac,
        min_post_length=min(1.0, pt.min_post_length * frac),
        post_top_radius=(max(0.0, lo - corner), min(1.0, hi + corner)),
    )
    edges = dataclasses.replace(
        ed,
        gaussian_size=_odd(ed.gaussian_size * s),
        mask_margin=round(ed.mask_margin * s),
        prune_length=round(ed.prune_length * s),
    )
    return dataclasses.replace(det, geometry="paper", lines=lines, patterns=patterns, edges=edges)


def bands(det: DetectorParams, camera: Camera) -> list[Band]:
    """The lintel band and the post-top band of concrete parameters on ``camera``."""
    out = []
    for name, (lo, hi) in (
        ("lintel band (lines.lintel_radius)", det.lines.lintel_radius),
        ("post-top band (patterns.post_top_radius)", det.patterns.post_top_radius),
    ):
        e = np.degrees(camera.elevation_of_radius(np.array([lo, hi]) * camera.radius))
        out.append(Band(name, (lo, hi), (float(e.min()), float(e.max()))))
    return out


def band_warnings(det: DetectorParams, camera: Camera) -> list[str]:
    """What is wrong with the bands of concrete parameters on ``camera``: a band (partly)
    inside the blind disc or beyond the usable radius, or one that cannot hold the lintel
    of a door in the vicinity (it sees below the camera while door heads are above it)."""
    if det.lines.lintel_band == "elevation":
        return []
    blind = camera.blind_radius / camera.radius
    low, high = (math.degrees(x) for x in camera.elevation_range())
    lintel = np.degrees(lintel_elevations(camera, det.patterns.door_height_m, det.rig))
    out = []
    for band in bands(det, camera):
        lo, hi = band.radius
        e_lo, e_hi = band.elevation_deg
        where = f"{band.name} {lo:.0%}-{hi:.0%} of the radius ({e_lo:+.1f}..{e_hi:+.1f} deg)"
        if lo < blind:
            out.append(f"{where} reaches into the blind disc (below {blind:.0%} of the radius)")
        if hi > 1.0:
            out.append(f"{where} reaches beyond the usable radius ({low:+.1f}..{high:+.1f} deg)")
        if band.name.startswith("lintel") and (lintel.max() < e_lo or lintel.min() > e_hi):
            out.append(
                f"{where} misses the lintels of doors {det.rig.vicinity_m[0]:g}-"
                f"{det.rig.vicinity_m[1]:g} m away ({lintel.min():+.1f}..{lintel.max():+.1f} deg); "
                "detector.geometry: rig derives the band from the camera"
            )
    return out


@functools.lru_cache(maxsize=16)
def for_camera(det: DetectorParams, camera: Camera) -> DetectorParams:
    """:func:`effective_params`, warning about bands the camera cannot see; computed (and
    warned) once per parameters and camera, however many frames ask."""
    out = effective_params(det, camera)
    for message in band_warnings(out, camera):
        warnings.warn(f"detector on {camera.describe()}: {message}", RigWarning, stacklevel=2)
    return out


class RigWarning(UserWarning):
    """A detector threshold that cannot work on this camera."""
