"""The controller against the plant FMU (build/fmu/FiveBar.fmu), driven with fmpy's FMU2Slave.

- open loop: the full model's torques reproduce the planned motion in the plant;
- closed loop far from singularities: full CTC tracks within 1e-4 rad;
- closed loop through a crossing (a free coast recorded from the plant): with an
  exact model both laws cross; with a 20 % inertia error the full law's demand
  is measured and recorded (build/controller/inertia_error.json).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from controller import binding as b
from conftest import quintic_rows
from plant import Plant, closed_loop, record_coast

CA, CB, T = (-0.02, 0.13), (0.03, 0.115), 0.3  # |kappa| > 0.68 all along
RESULTS = b.REPO / "build" / "controller"


def quintic(t: float):
    Ca, Cb = np.array(CA), np.array(CB)
    s = min(max(t / T, 0.0), 1.0)
    u = s**3 * (10 - 15 * s + 6 * s * s)
    ud = (30 * s * s - 60 * s**3 + 30 * s**4) / T
    udd = (60 * s - 180 * s * s + 120 * s**3) / T**2
    return Ca + u * (Cb - Ca), ud * (Cb - Ca), udd * (Cb - Ca)


def test_full_model_torques_reproduce_the_motion_in_the_plant(params):
    h = 1e-4  # torque held over each step at its mid-point value
    p0, _, _ = b.state_from_cartesian(*quintic(0.0), params)
    plant = Plant(params, p0[:2], (0.0, 0.0), 1, tau_max=1e3)
    err, kmin = 0.0, 1.0
    try:
        for k in range(int(round(T / h))):
            p, pd, pdd = b.state_from_cartesian(*quintic((k + 0.5) * h), params)
            kmin = min(kmin, abs(np.sin(p[3] - p[2])))
            y = plant.step(h, b.tau_full(p, pd, pdd, params))
            q, _ = b.igm(quintic((k + 1) * h)[0], params)
            err = max(err, abs(y["q[1]"] - q[0]), abs(y["q[2]"] - q[1]))
    finally:
        plant.close()
    print(f"open loop: max |q_plant - q_planned| = {err:.3g} rad (min |kappa| {kmin:.2f})")
    assert kmin > 0.5 and err < 1e-6


@pytest.mark.parametrize("delay", [0, 1])
def test_full_ctc_tracks_far_from_singularities(params, delay):
    traj = b.Trajectory.from_array(quintic_rows(params, CA, CB, T), params)
    cfg = b.Config.default(params).with_changes(variant="full", ff_advance=(delay + 0.5) * 1e-3)
    r = closed_loop(params, cfg, traj, t_extra=0.1, delay=delay)
    e = np.max(np.abs([r["e1"], r["e2"]]))
    print(f"full CTC, delay {delay}: max |e| = {e:.3g} rad, "
          f"max |tau| = {np.max(np.abs([r['td1'], r['td2']])):.3g} N.m")
    assert r["fault"][-1] == 0 and r["t"][-1] >= T + 0.1 - 1e-9
    assert e < 1e-4


@pytest.fixture(scope="module")
def coast(params) -> b.Trajectory:
    """0.2 s of free coast through kappa = 0 (from kappa ~ +0.52 to ~ -0.73)."""
    rows = record_coast(params, (0.005, 0.11), (0.0, -0.3), 0.2)
    assert rows[0, 13] > 0.3 and rows[-1, 13] < -0.3
    return b.Trajectory.from_array(rows, params)


def run_crossing(params, model, variant: str, coast: b.Trajectory, ff_advance: float = 0.0) -> dict:
    cfg = b.Config.default(model).with_changes(variant=variant, ff_advance=ff_advance)
    r = closed_loop(params, cfg, coast)
    td = np.abs(np.concatenate([r["td1"], r["td2"]]))
    return {
        "variant": variant,
        "ff_advance_s": ff_advance,
        "completed": bool(r["fault"][-1] == 0 and r["t"][-1] >= coast.span[1] - 1e-9),
        "fault": str(r["fault_message"]),
        "crossed": bool(np.sign(r["kappa"][-1]) == np.sign(coast.rows()[-1, 13])),
        "max_error_rad": float(np.max(np.abs([r["e1"], r["e2"]]))),
        "max_error_mm": float(1e3 * np.max(r["ex"])),
        "max_torque_demand_Nm": float(np.max(td)),
        "saturated_fraction": float(np.mean((np.abs(r["td1"]) > cfg.tau_max[0])
                                            | (np.abs(r["td2"]) > cfg.tau_max[1]))),
    }


@pytest.mark.parametrize("variant", ["full", "multimodel"])
def test_exact_model_crosses(params, coast, variant):
    m = run_crossing(params, params, variant, coast)
    print(m)
    assert m["completed"] and m["crossed"], m
    assert m["saturated_fraction"] == 0.0 and m["max_error_rad"] < 1e-3, m


def test_inertia_error_measured(params, coast):
    """What the laws do when the controller's inertias are off by +-20 % (measured, recorded),
    with the textbook law and with the feedforward centred on the delayed hold interval."""
    out = []
    for f in (1.0, 1.2, 0.8):
        model = params.with_changes(I1=params.I1 * f, m2=params.m2 * f, I2=params.I2 * f,
                                    mp=params.mp * f)
        for adv in (0.0, 1.5e-3):
            for variant in ("full", "multimodel"):
                m = run_crossing(params, model, variant, coast, adv)
                m["inertia_factor"] = f
                out.append(m)
                print(m)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "inertia_error.json").write_text(json.dumps(out, indent=2))
    for m in out:
        assert m["completed"] and m["crossed"] and np.isfinite(m["max_torque_demand_Nm"]), m
    # measured on this plant (README): as soon as the measured state is off the criterion
    # (model error, or a feedforward read ahead of the state), the full law's demand
    # explodes near kappa = 0 and saturates the drives; the multi-model law stays far
    # below the limit. The robot still coasts through on inertia in every case.
    off = [m for m in out if m["variant"] == "full" and (m["inertia_factor"] != 1.0
                                                         or m["ff_advance_s"] > 0)]
    assert len(off) == 5 and all(m["max_torque_demand_Nm"] > 100 * params.tau_max
                                 and m["saturated_fraction"] > 0 for m in off), off
    multi = [m for m in out if m["variant"] == "multimodel"]
    assert all(m["saturated_fraction"] == 0 and m["max_torque_demand_Nm"] < 0.1 * params.tau_max
               for m in multi), multi
