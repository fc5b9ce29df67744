"""Short soak (make test): 1 min of trajectory time of crossings back and forth through the bench
runtime (SIL, free running). `make soak` runs the same for 10 min (reliability/soak.py)."""
from __future__ import annotations

from pathlib import Path

from reliability.soak import back_and_forth, run_soak


def test_back_and_forth_trajectory_alternates_assembly_mode(tmp_path: Path) -> None:
    import numpy as np
    p = back_and_forth(tmp_path / "bf.csv", 3)
    rows = np.loadtxt(p, delimiter=",", comments="#", skiprows=3)
    assert np.allclose(np.diff(rows[:, 0]), 1e-3)
    k = rows[:, 13]
    assert np.sum(np.diff(np.sign(k)) != 0) == 3  # three crossings of kappa = 0


def test_short_soak_no_drift_no_growth_no_loss(tmp_path: Path) -> None:
    r = run_soak(1.0, tmp_path)
    assert r.exit_code == 0
    assert r.crossings_done == r.crossings_planned
    assert r.rows == r.rows_expected and r.log_dropped == 0, "log records lost"
    # the constraint is held at the integrator's tolerance, and it does not drift
    assert r.residual_max_m < 1e-8
    assert r.residual_last_m <= 2.0 * r.residual_first_m + 1e-12
    assert r.rss_end_kib - r.rss_start_kib <= 1024, "bench memory grows"
    assert r.track_err_last_mm <= 1.05 * r.track_err_first_mm + 1e-3, "tracking drifts"
