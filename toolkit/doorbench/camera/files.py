"""Camera and rig files: doorbench's own camera YAML, Kalibr camchains (``omni`` with ``radtan``
or no distortion, ``ds``, ``eucm``), OCamCalib's ``calib_results.txt`` and OpenCV omnidir's
calibration YAML (cv::FileStorage: ``camera_matrix``/``K``, ``distortion_coefficients``/``D``,
``xi``).

Calibrations know the optics, not the robot: the mount height, which way the image centre
looks, the yaw, the usable and blind radii (and, for OpenCV, the image size) come from a rig
(``--rig FILE``: a doorbench camera YAML's ``rig`` section, or a YAML with only that section).
What neither gives is assumed, and :func:`load_camera` names every assumed value so the
command can say so once.

doorbench camera YAML::

    model: unified-mei          # or scaramuzza, double-sphere, eucm
    intrinsics: {xi: 0.95, fx: 66.02, fy: 66.02, cx: 193.5, cy: 193.5}
    rig: {width: 388, height: 388, mount_height_m: 1.2, centre_up: true, yaw_deg: 0.0,
          radius: 186.0, blind_radius: 22.0}
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from doorbench.camera import radtan
from doorbench.camera.mei import OmniCamera
from doorbench.camera.model import MODELS, Camera, Rig, build, check_rig
from doorbench.camera.scaramuzza import ScaramuzzaCamera
from doorbench.camera.sphere import DoubleSphereCamera, EucmCamera
from doorbench.errors import DoorbenchError

#: What is assumed for a rig value nobody gave: doorbench's default rig (Posada's: the centre
#: looks up, the mirror 1.20 m above the floor), the largest circle about the centre inside the
#: image, and a blind disc the default rig's share (22/186) of that radius.
DEFAULT_MOUNT_HEIGHT_M = OmniCamera().mount_height_m
BLIND_SHARE = OmniCamera().blind_radius / OmniCamera().radius

_RIG_KEYS = {
    "width": int,
    "height": int,
    "mount_height_m": float,
    "centre_up": bool,
    "yaw_deg": float,
    "radius": float,
    "blind_radius": float,
}


# ---- rig --------------------------------------------------------------------------------------
def rig_from_mapping(raw: Any, where: str) -> Rig:
    """A :class:`Rig` from a YAML ``rig`` mapping (``yaw_deg`` in degrees)."""
    if not isinstance(raw, dict):
        raise DoorbenchError(f"{where}: 'rig' must be a mapping of {', '.join(_RIG_KEYS)}")
    unknown = sorted(set(raw) - set(_RIG_KEYS))
    if unknown:
        raise DoorbenchError(
            f"{where}: unknown rig key(s) {', '.join(unknown)} (known: {', '.join(_RIG_KEYS)})"
        )
    values: dict[str, Any] = {}
    for key, value in raw.items():
        kind = _RIG_KEYS[key]
        ok = (
            isinstance(value, bool)
            if kind is bool
            else (isinstance(value, int | float) and not isinstance(value, bool))
        )
        if kind is int and ok and float(value) != int(value):
            ok = False
        if not ok or (kind is not bool and not math.isfinite(value)):
            raise DoorbenchError(f"{where}: rig key {key}: expected {kind.__name__}, got {value!r}")
        values[key] = kind(value)
    if "yaw_deg" in values:
        values["yaw"] = math.radians(values.pop("yaw_deg"))
    return Rig(**values)


def load_rig(path: str | Path) -> Rig:
    """The ``rig`` section of a doorbench camera YAML or a rig-only YAML."""
    doc = _yaml(Path(path))
    if not isinstance(doc, dict) or "rig" not in doc:
        raise DoorbenchError(f"{path}: a rig file needs a 'rig' mapping ({', '.join(_RIG_KEYS)})")
    return rig_from_mapping(doc["rig"], f"{path}")


def _completed(camera: Camera, known: Rig, where: str) -> tuple[Camera, list[str]]:
    """``camera`` on the rig ``known``, each unknown value assumed and named."""
    assumed: list[str] = []
    fill: dict[str, Any] = {}
    cx, cy = camera.centre
    if known.width is None or known.height is None:
        assumed.append(f"image size {camera.width}x{camera.height} (twice the centre)")
    width = known.width if known.width is not None else camera.width
    height = known.height if known.height is not None else camera.height
    if known.mount_height_m is None:
        fill["mount_height_m"] = DEFAULT_MOUNT_HEIGHT_M
        assumed.append(f"mount height {DEFAULT_MOUNT_HEIGHT_M:g} m")
    if known.centre_up is None:
        fill["centre_up"] = True
        assumed.append("image centre looking up")
    if known.yaw is None:
        fill["yaw"] = 0.0
        assumed.append("yaw 0 deg")
    radius = known.radius
    if radius is None:
        radius = float(min(cx, cy, width - 1 - cx, height - 1 - cy))
        fill["radius"] = radius
        assumed.append(f"usable radius {radius:.1f} px (the largest circle in the image)")
    if known.blind_radius is None:
        fill["blind_radius"] = BLIND_SHARE * radius
        assumed.append(f"blind radius {BLIND_SHARE * radius:.1f} px ({BLIND_SHARE:.0%} of it)")
    out = camera.with_rig(Rig(**fill)).with_rig(known)
    check_rig(out, where)
    return out, assumed


def assumed_warning(path: str | Path, assumed: list[str]) -> str | None:
    """The one-line warning naming every assumed rig value (None if none was)."""
    if not assumed:
        return None
    return f"warning: {path}: assumed {', '.join(assumed)} (give them with --rig FILE)"


# ---- cameras ----------------------------------------------------------------------------------
def load_camera(path: str | Path, rig: Rig | None = None) -> tuple[Camera, list[str]]:
    """The camera in ``path`` (any supported format; ``FILE#cam1`` picks a camchain's camera)
    on ``rig``'s values over the file's, and the rig values that had to be assumed."""
    rig = Rig() if rig is None else rig
    text_path, _, choice = str(path).partition("#")
    p = Path(text_path)
    if not p.is_file():
        raise DoorbenchError(f"{p}: no such camera file")
    head = p.read_bytes()[:4096].decode("utf-8", "replace")
    if head.lstrip().startswith("#polynomial coefficients"):
        camera, known = _ocamcalib(p)
    elif head.startswith("%YAML") or "!!opencv-matrix" in head:
        camera, known = _opencv_omnidir(p)
    else:
        doc = _yaml(p)
        if isinstance(doc, dict) and "model" in doc:
            camera, known = _doorbench(doc, str(p))
        elif isinstance(doc, dict) and any(
            isinstance(v, dict) and "camera_model" in v for v in doc.values()
        ):
            camera, known = _kalibr(doc, str(p), choice)
        else:
            raise DoorbenchError(
                f"{p}: not a camera file doorbench knows (doorbench camera YAML with 'model', "
                "Kalibr camchain, OCamCalib calib_results.txt, OpenCV omnidir YAML)"
            )
    for key in ("width", "height"):
        mine, theirs = getattr(known, key), getattr(rig, key)
        if mine is not None and theirs is not None and mine != theirs:
            raise DoorbenchError(
                f"{p}: the calibration's image {key} is {mine} px, the rig's {theirs} px"
            )
    return _completed(camera, rig.over(known), str(p))


def _yaml(path: Path) -> Any:
    try:
        return yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise DoorbenchError(f"{path}: cannot read YAML ({exc})") from exc


def _placeholder(width: int, height: int) -> dict[str, Any]:
    """Rig values that let a camera be built before the rig is completed."""
    return dict(width=width, height=height, radius=1.0, blind_radius=0.0)


def _doorbench(doc: dict[str, Any], where: str) -> tuple[Camera, Rig]:
    model = doc["model"]
    if model not in MODELS:
        raise DoorbenchError(
            f"{where}: camera model {model!r} is not supported (one of {', '.join(sorted(MODELS))})"
        )
    intr = doc.get("intrinsics")
    if not isinstance(intr, dict):
        raise DoorbenchError(f"{where}: 'intrinsics' must be a mapping")
    unknown = sorted(set(doc) - {"model", "intrinsics", "rig"})
    if unknown:
        raise DoorbenchError(f"{where}: unknown key(s) {', '.join(unknown)}")
    rig = rig_from_mapping(doc.get("rig", {}), where)
    if rig.width is None or rig.height is None:
        raise DoorbenchError(f"{where}: rig: width and height are required")
    return build(MODELS[model], {**intr, **_placeholder(rig.width, rig.height)}, where), rig


def camera_yaml(camera: Camera) -> str:
    """doorbench's camera YAML of ``camera`` (what :func:`load_camera` reads back)."""
    r = camera.rig
    rig = dict(
        width=r.width, height=r.height, mount_height_m=r.mount_height_m, centre_up=r.centre_up,
        yaw_deg=math.degrees(r.yaw or 0.0), radius=r.radius, blind_radius=r.blind_radius,
    )  # fmt: skip
    doc = {"model": camera.model, "intrinsics": camera.intrinsics(), "rig": rig}
    return "# doorbench camera (yaw in degrees)\n" + yaml.safe_dump(doc, sort_keys=False)


def _numbers(value: Any, n: int | None, what: str, where: str) -> list[float]:
    try:
        out = [float(v) for v in value]
    except (TypeError, ValueError) as exc:
        raise DoorbenchError(f"{where}: {what}: expected numbers, got {value!r}") from exc
    if (n is not None and len(out) != n) or not all(math.isfinite(v) for v in out):
        raise DoorbenchError(f"{where}: {what}: expected {n} finite numbers, got {value!r}")
    return out


def _kalibr(doc: dict[str, Any], where: str, choice: str) -> tuple[Camera, Rig]:
    """Kalibr's camchain (intrinsics: omni [xi fu fv pu pv], ds [xi alpha fu fv pu pv], eucm
    [alpha beta fu fv pu pv]; radtan [k1 k2 r1 r2] for omni only)."""
    cams = {k: v for k, v in doc.items() if isinstance(v, dict) and "camera_model" in v}
    if choice:
        if choice not in cams:
            raise DoorbenchError(f"{where}: no camera {choice!r} (has {', '.join(cams)})")
        name = choice
    elif len(cams) == 1:
        name = next(iter(cams))
    else:
        raise DoorbenchError(
            f"{where}: {len(cams)} cameras ({', '.join(cams)}); "
            f"pick one as {where}#{next(iter(cams))}"
        )
    entry, at = cams[name], f"{where}: {name}"
    model = entry.get("camera_model")
    dist_model = entry.get("distortion_model", "none")
    width, height = (int(v) for v in _numbers(entry.get("resolution"), 2, "resolution", at))
    size = _placeholder(width, height)
    if model == "omni" and dist_model in ("radtan", "none"):
        xi, fx, fy, cx, cy = _numbers(entry.get("intrinsics"), 5, "intrinsics", at)
        k = (
            radtan.check(_numbers(entry.get("distortion_coeffs"), 4, "distortion_coeffs", at), at)
            if dist_model == "radtan"
            else (0.0, 0.0, 0.0, 0.0)
        )
        cam: Camera = OmniCamera(xi=xi, fx=fx, fy=fy, cx=cx, cy=cy, distortion=k, **size)
        return cam, Rig(width=width, height=height)
    if model == "ds" and dist_model == "none":
        xi, alpha, fx, fy, cx, cy = _numbers(entry.get("intrinsics"), 6, "intrinsics", at)
        cam = DoubleSphereCamera(fx, fy, cx, cy, xi=xi, alpha=alpha, **size)
        return cam, Rig(width=width, height=height)
    if model == "eucm" and dist_model == "none":
        alpha, beta, fx, fy, cx, cy = _numbers(entry.get("intrinsics"), 6, "intrinsics", at)
        cam = EucmCamera(fx, fy, cx, cy, alpha=alpha, beta=beta, **size)
        return cam, Rig(width=width, height=height)
    raise DoorbenchError(
        f"{at}: camera_model {model!r} with distortion_model {dist_model!r} is not an omni model "
        "doorbench supports (omni with radtan or none, ds, eucm)"
    )


def _ocamcalib(path: Path) -> tuple[Camera, Rig]:
    """calib_results.txt: pol, invpol (each led by its length), centre row col, c d e,
    height width; comment lines start with '#'."""
    rows = [
        line.split() for line in path.read_text().splitlines() if line.strip() and line[0] != "#"
    ]
    where = f"{path} (OCamCalib calib_results.txt)"
    if len(rows) < 5:
        raise DoorbenchError(f"{where}: expected 5 value lines, found {len(rows)}")
    polys = []
    for what, row in (("DIRECT polynomial", rows[0]), ("inverse polynomial", rows[1])):
        values = _numbers(row, None, what, where)
        if not values or int(values[0]) != len(values) - 1:
            raise DoorbenchError(f"{where}: {what}: its length {row[0]} does not match")
        polys.append(tuple(values[1:]))
    xc, yc = _numbers(rows[2], 2, "centre", where)
    c, d, e = _numbers(rows[3], 3, "affine c d e", where)
    height, width = (int(v) for v in _numbers(rows[4], 2, "image size", where))
    if not polys[0] or polys[0][0] >= 0.0:
        raise DoorbenchError(f"{where}: the DIRECT polynomial's a0 must be negative (OCamCalib's)")
    cam = ScaramuzzaCamera(polys[0], polys[1], xc, yc, c=c, d=d, e=e, **_placeholder(width, height))
    return cam, Rig(width=width, height=height)


def _opencv_omnidir(path: Path) -> tuple[Camera, Rig]:
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    where = f"{path} (OpenCV omnidir)"
    try:
        if not fs.isOpened():
            raise DoorbenchError(f"{where}: OpenCV cannot read it")

        def node(*names: str) -> Any:
            for n in names:
                got = fs.getNode(n)
                if not got.empty():
                    return got
            raise DoorbenchError(f"{where}: no {' or '.join(names)}")

        K = node("camera_matrix", "K").mat()
        D = node("distortion_coefficients", "D").mat()
        xi_node = node("xi")
        xi = float(xi_node.real() if xi_node.isReal() else np.ravel(xi_node.mat())[0])
        size = {}
        for key in ("image_width", "image_height"):
            got = fs.getNode(key)
            if not got.empty():
                size[key] = int(got.real())
    finally:
        fs.release()
    if K is None or K.shape != (3, 3) or D is None or D.size != 4:
        raise DoorbenchError(f"{where}: K must be 3x3 and D hold 4 numbers (k1 k2 p1 p2)")
    fx, skew, cx, fy, cy = float(K[0, 0]), float(K[0, 1]), float(K[0, 2]), float(K[1, 1]), K[1, 2]
    k = radtan.check(np.ravel(D), where)
    width = size.get("image_width", round(2 * cx + 1))
    height = size.get("image_height", round(2 * float(cy) + 1))
    cam = OmniCamera(
        xi=xi, fx=fx, fy=fy, cx=cx, cy=float(cy), skew=skew, distortion=k,
        **_placeholder(width, height),
    )  # fmt: skip
    known = Rig(width=width, height=height) if size else Rig()
    return cam, known


def ocamcalib_text(camera: ScaramuzzaCamera) -> str:
    """``camera`` as OCamCalib's calib_results.txt (full precision, not the toolbox's %f)."""

    def line(values: tuple[float, ...] | list[float]) -> str:
        return " ".join(repr(float(v)) for v in values)

    return (
        "#polynomial coefficients for the DIRECT mapping function (ocam_model.ss in MATLAB). "
        f"These are used by cam2world\n\n{len(camera.pol)} {line(camera.pol)}\n\n"
        "#polynomial coefficients for the inverse mapping function (ocam_model.invpol in "
        f"MATLAB). These are used by world2cam\n\n{len(camera.invpol)} {line(camera.invpol)}\n\n"
        '#center: "row" and "column", starting from 0 (C convention)\n\n'
        f"{line([camera.xc, camera.yc])}\n\n"
        f'#affine parameters "c", "d", "e"\n\n{line([camera.c, camera.d, camera.e])}\n\n'
        f'#image size: "height" and "width"\n\n{camera.height} {camera.width}\n'
    )
