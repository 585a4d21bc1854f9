"""Kalibr's two further central models with closed-form lifts (Usenko, Demmel & Cremers,
"The Double Sphere Camera Model", 3DV 2018, eq. 40-47 and 28-35): the double sphere
(``ds``: xi, alpha) and the extended unified model (``eucm``: alpha, beta; Khomutenko et al.
2016). Both project through intrinsics fx, fy, cx, cy without skew. They are models of their
own here, not converted to Mei's: only EUCM with beta = 1 is exactly a unified model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from doorbench.camera.model import Camera


@dataclass(frozen=True)
class _Pinhole(Camera):
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    radius: float = 0.0
    blind_radius: float = 0.0
    centre_up: bool = True
    yaw: float = 0.0
    mount_height_m: float = 1.20

    @property
    def centre(self) -> tuple[float, float]:
        return (self.cx, self.cy)

    def _normalised(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        uv = np.asarray(uv, dtype=float)
        mx, my = (uv[..., 0] - self.cx) / self.fx, (uv[..., 1] - self.cy) / self.fy
        return mx, my, mx * mx + my * my

    def _pixels(self, x: np.ndarray, y: np.ndarray, den: np.ndarray) -> np.ndarray:
        return np.stack([self.fx * x / den + self.cx, self.fy * y / den + self.cy], axis=-1)


@dataclass(frozen=True)
class DoubleSphereCamera(_Pinhole):
    model: ClassVar[str] = "double-sphere"
    xi: float = 0.0
    alpha: float = 0.5

    def intrinsics(self) -> dict[str, Any]:
        return dict(xi=self.xi, alpha=self.alpha, fx=self.fx, fy=self.fy, cx=self.cx, cy=self.cy)

    def project(self, v: np.ndarray) -> np.ndarray:
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        d1 = np.sqrt(x * x + y * y + z * z)
        w = self.xi * d1 + z
        d2 = np.sqrt(x * x + y * y + w * w)
        return self._pixels(x, y, self.alpha * d2 + (1.0 - self.alpha) * w)

    def lift(self, uv: np.ndarray) -> np.ndarray:
        a, xi = self.alpha, self.xi
        mx, my, r2 = self._normalised(uv)
        with np.errstate(invalid="ignore"):
            mz = (1.0 - a * a * r2) / (a * np.sqrt(1.0 - (2.0 * a - 1.0) * r2) + 1.0 - a)
            k = (mz * xi + np.sqrt(mz * mz + (1.0 - xi * xi) * r2)) / (mz * mz + r2)
        return np.stack([k * mx, k * my, k * mz - xi], axis=-1)


@dataclass(frozen=True)
class EucmCamera(_Pinhole):
    model: ClassVar[str] = "eucm"
    alpha: float = 0.5
    beta: float = 1.0

    def intrinsics(self) -> dict[str, Any]:
        return dict(
            alpha=self.alpha, beta=self.beta, fx=self.fx, fy=self.fy, cx=self.cx, cy=self.cy
        )

    def project(self, v: np.ndarray) -> np.ndarray:
        x, y, z = v[..., 0], v[..., 1], v[..., 2]
        d = np.sqrt(self.beta * (x * x + y * y) + z * z)
        return self._pixels(x, y, self.alpha * d + (1.0 - self.alpha) * z)

    def lift(self, uv: np.ndarray) -> np.ndarray:
        a, b = self.alpha, self.beta
        mx, my, r2 = self._normalised(uv)
        with np.errstate(invalid="ignore"):
            mz = (1.0 - b * a * a * r2) / (a * np.sqrt(1.0 - (2.0 * a - 1.0) * b * r2) + 1.0 - a)
        return np.stack([mx, my, mz], axis=-1)
