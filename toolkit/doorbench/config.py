"""The composite parameter object: every stage's frozen parameters in one YAML file.

Defaults are the papers' values (each stage documents its own). ``load``/``save`` go through
:mod:`doorbench.params`, which rejects unknown keys and bad values with a message naming the
key (``unknown parameter detector.edges.canny_sigmaa``). A YAML file may give only the keys
it changes; the rest keep their defaults, or a preset's values.

Presets are parameter files shipped with the package (``doorbench/presets/``):
``paper-literal`` sets every reading to the papers' words and turns off every gate the
papers do not have (README, "Paper readings chosen").
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

from doorbench.bayes.params import BayesParams
from doorbench.detect.pipeline import DetectorParams
from doorbench.errors import DoorbenchError
from doorbench.evaluate.matching import MatchParams
from doorbench.params import from_mapping, parse_mapping, read_mapping, save_yaml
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


PRESETS = {"paper-literal": "paper_literal.yaml"}  # name -> file in doorbench/presets


def preset_file(name: str) -> Traversable:
    """The packaged file of preset ``name``."""
    if name not in PRESETS:
        raise DoorbenchError(f"unknown preset {name!r} (known: {', '.join(sorted(PRESETS))})")
    return importlib.resources.files("doorbench").joinpath("presets", PRESETS[name])


def _merged(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``top``'s keys, nested mappings merged key by key."""
    out = dict(base)
    for k, v in top.items():
        nested = isinstance(v, Mapping) and isinstance(out.get(k), Mapping)
        out[k] = _merged(out[k], v) if nested else v
    return out


def load(path: str | Path | None = None, preset: str | None = None) -> Params:
    """Parameters from a YAML file and/or a preset (the file's keys over the preset's);
    missing keys keep their defaults. Errors name the file (or preset) and the key."""
    data: dict[str, Any] = {}
    where = []
    if preset is not None:
        where.append(f"preset {preset}")
        data = parse_mapping(preset_file(preset).read_text(), where[-1])
    if path is not None:
        where.append(str(path))
        data = _merged(data, read_mapping(path))
    try:
        return from_mapping(Params, data)
    except DoorbenchError as exc:
        raise DoorbenchError(f"{' + '.join(where) or 'parameters'}: {exc}") from exc


def save(params: Params, path: str | Path) -> None:
    save_yaml(params, path)
