"""Frame-by-frame metrics on a small case computed by hand, and against scikit-learn."""

import math

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import precision_score, recall_score
from statsmodels.stats.proportion import proportion_confint

from doorbench.evaluate.matching import MatchParams
from doorbench.evaluate.metrics import by_distance, causes, confusion, frame_metrics
from doorbench.evaluate.tables import FrameResult, frames_table, matches_table
from doorbench.rates import Rate
from doorbench.records import Detection, DistractorLabel, DoorLabel, FrameLabels

R = math.radians
P = MatchParams()
ENABLED = "abcdefgh"


def door(id_, b0, b1, pattern, distance, occlusion=0.0) -> DoorLabel:
    return DoorLabel(id=id_, post_bearing=(R(b0), R(b1)), pattern=pattern, distance=distance,
                     occlusion=occlusion)  # fmt: skip


def det(b0, b1, pattern) -> Detection:
    return Detection(pattern=pattern, post_present=(True, True), post_bearing=(R(b0), R(b1)))


def frame(index, doors=(), dets=(), distractors=()) -> FrameResult:
    return FrameResult(
        index=index, stamp_ns=index * 10**8, labels=FrameLabels(tuple(doors), tuple(distractors)),
        odom=None, ground_truth=None, has_scan=False, flags=(), detections={"split": tuple(dets)},
    )  # fmt: skip


def hand_case() -> list[FrameResult]:
    return [
        # A found (d), B missed (e, near, contrasted: the detector's fault), a false e nowhere
        frame(
            0,
            [door("A", 10, 40, "d", 1.5), door("B", 100, 130, "e", 1.8)],
            [det(11, 39, "d"), det(-120, -100, "e")],
        ),
        # C missed behind an occluder, a false b on a shelf, D seen only as pattern i
        frame(
            1,
            [door("C", 10, 40, "a", 2.8, occlusion=0.5), door("D", -60, -30, "i", 1.2)],
            [det(-150, -140, "b"), det(-60, -31, "i")],
            [DistractorLabel("s1", "shelf", (R(-155), R(-135)), 2.0)],
        ),
        # beyond the 3 m range: E found (ignored, not a hit), F not found (unseen, not a miss)
        frame(2, [door("E", 50, 60, "d", 4.5), door("F", 150, 160, "a", 5.0)], [det(50, 60, "d")]),
    ]


def test_hand_computed_frame_metrics() -> None:
    frames = hand_case()
    m = matches_table(frames, ENABLED, P)
    out = frame_metrics(m[m.extractor == "split"], frames_table(frames), ENABLED, P)
    # configured (a-h): TP = A; FP = e at -110, b on the shelf; FN = B, C and D (i not enabled)
    assert (out["precision"]["k"], out["precision"]["n"]) == (1, 3)
    assert (out["recall"]["k"], out["recall"]["n"]) == (1, 4)
    rates = out["paper_rates"]
    assert (rates["false_positive_detections"]["k"], rates["false_positive_detections"]["n"]) == (
        2,
        3,
    )
    assert (rates["false_negative_doors"]["k"], rates["false_negative_doors"]["n"]) == (3, 4)
    assert (rates["images_with_false_door"]["k"], rates["images_with_false_door"]["n"]) == (2, 3)
    assert (rates["images_with_missed_door"]["k"], rates["images_with_missed_door"]["n"]) == (2, 2)
    assert out["fp_causes"] == {"other": 1, "shelf": 1}
    assert out["fn_causes"] == {"detector": 1, "occlusion": 1, "pattern": 1}
    assert out["ignored_detections"] == 1  # E
    # per pattern from the all-pattern run: i counts there
    pp = out["per_pattern"]
    assert (pp["d"]["precision"]["k"], pp["d"]["precision"]["n"]) == (1, 1)
    assert (pp["e"]["precision"]["k"], pp["e"]["precision"]["n"]) == (0, 1)
    assert (pp["i"]["precision"]["k"], pp["i"]["precision"]["n"]) == (1, 1)
    assert (pp["i"]["recall"]["k"], pp["i"]["recall"]["n"]) == (1, 1)
    assert (pp["a"]["recall"]["k"], pp["a"]["recall"]["n"]) == (0, 1)
    assert pp["c"]["precision"]["n"] == 0 and pp["c"]["precision"]["value"] is None
    assert pp["i"]["enabled"] is False and pp["h"]["enabled"] is True


def test_confusion_and_distance_bins_by_hand() -> None:
    frames = hand_case()
    m = matches_table(frames, ENABLED, P)
    table = confusion(m[(m.extractor == "split") & (m.run == "all")])
    expected = {("d", "d"): 1, ("i", "i"): 1, ("e", "none"): 1, ("a", "none"): 1,
                ("none", "e"): 1, ("none", "b"): 1}  # fmt: skip
    for (lab, found), count in expected.items():
        assert table.loc[lab, found] == count
    assert int(table.to_numpy().sum()) == sum(expected.values())
    conf = m[(m.extractor == "split") & (m.run == "configured")]
    dist = by_distance(conf, P.distance_bins_m).set_index("distance_m")
    # A hit, B and D missed; C missed; beyond the range E found and F not
    assert (dist.loc["1–2", "recall"].k, dist.loc["1–2", "recall"].n) == (1, 3)
    assert (dist.loc["2–3", "recall"].k, dist.loc["2–3", "recall"].n) == (0, 1)
    assert (dist.loc["3–4", "recall"].k, dist.loc["3–4", "recall"].n) == (0, 0)
    assert (dist.loc["4–6", "recall"].k, dist.loc["4–6", "recall"].n) == (1, 2)
    assert list(dist.index)[-1] == "≥ 10"
    assert dist.loc["1–2", "error_deg"] == pytest.approx(1.0)
    assert list(causes(conf, "fn").index) == ["detector", "occlusion", "pattern"]


