"""Everything a person sees: figures (matplotlib), sections (one content model for HTML and
PDF), the HTML and PDF writers, and the files of a report folder."""

from doorbench.report.html import write_html
from doorbench.report.outputs import write_metrics, write_outputs
from doorbench.report.pdf import write_pdf
from doorbench.report.section import Figure, Section, Table

__all__ = [
    "Figure",
    "Section",
    "Table",
    "write_html",
    "write_metrics",
    "write_outputs",
    "write_pdf",
]
