"""Physics of the FiveBar FMU: energy, an independent reduced model, Type 2 crossings."""
from __future__ import annotations

import functools

import numpy as np
import pytest

import fivebar_params
from plant_fmu.tests import reduced_model
from plant_fmu.tests.conftest import FREE_CROSSING, run

OUT = ["q[1]", "q[2]", "qd[1]", "qd[2]", "kappa", "constraint.residual", "energy.total",
       "energy.kinetic", "energy.potential", "ee.x", "ee.y", "constraint.residualSolver"]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("tolerances,max_drift", [({}, 1e-6),
                                                  ({"solver.rtol": 1e-10, "solver.atol": 1e-12}, 1e-8)],
                         ids=["default-tolerances", "rtol1e-10"])
def test_energy_conserved_through_free_crossing(plant_factory, version, tolerances, max_drift):
    """Zero torque, no friction: E = T + V constant (relative drift < 1e-6 over 2 s at the
    default tolerances, < 1e-8 at rtol 1e-10), while the robot coasts through kappa = 0
    (the assembly mode changes) on inertia alone."""
    p = plant_factory(version)
    p.init({**FREE_CROSSING, **tolerances})
    _, out = run(p, 2.0, 1e-3, OUT)
    kappa, res, E = out[:, 4], out[:, 5], out[:, 6]
    assert kappa[0] > 0 and kappa.min() < 0, "the scenario must cross a Type 2 singularity"
    assert np.all(np.isfinite(out))
    drift = np.max(np.abs(E - E[0])) / abs(E[0])
    assert drift < max_drift, f"energy drift {drift:.3e}"
    assert res.max() < 1e-9, f"constraint residual {res.max():.3e} m"
    if tolerances:
        assert out[:, 11].max() < 1e-9, f"solver's residual before projection {out[:, 11].max():.3e} m"
    assert np.allclose(out[:, 7] + out[:, 8], E, rtol=0, atol=1e-15)


def test_energy_with_gravity_tilt(plant_factory):
    """Vertical mounting: kinetic and potential energy exchange, their sum stays constant."""
    p = plant_factory(2)
    p.init({**FREE_CROSSING, "gravity.tilt": np.pi / 2, "solver.rtol": 1e-10, "solver.atol": 1e-12})
    _, out = run(p, 1.0, 1e-3, OUT)
    E, V = out[:, 6], out[:, 8]
    assert np.ptp(V) > 1e-3 * abs(E[0]), "gravity must do work in this scenario"
    assert np.max(np.abs(E - E[0])) / abs(E[0]) < 1e-6


def test_friction_dissipates(plant_factory):
    p = plant_factory(2)
    p.init({"qd0[1]": 1.0, "qd0[2]": -1.0})  # reference friction
    _, out = run(p, 1.0, 1e-3, OUT)
    E = out[:, 6]
    assert np.all(np.diff(E) <= 1e-12), "energy must not grow with friction and no torque"
    assert E[-1] < 0.9 * E[0]


def _profile(t: float) -> tuple[float, float]:
    return 0.03 * np.sin(2 * np.pi * 2.0 * t) + 0.01, -0.02 * np.cos(2 * np.pi * 3.0 * t)


Q0 = np.array([1.8472594687358428, 1.2943331848539505])  # C = (0, 0.12) m, kappa = 0.69
QD0 = np.array([0.2, 0.5])
H_REF = 2e-3  # communication step of the reference comparison (torque zero-order hold)


@functools.lru_cache(maxsize=None)
def _reference(tilt: float) -> np.ndarray:
    """The independent reduced model's q, qd at the communication points (cached)."""
    par = fivebar_params.load().with_changes(tilt=tilt)
    return reduced_model.simulate(par, Q0, QD0, +1, 0.5, H_REF, _profile)[1]


@pytest.mark.parametrize("tilt", [0.0, 0.005])
def test_matches_independent_reduced_model(plant_factory, tilt):
    """Away from singularities, the full-coordinate DAE (FMU) and an independently written
    Lagrangian ODE in q only (scipy, rtol 1e-12) agree to 1e-6 rad over 0.5 s under a
    non-trivial zero-order-hold torque profile with friction (and gravity when tilted)."""
    p = plant_factory(2)
    p.init({"q0[1]": Q0[0], "q0[2]": Q0[1], "qd0[1]": QD0[0], "qd0[2]": QD0[1],
            "gravity.tilt": tilt})
    ts, out = run(p, 0.5, H_REF, ["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa"], tau=_profile)
    assert np.abs(out[:, 4]).min() > 0.2, "this check must stay away from Type 2 singularities"
    ref = _reference(tilt)
    assert np.ptp(ref[:, 0]) > 0.05, "the motion must be non-trivial"
    err_q = np.max(np.abs(out[:, :2] - ref[:, :2]))
    err_qd = np.max(np.abs(out[:, 2:4] - ref[:, 2:]))
    assert err_q < 1e-6, f"joint angle error {err_q:.3e} rad"
    assert err_qd < 1e-5, f"joint velocity error {err_qd:.3e} rad/s"


def test_reduced_model_detects_a_wrong_parameter(plant_factory):
    """The comparison above can fail: a 5 % payload change, or gravity, is seen."""
    par = fivebar_params.load()
    for change in ({"payload.mp": par.mp * 1.05}, {"gravity.tilt": 0.005}):
        p = plant_factory(2)
        p.init({"qd0[1]": QD0[0], "qd0[2]": QD0[1], **change})
        _, out = run(p, 0.5, H_REF, ["qTrue[1]", "qTrue[2]"], tau=_profile)
        assert np.max(np.abs(out - _reference(0.0)[:, :2])) > 1e-4, change


