"""A report section: the unit every part of doorbench hands to the HTML and PDF writers.

The evaluation, the Bayesian classifier and the threshold study each build ``Section``s from
their results; :mod:`doorbench.report.html` and :mod:`doorbench.report.pdf` render the same
list, so the two reports always have the same content.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd


@dataclass(frozen=True)
class Figure:
    """A rendered figure: image bytes (PNG, or an animated GIF) and a caption."""

    png: bytes
    caption: str
    mime: str = "image/png"  # "image/gif" for animations (the PDF shows their first frame)


# What both writers show, under its caption, for a table without rows (or columns)
EMPTY_TABLE = "none"


@dataclass(frozen=True)
class Table:
    """A table to show, with a caption; cells are already formatted strings or numbers."""

    frame: pd.DataFrame
    caption: str


@dataclass(frozen=True)
class Section:
    """One section of a report. ``skipped`` (a reason) replaces the content when non-empty."""

    id: str  # html anchor, [a-z0-9-]
    title: str
    paragraphs: tuple[str, ...] = ()
    tables: tuple[Table, ...] = ()
    figures: tuple[Figure, ...] = ()
    skipped: str = ""
    subsections: tuple[Section, ...] = field(default_factory=tuple)
