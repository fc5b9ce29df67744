"""Experiments 1-3 of METHOD.md section 7, in co-simulation of the plant FMU.

Outcomes are measured; only what the physics supports is asserted: the naive
trajectory's ideal torque diverges like 1/kappa, the robust + multi-model run
crosses within its bounds without saturating, and on the same model error the
full single-model CTC on the criterion trajectory demands more torque than the
multi-model law on the robust one.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fivebar_params
from co_sim import scenario as sc
from co_sim.master import simulate
from co_sim.report import ideal_torques

SCEN = Path(__file__).resolve().parent.parent / "scenarios"


@pytest.fixture(scope="module")
def runs(planner_trajectories: Path, plant_fmu2: Path) -> dict:
    return {n: simulate(sc.load(SCEN / f"{n}.toml")).summary
            for n in ("naive", "criterion-full", "robust-multimodel")}


def test_exp1_naive_ideal_torque_diverges(planner_trajectories: Path) -> None:
    """tau ~ c / kappa near the crossing: |tau| |kappa| stays away from 0 for the naive
    trajectory, while it vanishes for the criterion one (bounded torque)."""
    p = fivebar_params.load()
    near = {}
    for v in ("naive", "criterion"):
        t, tau, kappa = ideal_torques(planner_trajectories / f"{v}.csv", p)
        mag = np.nanmax(np.abs(tau), axis=1)
        band = (np.abs(kappa) < 0.02) & np.isfinite(mag)
        assert band.sum() >= 2, f"{v}: no samples near kappa = 0"
        near[v] = (mag[band], np.abs(kappa[band]))
    naive_mag, naive_k = near["naive"]
    crit_mag, crit_k = near["criterion"]
    assert np.max(naive_mag) > p.tau_max                      # beyond the drive near kappa = 0
    assert np.max(naive_mag) > 10 * np.max(crit_mag)
    # 1/kappa law: the product stays of the same order over the band for the naive one
    prod = naive_mag * naive_k
    assert np.min(prod) > 0.1 * np.max(prod)


def test_exp1_naive_closed_loop_fails(runs: dict) -> None:
    s = runs["naive"]
    assert not s["success"]
    assert s["saturated_fraction"] > 0 or s["first_fault_code"] != 0 or not s["crossed"]


def test_exp3_robust_multimodel_crosses_within_bounds(runs: dict) -> None:
    s = runs["robust-multimodel"]
    assert s["crossed"] and s["success"], s
    assert s["kappa_crossings"] == 1
    assert s["max_abs_torque_Nm"] < 1.5
    assert s["saturated_fraction"] == 0.0
    assert s["max_tracking_error_mm"] <= s["bounds"]["max_tracking_error_mm"]
    assert s["simplified_model_fraction"] > 0          # the band was actually used


def test_exp2_full_ctc_demands_more_than_multimodel(runs: dict) -> None:
    """Same model error, same sensors: the full single-model law's peak demand exceeds
    the multi-model law's (the degenerate term it keeps)."""
    full, multi = runs["criterion-full"], runs["robust-multimodel"]
    assert full["model_error"] == multi["model_error"]
    peak_full = full["max_abs_torque_Nm"] if full["max_abs_torque_Nm"] is not None else np.inf
    assert peak_full > multi["max_abs_torque_Nm"]