def _force(t: float) -> tuple[float, float]:
    """External force on C (N, base frame): changes at every communication point."""
    return 0.03 * np.cos(2 * np.pi * 1.5 * t), -0.02 + 0.01 * np.sin(2 * np.pi * 2.5 * t)


@functools.lru_cache(maxsize=None)
def _reference_with_force() -> np.ndarray:
    par = fivebar_params.load()
    return reduced_model.simulate(par, Q0, QD0, +1, 0.5, H_REF, _profile, fext=_force)[1]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("method", [1, 2, 3], ids=["ida", "dopri5", "rk4"])
def test_external_force_matches_independent_reduced_model(plant_factory, version, method):
    """fext.x, fext.y (force at C in the base frame) through the FMU interface against the
    independent reduced model's J_C(q)^T fext (complex-step Jacobian of C from its DGM), under
    torques and a force that change at every step; the force must move the robot measurably."""
    p = plant_factory(version)
    p.init({"q0[1]": Q0[0], "q0[2]": Q0[1], "qd0[1]": QD0[0], "qd0[2]": QD0[1], "solver.method": method})
    assert p.get("fext.x") == 0.0 and p.get("fext.y") == 0.0, "start 0"
    n = int(round(0.5 / H_REF))
    out = [p.get_many(["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa"])]
    for k in range(n):
        t = k * H_REF
        tau, f = _profile(t), _force(t)
        p.set({"tau[1]": tau[0], "tau[2]": tau[1], "fext.x": f[0], "fext.y": f[1]})
        p.step(t, H_REF)
        out.append(p.get_many(["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa"]))
    out = np.array(out)
    assert np.abs(out[:, 4]).min() > 0.2, "this check must stay away from Type 2 singularities"
    ref = _reference_with_force()
    assert np.max(np.abs(ref[:, :2] - _reference(0.0)[:, :2])) > 1e-3, "the force must matter"
    err_q = np.max(np.abs(out[:, :2] - ref[:, :2]))
    err_qd = np.max(np.abs(out[:, 2:4] - ref[:, 2:]))
    bound = 1e-5 if method == 1 else 1e-6  # IDA restarts at every load change (README "Solver")
    assert err_q < bound, f"joint angle error {err_q:.3e} rad"
    assert err_qd < 10 * bound, f"joint velocity error {err_qd:.3e} rad/s"


@pytest.mark.parametrize("version", [2, 3])
def test_torque_driven_crossing(plant_factory, version):
    """Constant torques from rest push the robot through kappa = 0: the solver does not
    fail, kappa changes sign, the loop stays closed (< 1e-9 m) with default tolerances."""
    p = plant_factory(version)
    p.init()
    ts, out = run(p, 1.0, 1e-3, OUT + ["tauApplied[1]"], tau=lambda t: (0.02, -0.02))
    kappa, res = out[:, 4], out[:, 5]
    assert kappa[0] > 0.5 and kappa.min() < -0.5
    sign_changes = np.count_nonzero(np.diff(np.sign(kappa)) != 0)
    assert sign_changes >= 1
    assert res.max() < 1e-9, f"constraint residual {res.max():.3e} m"
    # the integrator itself keeps the loop closed (the projection only polishes its interpolant)
    assert out[:, 11].max() < 1e-9, f"solver's residual before projection {out[:, 11].max():.3e} m"
    assert p.get("assemblyMode") == int(np.sign(kappa[-1]))
    assert np.all(out[1:, -1] == 0.02)


def test_saturation_limits_applied_torque(plant_factory):
    p = plant_factory(2)
    p.init({"drive.tauMax": 0.5})
    p.set({"tau[1]": 2.0, "tau[2]": -0.1})
    p.step(0.0, 1e-3)
    assert p.get("tauApplied[1]") == 0.5 and p.get("saturated[1]")
    assert p.get("tauApplied[2]") == -0.1 and not p.get("saturated[2]")
    assert p.get("tau[1]") == 2.0, "the command is kept as given (no silent clamp of the input)"
    # a saturated drive accelerates the robot exactly like a command at the limit
    q = [p.get("qTrue[1]")]
    p2 = plant_factory(2)
    p2.init({"drive.tauMax": 0.5})
    p2.set({"tau[1]": 0.5, "tau[2]": -0.1})
    p2.step(0.0, 1e-3)
    assert p2.get("qTrue[1]") == q[0]


def test_encoder_quantization(plant_factory):
    p = plant_factory(2)
    p.init({"encoder.countsPerRev": 4096, "qd0[1]": 1.0, "qd0[2]": -1.0})
    step = 2 * np.pi / 4096
    for k in range(20):
        p.step(k * 1e-3, 1e-3)
        q, qt = p.get("q[1]"), p.get("qTrue[1]")
        assert abs(q / step - round(q / step)) < 1e-9, "q must be a whole number of counts"
        assert abs(q - qt) <= step / 2 + 1e-15
    ideal = plant_factory(2)
    ideal.init({"qd0[1]": 1.0, "qd0[2]": -1.0})
    ideal.step(0.0, 1e-3)
    assert ideal.get("q[1]") == ideal.get("qTrue[1]")
