"""The composite parameter object: every stage's frozen parameters in one YAML file.

Defaults are the papers' values (each stage documents its own). ``load``/``save`` go through
:mod:`doorbench.params`, which rejects unknown keys and bad values with a message naming the
key (``unknown parameter detector.edges.canny_sigmaa``). A YAML file may give only the keys
it changes; the rest keep their defaults.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from doorbench.bayes.params import BayesParams
from doorbench.detect.pipeline import DetectorParams
from doorbench.evaluate.matching import MatchParams
from doorbench.params import load_yaml, save_yaml
from doorbench.track.ekf import EkfParams
from doorbench.track.state import DoorStateParams
from doorbench.track.tracker import TrackerParams


@dataclass(frozen=True)
class Params:
    detector: DetectorParams = field(default_factory=DetectorParams)  # Posada §2
    tracker: TrackerParams = field(default_factory=TrackerParams)  # Posada §3.1, §4
    ekf: EkfParams = field(default_factory=EkfParams)  # Posada §3.1
    state: DoorStateParams = field(default_factory=DoorStateParams)  # Posada §3.2
    bayes: BayesParams = field(default_factory=BayesParams)  # Lee et al.
    match: MatchParams = field(default_factory=MatchParams)  # design notes, Metrics


def load(path: str | Path) -> Params:
    """Parameters from a YAML file (missing keys keep their defaults)."""
    return load_yaml(Params, path)


def save(params: Params, path: str | Path) -> None:
    save_yaml(params, path)
