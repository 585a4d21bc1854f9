"""Attribute values as text, for formats whose attributes are strings: ``unknown`` is null."""

from __future__ import annotations

import math

UNKNOWN = "unknown"


def flag_text(v: bool | None) -> str:
    return UNKNOWN if v is None else ("true" if v else "false")


def flag_value(text: str, where: str) -> bool | None:
    if text not in ("true", "false", UNKNOWN):
        raise ValueError(f"{where}: expected true, false or {UNKNOWN}, got {text!r}")
    return None if text == UNKNOWN else text == "true"


def number_text(v: float | None) -> str:
    return UNKNOWN if v is None else repr(float(v))


def number_value(text: str, where: str) -> float | None:
    if text == UNKNOWN:
        return None
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise ValueError(f"{where}: expected a number or {UNKNOWN}, got {text!r}")
    return v


def state_text(v: str | None) -> str:
    return UNKNOWN if v is None else v


def state_value(text: str) -> str | None:
    return None if text == UNKNOWN else text
