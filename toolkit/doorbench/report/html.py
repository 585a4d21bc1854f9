"""The self-contained HTML report: one Jinja2 template (package data), inline CSS, figures as
base64 data URIs, autoescape on, so every dataset string (door ids, sequence names, the
description) is shown as text and never interpreted as markup."""

from __future__ import annotations

import base64
from collections.abc import Sequence
from pathlib import Path

from jinja2 import Environment, PackageLoader, StrictUndefined
from markupsafe import Markup, escape

from doorbench.report.cells import format_cell
from doorbench.report.section import EMPTY_TABLE, Section


def _environment() -> Environment:
    env = Environment(
        loader=PackageLoader("doorbench.report", "templates"),
        autoescape=True,
        undefined=StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["b64"] = lambda data: base64.b64encode(data).decode("ascii")
    env.filters["cell"] = format_cell
    env.filters["breakable"] = breakable
    env.globals["empty_table"] = EMPTY_TABLE
    return env


def breakable(name: object) -> Markup:
    """A column name, escaped, that may wrap after its dots (dotted parameter names such as
    ``detector.patterns.corner_distance`` would otherwise make a table wider than the page)."""
    return Markup(".<wbr>").join(escape(str(name)).split("."))


def skipped_sections(sections: Sequence[Section]) -> list[tuple[str, str]]:
    """(title, reason) of every skipped section, subsections included, in order."""
    out: list[tuple[str, str]] = []
    for s in sections:
        if s.skipped:
            out.append((s.title, s.skipped))
        out.extend(skipped_sections(s.subsections))
    return out


def render_html(title: str, sections: Sequence[Section], meta: Sequence[tuple[str, str]]) -> str:
    """The report as one HTML string."""
    template = _environment().get_template("report.html.j2")
    return template.render(
        title=title, sections=list(sections), meta=list(meta), skipped=skipped_sections(sections)
    )


def write_html(
    path: Path, title: str, sections: Sequence[Section], meta: Sequence[tuple[str, str]]
) -> None:
    path.write_text(render_html(title, sections, meta), encoding="utf-8")
