"""The three variants: crossing, criterion, torque behaviour at kappa = 0, limits, errors."""
from __future__ import annotations

import numpy as np
import pytest

import trajectories
from trajectories.planner import PlanningError, SolverFailure


def near_crossing(traj: trajectories.Trajectory, offsets: np.ndarray) -> dict:
    tc = traj.crossing_times[0]
    return traj.evaluate(np.r_[tc - offsets[::-1], tc, tc + offsets])


def test_all_variants_cross_once_rest_to_rest(plans, cfg, params):
    for v, tr in plans.items():
        t = np.linspace(0, tr.duration, 3501)
        e = tr.evaluate(t)
        k = e["kappa"][:, 0]
        assert np.sum(np.diff(np.sign(k[k != 0])) != 0) == 1, v
        assert np.sign(k[0]) == 1 and np.sign(k[-1]) == -1, v
        np.testing.assert_allclose(e["X"][0], cfg.start, atol=1e-12)
        np.testing.assert_allclose(e["X"][-1], cfg.end, atol=1e-12)
        for X in tr.cartesian(np.array([0.0, tr.duration]))[1:3]:
            np.testing.assert_allclose(X, 0.0, atol=1e-9)
        c = tr.metadata["report"]["crossings"][0]
        assert abs(c["kappa"]) < 1e-12 and c["speed_m_s"] >= cfg.cross_speed_min * (1 - 1e-9), v
        assert abs(c["t_s"] - cfg.crossings[0] * tr.duration) < 1e-12
        assert tr.duration == cfg.duration


@pytest.mark.parametrize("variant", ["criterion", "robust"])
def test_criterion_met_and_torque_bounded_through_crossing(plans, cfg, params, variant):
    tr = plans[variant]
    res = tr.metadata["report"]["crossings"][0]["criterion_residual"]
    assert abs(res) < 1e-8
    offsets = np.logspace(-8, -2, 25)
    e = near_crossing(tr, offsets)
    tau = e["tau"]
    assert np.all(np.isfinite(tau))
    assert np.max(np.abs(tau)) < params.tau_max
    # continuity: the torque just beside t_c tends to the value at t_c (l'Hopital)
    mid = len(offsets)
    np.testing.assert_allclose(tau[mid - 1], tau[mid], atol=1e-5)
    np.testing.assert_allclose(tau[mid + 1], tau[mid], atol=1e-5)
    # and the limits hold on a dense grid (the solver saw only its coarse grid)
    d = tr.evaluate(np.linspace(0, tr.duration, 2001))
    assert np.max(np.abs(d["tau"])) <= params.tau_max
    assert np.max(np.abs(d["qd"])) <= cfg.qd_max
    assert np.min(np.abs(d["type1"])) >= cfg.type1_min
    assert np.min(d["elbow_gap"]) >= cfg.elbow_gap_min


def test_naive_torque_diverges_like_one_over_kappa(plans):
    tr = plans["naive"]
    assert abs(tr.metadata["report"]["crossings"][0]["criterion_residual"]) > 1e-2
    offsets = np.logspace(-7, -4, 13)
    for side in (-1, 1):
        e = tr.evaluate(tr.crossing_times[0] + side * offsets)
        k = np.abs(e["kappa"][:, 0])
        tau = np.linalg.norm(e["tau_deg"], axis=1)
        slope = np.polyfit(np.log(k), np.log(tau), 1)[0]
        assert abs(slope + 1.0) < 0.02, slope


def test_robust_keeps_degenerate_term_small_in_band(plans, cfg):
    rb, cr = plans["robust"], plans["criterion"]
    grid = np.linspace(0, rb.duration, cfg.n_samples + 1)
    e = rb.evaluate(grid[np.abs(grid - rb.crossing_times[0]) > 1e-9])
    band = np.abs(e["kappa"][:, 0]) < cfg.kappa_band
    assert band.sum() >= 5
    assert np.max(np.abs(e["tau_deg"][band])) <= cfg.tau_deg_max * (1 + 1e-6)
    ts_wp = np.abs(np.sum(e["t_s"] * e["w_p"], 1))
    assert np.max(ts_wp[band]) <= cfg.band_criterion_tol * (1 + 1e-6)
    # robust buys something over the crossing-instant criterion alone
    assert rb.metadata["report"]["band_max_abs_tau_deg_Nm"] < 0.7 * cr.metadata["report"][
        "band_max_abs_tau_deg_Nm"]


def test_start_outside_workspace_is_rejected(cfg):
    with pytest.raises(PlanningError, match=r"endpoints.start .* outside the workspace"):
        trajectories.plan("robust", cfg.with_changes(start=(0.0, 0.3)))


def test_endpoints_in_same_mode_are_rejected(cfg):
    with pytest.raises(PlanningError, match="in the same assembly mode"):
        trajectories.plan("criterion", cfg.with_changes(end=(0.0, 0.13)))


def test_type1_clearance_of_endpoint_is_named(cfg):
    with pytest.raises(PlanningError, match="limits.type1_min"):
        trajectories.plan("criterion", cfg.with_changes(type1_min=0.9))


def test_unreachable_torque_limit_reports_ipopt_status(cfg):
    with pytest.raises(SolverFailure) as ex:
        trajectories.plan("criterion", cfg.with_changes(tau_max=0.02, max_iter=60))
    assert ex.value.status in ("Infeasible_Problem_Detected", "Maximum_Iterations_Exceeded",
                               "Restoration_Failed", "Local_Infeasibility")
    assert any("torque" in name for name, _ in ex.value.worst), ex.value.worst


def test_bad_variant_is_rejected(cfg):
    with pytest.raises(PlanningError, match="variant = 'fast'"):
        trajectories.plan("fast", cfg)