def test_wilson_interval_matches_the_formula() -> None:
    k, n, z = 188, 200, 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    lo, hi = Rate(k, n).interval
    assert lo == pytest.approx(centre - half, abs=1e-9) and hi == pytest.approx(
        centre + half, abs=1e-9
    )
    assert str(Rate(188, 200)) == "0.94 (188/200)"
    assert Rate(0, 0).value is None and Rate(0, 0).interval is None


def random_frames(seed: int, n: int = 60) -> list[FrameResult]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        doors, dets = [], []
        for j in range(rng.integers(0, 4)):
            centre = rng.uniform(-180, 180)
            pattern = str(rng.choice(list("abcdefghij") + [""]))
            doors.append(door(f"door{j}", centre - 10, centre + 10, pattern, rng.uniform(0.5, 6)))
            if rng.random() < 0.7:  # a detection near it, sometimes beyond the tolerance
                e = rng.normal(0, 2.5, 2)
                dets.append(
                    det(centre - 10 + e[0], centre + 10 + e[1], str(rng.choice(list("abcdefghij"))))
                )
        for _ in range(rng.integers(0, 2)):
            c = rng.uniform(-180, 180)
            dets.append(det(c - 8, c + 8, str(rng.choice(list("abcdefghij")))))
        out.append(frame(i, doors, dets))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_precision_and_recall_agree_with_sklearn(seed: int) -> None:
    frames = random_frames(seed)
    m = matches_table(frames, ENABLED, P)
    m = m[m.outcome != "ignored"]
    out = frame_metrics(m, frames_table(frames), ENABLED, P)
    conf = m[m.run == "configured"]
    # each outcome row as a (truth, prediction) pair: tp (1, 1), fp (0, 1), fn (1, 0)
    y_true = conf.outcome.isin(["tp", "fn"]).astype(int)
    y_pred = conf.outcome.isin(["tp", "fp"]).astype(int)
    assert out["precision"]["value"] == pytest.approx(precision_score(y_true, y_pred), abs=1e-6)
    assert out["recall"]["value"] == pytest.approx(recall_score(y_true, y_pred), abs=1e-6)
    every = m[m.run == "all"]
    for p in "abcdefghij":
        rows = every[(every.det_pattern == p) & every.outcome.isin(["tp", "fp"])]
        if len(rows):
            expect = precision_score((rows.outcome == "tp").astype(int), np.ones(len(rows)))
            assert out["per_pattern"][p]["precision"]["value"] == pytest.approx(expect, abs=1e-6)
        rows = every[(every.label_pattern == p) & every.outcome.isin(["tp", "fn"])]
        if len(rows):
            expect = recall_score(np.ones(len(rows)), (rows.outcome == "tp").astype(int))
            assert out["per_pattern"][p]["recall"]["value"] == pytest.approx(expect, abs=1e-6)


def test_every_detection_and_detectable_door_has_exactly_one_outcome() -> None:
    frames = random_frames(5)
    m = matches_table(frames, ENABLED, P)
    conf = m[m.run == "configured"]
    n_det = sum(sum(d.pattern in ENABLED for d in f.detections["split"]) for f in frames)
    near = sum(d.detectable and d.distance <= 3.0 for f in frames for d in f.labels.doors)
    far = sum(d.detectable and d.distance > 3.0 for f in frames for d in f.labels.doors)
    assert near > 0 and far > 0
    assert int(conf.outcome.isin(["tp", "fp", "ignored"]).sum()) == n_det
    assert int(conf.outcome.isin(["tp", "fn"]).sum()) == near
    found_far = (conf.outcome == "ignored") & (conf.label_pattern != "")
    assert int(found_far.sum() + (conf.outcome == "unseen").sum()) == far
    assert (conf.distance_m[conf.outcome.isin(["tp", "fn"])] <= 3.0).all()
    assert isinstance(conf, pd.DataFrame)


def test_hits_never_decrease_as_the_tolerance_widens() -> None:
    from doorbench.camera import OmniCamera
    from doorbench.config import Params
    from doorbench.evaluate.dataset import DatasetResult
    from doorbench.evaluate.summary import TOLERANCES_DEG, tolerance_sensitivity

    result = DatasetResult("r.mcap", OmniCamera(), {}, Params(), random_frames(3))
    rows = tolerance_sensitivity(result)
    assert [r["tolerance_deg"] for r in rows] == list(TOLERANCES_DEG)
    # the assignment maximises the pairs within tolerance: a wider one can only add hits
    hits = [r["recall"]["k"] for r in rows]
    assert hits == sorted(hits) and hits[0] < hits[-1]


@pytest.mark.parametrize(
    ("k", "n", "confidence"),
    [(0, 20, 0.95), (20, 20, 0.95), (0, 1, 0.95), (1, 1, 0.95), (7, 31, 0.9), (188, 200, 0.99),
     (0, 5, 0.8)],
)  # fmt: skip
def test_wilson_interval_agrees_with_statsmodels(k: int, n: int, confidence: float) -> None:
    want = proportion_confint(k, n, alpha=1 - confidence, method="wilson")
    rate = Rate(k, n, confidence)
    assert rate.interval == pytest.approx(want, abs=1e-12)
    assert rate.value == k / n
    lo, hi = rate.interval
    assert 0.0 <= lo <= k / n <= hi <= 1.0
    if k == 0:
        assert lo == pytest.approx(0.0, abs=1e-15)
    if k == n:
        assert hi == pytest.approx(1.0, abs=1e-15)
    assert rate.complement().interval == pytest.approx((1 - hi, 1 - lo), abs=1e-12)
