"""The report's sentences about the papers' claims follow from the numbers."""

import pandas as pd

from doorbench.rates import Rate
from doorbench.report.evaluation import ambiguous_verdict, hough_verdict


def test_hough_claim_holds_only_when_the_intervals_separate() -> None:
    assert "the claim holds" in hough_verdict(Rate(80, 100), Rate(20, 100))
    assert "does not settle" in hough_verdict(Rate(50, 100), Rate(46, 100))
    assert "does not hold" in hough_verdict(Rate(20, 100), Rate(60, 100))
    assert "0.20 (20/100)" in hough_verdict(Rate(80, 100), Rate(20, 100))
    assert "no labelled doors" in hough_verdict(Rate(0, 0), Rate(0, 0))


def rows(pattern: str, tp: int, fp: int) -> pd.DataFrame:
    return pd.DataFrame(
        {"det_pattern": [pattern] * (tp + fp), "outcome": ["tp"] * tp + ["fp"] * fp}
    )


def test_ambiguous_patterns_verdict_from_precision() -> None:
    every = pd.concat([rows("a", 90, 10), rows("i", 10, 40), rows("j", 5, 5)])
    text = ambiguous_verdict(every, "abcdefgh", 0.95)
    assert "0.25 (15/60)" in text and "0.90 (90/100)" in text and "borne out" in text
    close = pd.concat([rows("a", 50, 50), rows("i", 48, 52)])
    assert "not clear" in ambiguous_verdict(close, "abcdefgh", 0.95)
    assert ambiguous_verdict(close, "abcdefghij", 0.95) == "All patterns a–j are enabled."
