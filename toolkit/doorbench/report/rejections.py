"""The report's "Rejected candidates" section: what each checking detector (posada+geometry)
rejected, by reason, and how many of those stood at a door it then missed
(:mod:`doorbench.evaluate.rejections`; the same figures as ``metrics.json["rejections"]``)."""

from __future__ import annotations

from typing import Any

import pandas as pd

from doorbench.detect.registry import DETECTORS
from doorbench.report.section import Section, Table

ID, TITLE = "rejections", "Rejected candidates, by reason"


def _share(k: int, n: int) -> str:
    return f"{k / n:.2f} ({k}/{n})" if n else f"- ({k}/0)"


def _row(reason: str, c: dict[str, int], candidates: int) -> dict[str, str]:
    row = {"reason": reason, "rejected (of all candidates)": _share(c["rejected"], candidates)}
    if "at_missed_door" in c:
        row["at a door then missed (of rejected)"] = _share(c["at_missed_door"], c["rejected"])
    return row


def _table(counts: dict[str, Any]) -> pd.DataFrame:
    rows = [("all reasons", counts), *counts["by_reason"].items()]
    return pd.DataFrame([_row(reason, c, counts["candidates"]) for reason, c in rows])


def sections(rejections: dict[str, dict[str, Any]]) -> list[Section]:
    if not rejections:
        return [Section(ID, TITLE, skipped="no detector of this run checks its candidates")]
    tables = tuple(
        Table(_table(c), f"{DETECTORS[name].title if name in DETECTORS else name}: "
              f"{c['candidates']} candidates of the patterns it is scored on")
        for name, c in rejections.items()
    )  # fmt: skip
    text = (
        "A candidate of Posada's detector is measured in metres (its post feet on the floor "
        "give its distance) and rejected when no door can be it: posts off the floor "
        "(windows, pictures, shelves), a lintel off door height (wall-ceiling edges, "
        "furniture tops), a width no single or double door has, or, for the patterns the "
        "paper leaves out as ambiguous (i, j), no post foot to measure it by. 'At a door "
        "then missed': the rejected candidate matches a counted door that no kept detection "
        "found, so the rejection cost a true positive; the other rejections removed a false "
        "door or a second view of a door found anyway."
    )
    return [Section(ID, TITLE, (text,), tables)]
