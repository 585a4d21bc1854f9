"""A table with nothing to show (Lee's entropy summary when no area has an entropy on both
passes; a table of changed decisions when none changed) is written by both writers as its
caption and "none": no traceback, no half-written report."""

import io

import numpy as np
import pandas as pd
import pytest
from pypdf import PdfReader

from doorbench.bayes.experiment import BayesResult
from doorbench.bayes.params import BayesParams
from doorbench.report.bayes import shown_summary
from doorbench.report.html import render_html
from doorbench.report.pdf import render_pdf
from doorbench.report.section import EMPTY_TABLE, Section, Table


def _lee_summary_with_no_entropy() -> pd.DataFrame:
    """Two passes over one wall area whose second pass has no entropy (the area was not
    seen again): the comparison has a row, the entropy summary none and no columns."""
    comparison = pd.DataFrame(
        {
            "sequence": ["s"], "area": [1], "group": ["wall"], "truth": ["wall"],
            "p_door_1": [0.2], "p_door_2": [np.nan], "entropy_1": [0.7], "entropy_2": [np.nan],
            "changed": [False],
        }
    )  # fmt: skip
    result = BayesResult(BayesParams(), areas=pd.DataFrame(), comparison=comparison)
    return shown_summary(result.entropy_summary())


def _pdf_lines(pdf: bytes) -> list[str]:
    text = "\n".join(p.extract_text() for p in PdfReader(io.BytesIO(pdf)).pages)
    return [ln.strip() for ln in text.splitlines()]


@pytest.mark.parametrize(
    "frame",
    [
        pytest.param(_lee_summary_with_no_entropy(), id="lee-summary-no-columns"),
        pytest.param(pd.DataFrame(columns=["sequence", "area", "p_door_1"]), id="no-rows"),
    ],
)
def test_an_empty_table_is_its_caption_and_none(frame: pd.DataFrame) -> None:
    assert frame.empty
    sections = [
        Section("bayes", "Lee", tables=(Table(frame, "Per truth group: entropy"),)),
        Section("after", "After it", paragraphs=("the rest of the report",)),
    ]
    lines = _pdf_lines(render_pdf("t", sections, []))
    at = lines.index("Per truth group: entropy")
    assert lines[at + 1] == EMPTY_TABLE
    assert "the rest of the report" in lines  # what follows the table is written too
    html = render_html("t", sections, [])
    caption = html.index("<caption>Per truth group: entropy</caption>")
    assert f">{EMPTY_TABLE}</td></tr>" in html[caption:]
    assert "the rest of the report" in html


def test_a_table_with_rows_shows_them_not_none() -> None:
    frame = pd.DataFrame({"group": ["wall"], "areas": [3]})
    sections = [Section("bayes", "Lee", tables=(Table(frame, "Per truth group"),))]
    lines = _pdf_lines(render_pdf("t", sections, []))
    assert EMPTY_TABLE not in lines
    assert ">none</td>" not in render_html("t", sections, [])
