"""numpy's ``maximum`` and ``minimum`` of two floats inside numba kernels: NaN wins, as in
numpy (Python's ``max``/``min`` and a bare comparison would drop it), so a kernel that
replaces array code gives the same bits."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def maximum(a: float, b: float) -> float:
    return a if a >= b or a != a else b


@njit(cache=True)
def minimum(a: float, b: float) -> float:
    return a if a <= b or a != a else b
