"""The reports of `doorbench eval` on a small recording: escaped, complete, the same in HTML
and PDF, and readable in a real browser."""

import json
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest
from eval_recording import label_at, stamp, write_recording

from doorbench.config import Params, load
from doorbench.report.evaluation import PROVIDERS, papers_choices
from doorbench.report.html import render_html
from doorbench.report.outputs import evaluate
from doorbench.report.pdf import render_pdf
from doorbench.report.section import Section, Table


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("report")
    rec = write_recording(root / "small.mcap", frames=6)
    # the papers' choices run a threshold sweep (H7's tests cover it): left out here
    providers = [p for p in PROVIDERS if p is not papers_choices]
    evaluate(rec, root / "out", Params(), workers=1, progress=False, providers=providers)
    return root / "out"


def titles(report: Path) -> list[str]:
    """Section titles as metrics.json lists them (top level)."""
    return [s["title"] for s in json.loads((report / "metrics.json").read_text())["sections"]]


class _Text(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.text: list[str] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag, attrs) -> None:
        self.tags.append(tag)

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def test_all_outputs_are_written_with_the_recordings_content(report: Path) -> None:
    for name in ("metrics.json", "report.html", "report.pdf", "frames.csv", "labels.csv",
                 "detections.csv", "matches.csv", "params.yaml"):  # fmt: skip
        assert (report / name).stat().st_size > 0, name
    assert (report / "report.pdf").read_bytes().startswith(b"%PDF-")
    assert (report / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert load(report / "params.yaml") == Params()  # the parameters the run used
    frames = pd.read_csv(report / "frames.csv")
    assert list(frames.frame) == list(range(6))
    assert list(frames.stamp_ns) == [stamp(i) for i in range(6)]
    assert frames.has_odom.all() and not frames.has_scan.any()
    labels = pd.read_csv(report / "labels.csv")  # the recorded truth, as the test built it
    for row in labels.itertuples():
        truth = label_at(0.2 + 0.12 * row.frame)
        assert (row.post_bearing_0, row.post_bearing_1) == pytest.approx(truth.post_bearing)
        assert (row.distance_m, row.robot_x) == pytest.approx((truth.distance,
                                                               truth.robot_in_door.x))  # fmt: skip
    # the tables agree with each other and with metrics.json
    dets = pd.read_csv(report / "detections.csv")
    for e in ("split", "lsd", "hough"):
        assert (frames[f"n_{e}"] == [int(((dets.extractor == e) & (dets.frame == i)).sum())
                                     for i in range(6)]).all(), e  # fmt: skip
    matches = pd.read_csv(report / "matches.csv")
    assert set(matches.outcome) <= {"tp", "fp", "fn", "ignored"}
    conf = matches[(matches.extractor == "split") & (matches.run == "configured")]
    tp, fp, fn = ((conf.outcome == o).sum() for o in ("tp", "fp", "fn"))
    assert tp + fn == 6  # one counted door in every frame
    assert (conf.error_deg[conf.outcome == "tp"] <= Params().match.bearing_tolerance_deg).all()
    split = json.loads((report / "metrics.json").read_text())["frame_by_frame"]["split"]
    assert (split["recall"]["k"], split["recall"]["n"]) == (tp, tp + fn)
    assert (split["precision"]["k"], split["precision"]["n"]) == (tp, tp + fp)


def test_dataset_strings_are_escaped(report: Path) -> None:
    html = (report / "report.html").read_text()
    parser = _Text()
    parser.feed(html)
    assert "script" not in parser.tags  # the description's <script> is not markup
    assert "test &lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "test <script>alert(1)</script>" in "".join(parser.text)
    # self-contained: figures inline, no external fetches
    assert 'src="data:image/png;base64,' in html
    assert "http://" not in html and "https://" not in html


def test_escaping_of_every_part_of_a_section() -> None:
    evil = "<img src=x onerror=alert(1)>"
    s = Section("x", evil, (evil,), (Table(pd.DataFrame({evil: [evil]}), evil),),
                subsections=(Section("y", "sub", skipped=evil),))  # fmt: skip
    html = render_html(evil, [s], [(evil, evil)])
    assert "<img src=x" not in html
    assert html.count("&lt;img src=x onerror=alert(1)&gt;") >= 7


def test_dotted_column_names_may_wrap_and_stay_escaped() -> None:
    table = Table(pd.DataFrame({"detector.<b>x</b>.gap": [1.0]}), "wide")
    html = render_html("t", [Section("x", "X", (), (table,))], [])
    assert "<th>detector.<wbr>&lt;b&gt;x&lt;/b&gt;.<wbr>gap</th>" in html
    assert '<div class="wide"><table>' in html  # a table wider than the page scrolls alone


def test_html_and_pdf_have_the_same_sections(report: Path) -> None:
    pypdf = pytest.importorskip("pypdf", reason="pypdf reads the PDF's text back")
    pdf = pypdf.PdfReader(report / "report.pdf")
    outline = [o["/Title"] for o in pdf.outline if not isinstance(o, list)]
    assert outline == titles(report)
    text = " ".join(" ".join(p.extract_text() for p in pdf.pages).split())  # lines unwrapped
    html = _Text()
    html.feed((report / "report.html").read_text())
    h2 = [t.strip() for t in html.text if t.strip() in titles(report)]
    for t in titles(report):
        assert t in text and t in h2
    assert "Skipped" in text  # the scan-less recording skips the Bayesian classifier


def test_pdf_escapes_markup() -> None:
    pypdf = pytest.importorskip("pypdf", reason="pypdf reads the PDF's text back")
    import io

    data = render_pdf("t", [Section("a", "A <b>bold</b> & co", ("x < y > z",))], [("k", "<v>")])
    text = pypdf.PdfReader(io.BytesIO(data)).pages[0].extract_text()
    assert "A <b>bold</b> & co" in text and "x < y > z" in text


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium)")
def test_report_renders_in_headless_chromium(report: Path, tmp_path: Path) -> None:
    url = (report / "report.html").resolve().as_uri()
    base = [CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([*base, "--dump-dom", url], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    parser = _Text()
    parser.feed(dom.stdout)
    shown = " ".join(parser.text)
    for t in titles(report):
        assert t in shown, t
    shot = tmp_path / "shot.png"
    subprocess.run([*base, "--window-size=1200,2400", f"--screenshot={shot}", url],
                   capture_output=True, timeout=120, check=True)  # fmt: skip
    img = cv2.imread(str(shot), cv2.IMREAD_GRAYSCALE)
    assert img is not None and img.shape == (2400, 1200)
    inked = np.mean(img < 200)  # text, tables and figures against the white page
    assert inked > 0.03, f"page looks blank ({inked:.1%} inked)"
