"""Speed of the omni door detector (Posada §2), stage by stage, on one core.

Each stage is timed over the same frames (decoded and converted to grey beforehand), best
of ``repeats`` passes, after a warm-up that compiles the numba kernels. Times are the
process's CPU time (OpenCV held to one thread, numba kernels are serial), so other work on a
shared machine does not count. The floor is equalisation + Gaussian + Canny alone, measured
in the same run, its passes taking turns with the whole detector's; the detector's goal is
to stay within 3x of it and above 250 frames/s on one core.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from functools import partial
from itertools import islice
from typing import Any

import cv2
import numpy as np

from doorbench.benchmarks import BenchRow
from doorbench.camera import Camera
from doorbench.data.spec import RecordingSpec
from doorbench.detect import edges as E
from doorbench.detect.extractors import hough_segments, lsd_segments, split_segments
from doorbench.detect.lines import line_stage
from doorbench.detect.linking import link_stage
from doorbench.detect.patterns import recognise_matches
from doorbench.detect.pipeline import DetectorParams, detect, run_stages
from doorbench.detect.registry import DETECTORS, LINE_EXTRACTORS, PAPER_DETECTOR
from doorbench.records import Frame

GROUP = "detect"


def _best(fn: Callable[[Any], object], items: Sequence[Any], repeats: int) -> float:
    """Best CPU seconds per item over ``repeats`` passes."""
    return _interleaved({"": fn}, items, repeats)[""]


def _interleaved(
    fns: dict[str, Callable[[Any], object]], items: Sequence[Any], repeats: int
) -> dict[str, float]:
    """Best CPU seconds per item of each function, their passes taking turns, so that a
    ratio between them compares passes made under the same load."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(repeats):
        for name, fn in fns.items():
            t = time.process_time()
            for it in items:
                fn(it)
            best[name] = min(best[name], time.process_time() - t)
    return {name: t / max(len(items), 1) for name, t in best.items()}


def _detect(camera: Camera, extractor: str, grey: np.ndarray) -> object:
    return detect(grey, camera, DetectorParams(extractor=extractor))


def _rig(camera: Camera, grey: np.ndarray) -> object:
    return detect(grey, camera, DetectorParams(geometry="rig"))


def _detector(camera: Camera, name: str, grey: np.ndarray) -> object:
    return DETECTORS[name].detect(Frame(0, 0, grey), camera, DetectorParams(), {})


def _floor(camera: Camera, p: E.EdgeParams) -> Callable[[np.ndarray], np.ndarray]:
    usable, _ = E._masks(camera, p.mask_margin)
    return lambda g: E.canny(E.equalise(g, usable), p)


def run(spec: RecordingSpec, frames: int = 200, repeats: int = 3, **_: object) -> list[BenchRow]:
    """Per-stage times (ms/frame), frames/s and the ratio to the floor."""
    rec = spec.open()
    camera = rec.camera
    images = [E.to_grey(f.image) for f in islice(rec.frames(), frames)]
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        return _measure(images, camera, repeats, f"{len(images)} frames of {spec.path.name}")
    finally:
        cv2.setNumThreads(threads)


