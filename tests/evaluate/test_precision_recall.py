"""Average precision as the field computes it: by hand on a small case, 1.0 for a perfect
ranking, and the same number as pycocotools on boxes that reproduce the same matches."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from doorbench.evaluate.precision_recall import pr_curve


def test_average_precision_by_hand() -> None:
    # ranked: tp, fp, tp; three doors: precision 1, 1/2, 2/3 at recall 1/3, 1/3, 2/3
    c = pr_curve(np.array([0.9, 0.8, 0.7]), np.array([True, False, True]), positives=3)
    assert np.allclose(c.precision, [1, 0.5, 2 / 3])
    assert np.allclose(c.recall, [1 / 3, 1 / 3, 2 / 3])
    points = np.linspace(0, 1, 101)
    # interpolated precision: 1 up to recall 1/3, 2/3 up to 2/3, 0 beyond (never reached)
    want = np.where(points <= 1 / 3 + 1e-12, 1.0, np.where(points <= 2 / 3 + 1e-12, 2 / 3, 0.0))
    assert c.ap == pytest.approx(want.mean())
    assert c.operating == pytest.approx((2 / 3, 2 / 3))


def test_a_perfect_ranking_has_ap_one_and_no_positive_none() -> None:
    scores = np.array([0.9, 0.8, 0.7, 0.2, 0.1])
    tp = np.array([True, True, True, False, False])
    assert pr_curve(scores, tp, positives=3).ap == pytest.approx(1.0)
    assert np.isnan(pr_curve(scores, np.zeros(5, bool), positives=0).ap)


def test_the_same_ap_as_pycocotools() -> None:
    """Each true positive is a detection box on its own truth box, each false positive a box
    on no truth, each miss a truth box with no detection: COCO (IoU 0.5) then makes exactly
    our matches, so its AP must be ours."""
    coco = pytest.importorskip("pycocotools.coco")
    cocoeval = pytest.importorskip("pycocotools.cocoeval")
    rng = np.random.default_rng(7)
    n_det, n_miss = 60, 9
    scores = np.round(rng.uniform(0, 1, n_det), 3)
    is_tp = rng.uniform(0, 1, n_det) < 0.6
    positives = int(is_tp.sum()) + n_miss
    images, truth, dets = [], [], []
    for i in range(n_det):  # one image per detection keeps the matches unambiguous
        images.append({"id": i, "width": 100, "height": 100})
        if is_tp[i]:
            truth.append({"id": len(truth) + 1, "image_id": i, "category_id": 1,
                          "bbox": [10, 10, 20, 20], "area": 400, "iscrowd": 0})  # fmt: skip
        dets.append({"image_id": i, "category_id": 1, "bbox": [10, 10, 20, 20] if is_tp[i]
                     else [60, 60, 20, 20], "score": float(scores[i])})  # fmt: skip
    for j in range(n_miss):
        images.append({"id": n_det + j, "width": 100, "height": 100})
        truth.append({"id": len(truth) + 1, "image_id": n_det + j, "category_id": 1,
                      "bbox": [10, 10, 20, 20], "area": 400, "iscrowd": 0})  # fmt: skip
    with contextlib.redirect_stdout(io.StringIO()):
        gt = coco.COCO()
        gt.dataset = {"images": images, "annotations": truth, "categories": [{"id": 1}]}
        gt.createIndex()
        dt = gt.loadRes(dets)
        e = cocoeval.COCOeval(gt, dt, "bbox")
        e.params.iouThrs = np.array([0.5])
        e.params.maxDets = [1, 10, 1000]
        e.params.areaRng = [[0, 1e10]]
        e.params.areaRngLbl = ["all"]
        e.evaluate()
        e.accumulate()
    theirs = float(e.eval["precision"][0, :, 0, 0, -1].mean())
    # COCO ranks all images' detections by score with a stable sort in image order
    assert pr_curve(scores, is_tp, positives).ap == pytest.approx(theirs, abs=1e-12)
