"""Benchmarks behind ``doorbench bench``: each module measures one part in one run and returns
rows; figures are ratios or rates measured side by side, never from timed tests."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BenchRow:
    """One measured figure: ``what`` was measured, its ``value`` in ``unit``, and a note."""

    group: str
    what: str
    value: float
    unit: str
    note: str = ""
