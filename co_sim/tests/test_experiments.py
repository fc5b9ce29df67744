"""Experiments 1-3 of METHOD.md section 7, in co-simulation of the plant FMU.

Outcomes are measured; only what the physics supports is asserted: the naive
trajectory's ideal torque diverges like 1/kappa, the robust + multi-model run
crosses within its bounds without saturating, and on the same model error the
full single-model CTC on the criterion trajectory demands more torque than the
multi-model law on the robust one.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import fivebar_params
from co_sim import scenario as sc
from co_sim.master import simulate
from co_sim.report import ideal_torques, singular_coefficient

SCEN = Path(__file__).resolve().parent.parent / "scenarios"


@pytest.fixture(scope="module")
def runs(planner_trajectories: Path, plant_fmu2: Path) -> dict:
    return {n: simulate(sc.load(SCEN / f"{n}.toml")).summary
            for n in ("naive", "criterion-full", "robust-multimodel")}


def test_exp1_naive_ideal_torque_diverges(planner_trajectories: Path) -> None:
    """tau = a + b kappa + c / kappa near the crossing: c (the 1/kappa divergence) is
    large for the naive trajectory and about zero for the criterion one, and the naive
    torque changes sign through the singularity as 1/kappa does."""
    p = fivebar_params.load()
    c = {}
    for v in ("naive", "criterion"):
        t, tau, kappa = ideal_torques(planner_trajectories / f"{v}.csv", p)
        c[v] = np.max(np.abs(singular_coefficient(tau, kappa)))
        if v == "naive":
            ok = np.all(np.isfinite(tau), axis=1)
            before = np.flatnonzero(ok & (kappa > 0) & (kappa < 0.015))[-1]
            after = np.flatnonzero(ok & (kappa < 0) & (kappa > -0.015))[0]
            assert np.all(np.sign(tau[before]) == -np.sign(tau[after]))
    assert c["naive"] > 1e-3                 # beyond the drive limit for |kappa| < c / tau_max
    assert c["naive"] > 20 * c["criterion"]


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


def test_exp5_workspace_gain_figure(tmp_path: Path) -> None:
    """Allowing the crossing adds the other assembly mode's region: the area can only grow."""
    from co_sim.report import workspace_section

    text = "\n".join(workspace_section(tmp_path))
    assert (tmp_path / "workspace.png").stat().st_size > 10_000
    one, both = (float(v) for v in re.findall(r"([0-9.]+) cm\^2", text)[:2])
    assert both > one > 0
