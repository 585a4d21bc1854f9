"""A held-out suite of simulated recordings (issue #15): several seeds per domain, on
several rigs, with the dataset file ``doorbench eval`` reads (``suite.yaml``, each recording
with its ``domain``, see :mod:`doorbench.data.dataset_file`).

Nothing of the suite is seen when thresholds are chosen on the default dataset (the
default office floor, seed 0): its worlds are other buildings, drawn from other seeds, and
half of its recordings are taken with another rig. Recording ``k`` of a domain uses seed
``first_seed + k`` and rig ``RIGS[k % len(RIGS)]``, so every domain is seen on every rig.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from doorbench.camera import OmniCamera, Rig
from doorbench.sim.domains import DOMAINS, domain_world
from doorbench.sim.scenarios import SCENARIOS
from doorbench.sim.simulate import SimParams, simulate

# the default (Posada's) rig, and a taller robot whose camera is turned on its mount
RIGS: dict[str, Rig] = {
    "paper": Rig(),
    "tall-yawed": Rig(mount_height_m=1.3, yaw=0.4363323129985824),  # 25 deg
}
SUITE_FILE = "suite.yaml"
FIRST_SEED = 1000  # far from the default dataset's seed 0 and the tests' small seeds


@dataclass(frozen=True)
class SuiteRecording:
    name: str
    domain: str
    seed: int
    rig: str
    path: Path
    frames: int


def suite_plan(
    domains: Sequence[str] = DOMAINS, seeds: int = 2, first_seed: int = FIRST_SEED
) -> list[tuple[str, str, int, str]]:
    """(name, domain, seed, rig) of every recording of the suite, in order."""
    rigs = list(RIGS)
    return [
        (f"{d}-s{first_seed + k}-{rigs[k % len(rigs)]}", d, first_seed + k, rigs[k % len(rigs)])
        for d in domains
        for k in range(seeds)
    ]


def write_suite(
    out: Path,
    domains: Sequence[str] = DOMAINS,
    seeds: int = 2,
    frames: int = 150,
    workers: int = 1,
    progress: bool = True,
    params: SimParams | None = None,
    first_seed: int = FIRST_SEED,
) -> list[SuiteRecording]:
    """Simulate the suite into the folder ``out`` (all scenarios, ``frames`` per
    recording) and write its dataset file ``out/suite.yaml``."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, domain, seed, rig in suite_plan(domains, seeds, first_seed):
        path = out / f"{name}.mcap"
        summary = simulate(
            path,
            world=domain_world(domain, seed),
            scenarios=SCENARIOS,
            frames=frames,
            seed=seed,
            workers=workers,
            progress=progress,
            camera=OmniCamera().with_rig(RIGS[rig]),
            params=SimParams() if params is None else params,
            domain=domain,
        )
        written.append(SuiteRecording(name, domain, seed, rig, path, summary.frames))
    doc = {
        "recordings": [
            {"path": r.path.name, "name": r.name, "domain": r.domain} for r in written
        ]
    }
    head = (
        "# doorbench simulate --suite: held-out simulated recordings, per domain several seeds "
        f"and rigs ({', '.join(RIGS)}).\n# `doorbench eval {out / SUITE_FILE}` gives the "
        "pooled figures and the per-domain table.\n"
    )
    (out / SUITE_FILE).write_text(head + yaml.safe_dump(doc, sort_keys=False))
    return written
