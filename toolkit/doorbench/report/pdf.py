"""The PDF report: the same :class:`Section` list as the HTML one, laid out with reportlab's
platypus (headings with bookmarks, paragraphs, tables, figures). Text is XML-escaped, since
platypus paragraphs parse a small markup language."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import escape

from reportlab import rl_config
from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle, getSampleStyleSheet
from reportlab.lib.units import cm
from reportlab.lib.utils import ImageReader
from reportlab.platypus import (
    Flowable,
    Image,
    KeepTogether,
    Paragraph,
    SimpleDocTemplate,
    Spacer,
    Table,
    TableStyle,
)

from doorbench.report.cells import format_cell
from doorbench.report.html import skipped_sections
from doorbench.report.section import Figure, Section
from doorbench.report.section import Table as ReportTable

rl_config.invariant = 1  # same content -> same bytes (no creation date, fixed ids)

_STYLES = getSampleStyleSheet()
_CELL = ParagraphStyle("cell", parent=_STYLES["BodyText"], fontSize=7, leading=8.5)
_CAPTION = ParagraphStyle("caption", parent=_STYLES["BodyText"], fontSize=8, textColor=colors.grey)
_SKIPPED = ParagraphStyle(
    "skipped", parent=_STYLES["BodyText"], backColor=colors.HexColor("#fff6e5")
)
_HEADINGS = {
    level: ParagraphStyle(f"h{level}", parent=_STYLES[name], keepWithNext=1)
    for level, name in ((2, "Heading1"), (3, "Heading2"), (4, "Heading3"))
}


class _Heading(Paragraph):
    """A heading that adds a PDF bookmark (outline entry) for its section."""

    def __init__(self, text: str, level: int, key: str) -> None:
        super().__init__(escape(text), _HEADINGS[min(level, 4)])
        self._level, self._key, self._text = level - 2, key, text

    def draw(self) -> None:
        super().draw()
        self.canv.bookmarkPage(self._key)
        self.canv.addOutlineEntry(self._text, self._key, level=self._level)


def _table(t: ReportTable, width: float) -> Flowable:
    header = [Paragraph(f"<b>{escape(str(c))}</b>", _CELL) for c in t.frame.columns]
    body = [
        [Paragraph(escape(format_cell(v)), _CELL) for v in row]
        for row in t.frame.itertuples(index=False)
    ]
    n = max(len(header), 1)
    table = Table([header, *body], colWidths=[width / n] * n, repeatRows=1)
    table.setStyle(
        TableStyle(
            [
                ("GRID", (0, 0), (-1, -1), 0.4, colors.HexColor("#c8ced6")),
                ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#eef2f7")),
                ("VALIGN", (0, 0), (-1, -1), "TOP"),
            ]
        )
    )
    return KeepTogether([Paragraph(f"<b>{escape(t.caption)}</b>", _CAPTION), table, Spacer(1, 8)])


def _figure(f: Figure, width: float) -> Flowable:
    w, h = ImageReader(io.BytesIO(f.png)).getSize()
    scale = min(width / w, 8.5 * cm / h, 72 / 110)  # natural size at the figures' dpi
    image = Image(io.BytesIO(f.png), width=w * scale, height=h * scale)
    return KeepTogether([image, Paragraph(escape(f.caption), _CAPTION), Spacer(1, 8)])


def _section(s: Section, level: int, width: float) -> list[Flowable]:
    out: list[Flowable] = [_Heading(s.title, level, s.id)]
    if s.skipped:
        return [*out, Paragraph(f"Skipped: {escape(s.skipped)}", _SKIPPED)]
    out += [Paragraph(escape(p), _STYLES["BodyText"]) for p in s.paragraphs]
    out += [_table(t, width) for t in s.tables]
    out += [_figure(f, width) for f in s.figures]
    for sub in s.subsections:
        out += _section(sub, level + 1, width)
    return out


def render_pdf(title: str, sections: Sequence[Section], meta: Sequence[tuple[str, str]]) -> bytes:
    """The report as PDF bytes."""
    buf = io.BytesIO()
    doc = SimpleDocTemplate(
        buf, pagesize=A4, title=title, leftMargin=1.8 * cm, rightMargin=1.8 * cm,
        topMargin=1.6 * cm, bottomMargin=1.6 * cm,
    )  # fmt: skip
    width = doc.width
    story: list[Flowable] = [Paragraph(escape(title), _STYLES["Title"])]
    story += [Paragraph(f"<b>{escape(k)}</b>: {escape(v)}", _STYLES["BodyText"]) for k, v in meta]
    skipped = skipped_sections(sections)
    if skipped:
        story.append(Paragraph("<b>Skipped sections</b>", _STYLES["BodyText"]))
        story += [Paragraph(f"{escape(t)}: {escape(r)}", _SKIPPED) for t, r in skipped]
    for s in sections:
        story += _section(s, 2, width)
    doc.build(story)
    return buf.getvalue()


def write_pdf(
    path: Path, title: str, sections: Sequence[Section], meta: Sequence[tuple[str, str]]
) -> None:
    path.write_bytes(render_pdf(title, sections, meta))
