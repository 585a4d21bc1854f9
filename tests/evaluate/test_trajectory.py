"""The EKF's trajectories exported in TUM format are what evo reads, and evo's APE on them
gives the statistics doorbench reports."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from doorbench.evaluate.trajectory import STATISTICS, error_statistics
from doorbench.report.outputs import write_tum


def _estimates() -> pd.DataFrame:
    rng = np.random.default_rng(3)
    n = 40
    t = np.arange(n) * 0.3
    true_x, true_y = np.linspace(-2.5, -0.5, n), rng.uniform(-0.3, 0.3, n)
    true_theta = rng.uniform(-0.5, 0.5, n)
    x, y = true_x + rng.normal(0, 0.1, n), true_y + rng.normal(0, 0.1, n)
    theta = true_theta + rng.normal(0, 0.05, n)
    return pd.DataFrame({
        "run": 0, "track": 3, "door_id": "d1", "t_s": t, "x": x, "y": y, "theta": theta,
        "true_x": true_x, "true_y": true_y, "true_theta": true_theta,
        "position_error_m": np.hypot(x - true_x, y - true_y),
    })  # fmt: skip


def test_evo_ape_on_the_export_gives_the_same_statistics(tmp_path: Path) -> None:
    evo_metrics = pytest.importorskip("evo.core.metrics")
    file_interface = pytest.importorskip("evo.tools.file_interface")
    est = _estimates()
    paths = write_tum(est, tmp_path)
    assert [p.name for p in paths] == ["run0-track3-d1.est.tum", "run0-track3-d1.true.tum"]
    traj_est = file_interface.read_tum_trajectory_file(str(paths[0]))
    traj_ref = file_interface.read_tum_trajectory_file(str(paths[1]))
    ape = evo_metrics.APE(evo_metrics.PoseRelation.translation_part)
    ape.process_data((traj_ref, traj_est))
    theirs = ape.get_all_statistics()
    ours = error_statistics(est.position_error_m.to_numpy())
    for name in STATISTICS:
        assert ours[name] == pytest.approx(theirs[name], rel=1e-9), name
    # headings survive the quaternion round trip
    yaw = np.array([2 * math.atan2(q[3], q[0]) for q in traj_est.orientations_quat_wxyz])
    assert np.allclose(yaw, est.theta, atol=1e-9)


def test_statistics_by_hand() -> None:
    s = error_statistics(np.array([3.0, 4.0]))
    assert s["rmse"] == pytest.approx(math.sqrt(12.5)) and s["sse"] == 25.0
    assert (s["mean"], s["median"], s["std"], s["min"], s["max"]) == (3.5, 3.5, 0.5, 3.0, 4.0)