def _measure(images: list[np.ndarray], camera: Camera, repeats: int, note: str) -> list[BenchRow]:
    p = DetectorParams()
    run_stages(images[0], camera, p)  # compile / load the numba kernels
    stages = [run_stages(g, camera, p) for g in images]
    ep, lp = p.edges, p.lines

    def state(img: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, int]]:
        """A stage's input to the morphology kernels: its codes, pixels, image size."""
        ys, xs = E.pixels(img)
        return (E.codes(ys, xs, img.shape), ys, xs, img.shape)

    def op(kernel: Callable[..., object], *args: object) -> Callable[[Any], object]:
        return lambda s: kernel(s[0].copy(), s[1], s[2], *args)

    canny_in = [state(s.edges.canny) for s in stages]
    thinned = [state(s.edges.thinned) for s in stages]
    bridged = [state(s.edges.bridged) for s in stages]
    pruned = [state(s.edges.pruned) for s in stages]
    usable, _ = E._masks(camera, p.edges.mask_margin)
    rows: list[tuple[str, float]] = [
        ("equalisation", _best(lambda g: E.equalise(g, usable), images, repeats)),
        (
            "Gaussian + Canny",
            _best(lambda g: E.canny(g, ep), [s.edges.equalised for s in stages], repeats),
        ),
        (
            "neighbourhood codes",
            _best(lambda s: E.codes(*s[1:]), canny_in, repeats),
        ),
        ("thinning", _best(op(E._thin, E.THIN_LUT_1, E.THIN_LUT_2), canny_in, repeats)),
        ("gap bridging", _best(op(E._bridge, E.BRIDGE_LUT), thinned, repeats)),
        (
            "pruning",
            _best(op(E._prune, E.END_LUT, E.JUNCTION_LUT, ep.prune_length), bridged, repeats),
        ),
        (
            "isolated pixels (and raster order)",
            _best(lambda s: E._clean(s[0].copy(), s[1], s[2], s[1].size), pruned, repeats),
        ),
        ("edge stage (all of §2.1)", _best(lambda g: E.edge_stage(g, camera, ep), images, repeats)),
        ("edge linking", _best(lambda s: link_stage(s.edges), stages, repeats)),
        (
            "split segmentation",
            _best(lambda s: split_segments(s.contours, lp.split_tolerance), stages, repeats),
        ),
        (
            "line stage (all of §2.2)",
            _best(lambda s: line_stage(s.contours, camera, lp), stages, repeats),
        ),
        (
            "door-frame patterns (§2.3)",
            _best(lambda s: recognise_matches(s.lines, camera, p.patterns), stages, repeats),
        ),
        (
            "LSD segments (baseline)",
            _best(lambda s: lsd_segments(s.edges.equalised, p.baselines), stages, repeats),
        ),
        (
            "Hough segments (baseline)",
            _best(lambda s: hough_segments(s.edges.cleaned, p.baselines), stages, repeats),
        ),
    ]
    fns: dict[str, Callable[[Any], object]] = {"floor": _floor(camera, ep)}
    fns |= {ex: partial(_detect, camera, ex) for ex in LINE_EXTRACTORS}
    fns["split, geometry: rig"] = partial(_rig, camera)
    fns |= {name: partial(_detector, camera, name) for name in DETECTORS}
    timed = _interleaved(fns, images, repeats)
    floor = timed.pop("floor")
    whole = timed
    out = [BenchRow(GROUP, f"stage: {name}", t * 1e3, "ms/frame", "") for name, t in rows]
    out.append(BenchRow(GROUP, "floor: equalise + Gaussian + Canny", floor * 1e3, "ms/frame", note))
    for ex, t in whole.items():
        out.append(BenchRow(GROUP, f"detector ({ex}): time", t * 1e3, "ms/frame", ""))
        out.append(
            BenchRow(
                GROUP,
                f"detector ({ex}): frames/s, one core",
                1.0 / t,
                "frames/s",
                "goal >= 250" if ex == PAPER_DETECTOR else "",
            )
        )
        out.append(
            BenchRow(
                GROUP,
                f"detector ({ex}): ratio to floor",
                t / floor,
                "x",
                "goal <= 3" if ex == PAPER_DETECTOR else "",
            )
        )
    edge_px = float(np.mean([(s.edges.canny > 0).sum() for s in stages]))
    out.append(BenchRow(GROUP, "Canny edge pixels per frame", edge_px, "px", "mean"))
    out.append(
        BenchRow(
            GROUP,
            "doors per frame",
            float(np.mean([len(s.matches) for s in stages])),
            "doors",
            "mean",
        )
    )
    return out
