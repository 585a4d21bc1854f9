"""A rate with its counts and a Wilson interval: how every figure of doorbench is reported
(design notes, Metrics: "0.94 (188/200)", with an interval where counts are small)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from scipy.stats import binomtest


@dataclass(frozen=True)
class Rate:
    """``k`` of ``n`` with a Wilson interval; value and interval are None when ``n == 0``."""

    k: int
    n: int
    confidence: float = 0.95

    @property
    def value(self) -> float | None:
        return self.k / self.n if self.n else None

    @property
    def interval(self) -> tuple[float, float] | None:
        if not self.n:
            return None
        ci = binomtest(self.k, self.n).proportion_ci(self.confidence, method="wilson")
        return float(ci.low), float(ci.high)

    def complement(self) -> Rate:
        return Rate(self.n - self.k, self.n, self.confidence)

    def __str__(self) -> str:
        return f"{self.value:.2f} ({self.k}/{self.n})" if self.n else "– (0/0)"

    def with_interval(self) -> str:
        ci = self.interval
        return f"{self} [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else str(self)

    def to_json(self) -> dict[str, Any]:
        ci = self.interval
        value = self.value
        return {
            "value": None if value is None else round(value, 6),
            "k": self.k,
            "n": self.n,
            "ci": None if ci is None else [round(ci[0], 6), round(ci[1], 6)],
        }
