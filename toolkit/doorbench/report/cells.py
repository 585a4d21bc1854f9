"""How a table cell reads, the same in the HTML and the PDF report."""

from __future__ import annotations

import math
from typing import Any


def format_cell(value: Any) -> str:
    """Numbers to three significant figures, missing values as a dash, the rest as str."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)
