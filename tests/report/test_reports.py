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
from doorbench.data.spec import RecordingSpec
from doorbench.evaluation import evaluate
from doorbench.report.evaluation import PROVIDERS, papers_choices
from doorbench.report.html import render_html
from doorbench.report.pdf import render_pdf
from doorbench.report.section import Section, Table


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("report")
    rec = write_recording(root / "small.mcap", frames=6)
    # the papers' choices run a threshold sweep (H7's tests cover it): left out here
    providers = [p for p in PROVIDERS if p is not papers_choices]
    evaluate(
        RecordingSpec(rec), root / "out", Params(), workers=1, progress=False, providers=providers
    )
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
        bearings = np.radians((row.post_bearing_0_deg, row.post_bearing_1_deg))  # in degrees
        assert tuple(bearings) == pytest.approx(truth.post_bearing)
        want = (truth.distance, truth.robot_in_door.x)
        assert (row.distance_m, row.robot_x_m) == pytest.approx(want)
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


def test_metrics_validate_against_the_shipped_schema(report: Path) -> None:
    import hashlib

    from doorbench.errors import DoorbenchError
    from doorbench.provenance import validate

    metrics = json.loads((report / "metrics.json").read_text())
    validate(metrics)
    assert metrics["schema"] == "eval-metrics-1"
    rec = metrics["inputs"]["recording"]
    assert rec["sha256"] == hashlib.sha256(Path(rec["path"]).read_bytes()).hexdigest()
    metrics["frame_by_frame"]["split"]["precision"]["k"] = -1  # no count is negative
    with pytest.raises(DoorbenchError, match="frame_by_frame/split/precision/k"):
        validate(metrics)
    header = (report / "detections.csv").read_text().splitlines()[0].split(",")
    assert "post_bearing_0_deg" in header and "post_bearing_0" not in header


def test_rejections_by_reason_in_metrics_and_both_reports(report: Path) -> None:
    """Every rejection of posada+geometry is counted by reason, the same in metrics.json,
    the HTML and the PDF (issue #13)."""
    from pypdf import PdfReader

    from doorbench.detect.geometry import REASONS

    metrics = json.loads((report / "metrics.json").read_text())
    counts = metrics["rejections"]["posada+geometry"]
    by = counts["by_reason"]
    assert set(by) == set(REASONS)
    assert counts["rejected"] == sum(c["rejected"] for c in by.values())
    assert counts["at_missed_door"] == sum(c["at_missed_door"] for c in by.values())
    assert all(c["at_missed_door"] <= c["rejected"] for c in by.values())
    dets = pd.read_csv(report / "detections.csv")
    kept = dets[(dets.extractor == "posada+geometry") & dets.enabled]
    assert counts["candidates"] == len(kept) + counts["rejected"]
    assert "rejections" in [s["id"] for s in metrics["sections"]]
    html = (report / "report.html").read_text()
    pdf = " ".join(page.extract_text() for page in PdfReader(report / "report.pdf").pages)
    for text in ("Rejected candidates, by reason", *REASONS):
        assert text in html and text in pdf.replace("\n", " "), text


def test_pdf_columns_fit_their_content_and_headers_never_break_inside_a_word() -> None:
    import io

    import pandas as pd
    from pypdf import PdfReader

    from doorbench.report.pdf import column_widths

    names = ["config", "f1 (train)", "sequence", "detector.edges.canny_sigma",
             "detector.lines.vertical_max_deg", "detector.patterns.patterns_enabled",
             "detector.lines.split_tolerance", "paper defaults", "tracker.confirm_frames",
             "ekf.min_parallax_deg", "bayes.entropy_threshold", "match.max_distance_m",
             "state.texture_threshold"]  # fmt: skip
    row = ["4611a9469490", "0.431", "corridor <a>", "1.85", "15", "abcdefgh", "2.0", "yes",
           "3", "10", "0.5", "3.0", "0.2"]  # fmt: skip
    widths = column_widths(names, [row], 500.0)
    assert sum(widths) == pytest.approx(500.0)
    assert widths[0] > widths[7]  # a 12-character hash needs more room than "yes"
    pdf = render_pdf("t", [Section("s", "S", tables=(Table(pd.DataFrame([row], columns=names),
                                                                 "wide"),))], [])  # fmt: skip
    text = "\n".join(p.extract_text() for p in PdfReader(io.BytesIO(pdf)).pages)
    lines = [ln.strip() for ln in text.splitlines()]
    for piece in ("config", "sequence", "canny", "sigma", "vertical", "patterns", "enabled",
                  "confirm", "entropy", "threshold", "defaults", "4611a9469490"):  # fmt: skip
        assert any(piece in ln for ln in lines), piece  # whole on one line
