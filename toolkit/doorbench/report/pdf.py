"""The PDF report: the same :class:`Section` list as the HTML one, laid out with reportlab's
platypus (headings with bookmarks, paragraphs, tables, figures). Text is XML-escaped, since
platypus paragraphs parse a small markup language."""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import escape

from reportlab import rl_config
from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle, getSampleStyleSheet
from reportlab.lib.units import cm
from reportlab.lib.utils import ImageReader
from reportlab.pdfbase.pdfmetrics import stringWidth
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
from doorbench.report.section import EMPTY_TABLE, Figure, Section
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


_PAD = 6.5  # a cell's left and right padding (3 pt each) and a little


SIZES = (7.0, 6.5, 6.0, 5.5, 5.0)  # a wide table's cells get smaller before words break


def _text_width(text: str, bold: bool = False, size: float = 7.0) -> float:
    return stringWidth(text, "Helvetica-Bold" if bold else _CELL.fontName, size)


def _pieces(header: str) -> list[str]:
    """A header's unbreakable pieces: words, and dotted or snake-case names cut after each
    dot and underscore (``detector.edges.canny_sigma`` may wrap as ``detector.`` /
    ``edges.`` / ``canny_`` / ``sigma``), never inside a word."""
    return [p for word in header.split() for p in re.findall(r"[^._]+[._]?|[._]", word)]


def _least_and_wanted(
    header: Sequence[str], body: Sequence[Sequence[str]], size: float
) -> tuple[list[float], list[float]]:
    least = [max([_text_width(p, True, size) for p in _pieces(h)] or [0.0]) + _PAD
             for h in header]  # fmt: skip
    want = [_text_width(h, True, size) + _PAD for h in header]
    for row in body:
        for i, cell in enumerate(row):
            words = cell.split() or [""]
            least[i] = max(least[i], max(_text_width(w, False, size) for w in words) + _PAD)
            want[i] = max(want[i], _text_width(cell, False, size) + _PAD)
    return least, want


def cell_size(header: Sequence[str], body: Sequence[Sequence[str]], width: float) -> float:
    """The largest of :data:`SIZES` at which every unbreakable piece fits the page width."""
    for size in SIZES:
        if sum(_least_and_wanted(header, body, size)[0]) <= width:
            return size
    return SIZES[-1]


def column_widths(
    header: Sequence[str], body: Sequence[Sequence[str]], width: float, size: float = 7.0
) -> list[float]:
    """Widths from the content: every column at least as wide as its widest unbreakable piece
    (so no header or word breaks inside), the room left shared in proportion to how much
    more each column's longest text wants."""
    least, want = _least_and_wanted(header, body, size)
    if sum(least) >= width:  # nothing to share: squeeze evenly (wider than the page)
        return [w * width / sum(least) for w in least]
    if sum(want) <= width:
        return [w * width / sum(want) for w in want]
    room, extra = width - sum(least), [w - m for w, m in zip(want, least, strict=True)]
    return [m + room * e / sum(extra) for m, e in zip(least, extra, strict=True)]


def _header_cell(text: str, col_width: float, style: ParagraphStyle) -> Paragraph:
    """Bold header; a name too wide for its column wraps after its dots and underscores."""
    size = style.fontSize
    if _text_width(text, True, size) + _PAD <= col_width:
        return Paragraph(f"<b>{escape(text)}</b>", style)
    lines: list[str] = []
    for piece in _pieces(text):
        if lines and _text_width(lines[-1] + piece, True, size) + _PAD <= col_width:
            lines[-1] += piece
        else:
            lines.append(piece)
    return Paragraph("<b>" + "<br/>".join(escape(line) for line in lines) + "</b>", style)


def _table(t: ReportTable, width: float) -> Flowable:
    caption = Paragraph(f"<b>{escape(t.caption)}</b>", _CAPTION)
    if t.frame.empty:  # no rows (or no columns, which a grid cannot have): said in a word
        return KeepTogether([caption, Paragraph(EMPTY_TABLE, _CELL), Spacer(1, 8)])
    names = [str(c) for c in t.frame.columns]
    cells = [[format_cell(v) for v in row] for row in t.frame.itertuples(index=False)]
    size = cell_size(names, cells, width)
    style = ParagraphStyle(f"cell{size}", parent=_CELL, fontSize=size, leading=size * 1.2)
    widths = column_widths(names, cells, width, size)
    header = [_header_cell(c, w, style) for c, w in zip(names, widths, strict=True)]
    body = [[Paragraph(escape(v), style) for v in row] for row in cells]
    table = Table([header, *body], colWidths=widths, repeatRows=1)
    table.setStyle(
        TableStyle(
            [
                ("GRID", (0, 0), (-1, -1), 0.4, colors.HexColor("#c8ced6")),
                ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#eef2f7")),
                ("VALIGN", (0, 0), (-1, -1), "TOP"),
                ("LEFTPADDING", (0, 0), (-1, -1), 3),
                ("RIGHTPADDING", (0, 0), (-1, -1), 3),
            ]
        )
    )
    return KeepTogether([caption, table, Spacer(1, 8)])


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
