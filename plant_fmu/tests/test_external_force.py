"""Inputs fext.x, fext.y (force at C, base frame) against the independent reduced model,
through the FMU interface only (both integrators, FMI 2 and 3)."""
from __future__ import annotations

import functools

import numpy as np
import pytest

import fivebar_params
from plant_fmu.tests import reduced_model
from plant_fmu.tests.conftest import run

Q0 = np.array([1.8472594687358428, 1.2943331848539505])  # C = (0, 0.12) m, kappa = 0.69
QD0 = np.array([0.2, 0.5])
H = 2e-3
STOP = 0.3


def _tau(t: float) -> tuple[float, float]:
    return 0.01 * np.sin(2 * np.pi * 2.0 * t), -0.01


def _force(t: float) -> tuple[float, float]:
    """A pulse train in x and a ramp in y (N): changes at communication points."""
    return (0.4 if 0.05 <= t < 0.15 else -0.2), 0.5 * t


@functools.lru_cache(maxsize=None)
def _reference(with_force: bool) -> np.ndarray:
    par = fivebar_params.load()
    return reduced_model.simulate(par, Q0, QD0, +1, STOP, H, _tau,
                                  fext=_force if with_force else None)[1]


def _run_fmu(plant_factory, version: int, method: int) -> np.ndarray:  # noqa: ANN001
    p = plant_factory(version)
    p.init({"q0[1]": Q0[0], "q0[2]": Q0[1], "qd0[1]": QD0[0], "qd0[2]": QD0[1],
            "solver.method": method, "fext.x": _force(0.0)[0], "fext.y": _force(0.0)[1]})
    n = int(round(STOP / H))
    out = [p.get_many(["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa"])]
    for k in range(n):
        t = k * H
        fx, fy = _force(t)
        tx, ty = _tau(t)
        p.set({"tau[1]": tx, "tau[2]": ty, "fext.x": fx, "fext.y": fy})
        p.step(t, H)
        out.append(p.get_many(["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa"]))
    return np.array(out)


@pytest.mark.parametrize("version,method", [(2, 2), (3, 2), (2, 1)], ids=["fmi2-dopri", "fmi3-dopri", "fmi2-ida"])
def test_external_force_matches_reduced_model(plant_factory, version, method):
    """A force at C moves the FMU exactly as J_C^T f moves the Lagrangian model in q
    (1e-6 rad, 1e-5 rad/s over 0.3 s), away from Type 2 singularities."""
    out = _run_fmu(plant_factory, version, method)
    assert np.abs(out[:, 4]).min() > 0.2, "the check must stay away from Type 2 singularities"
    ref = _reference(True)
    err_q = np.max(np.abs(out[:, :2] - ref[:, :2]))
    err_qd = np.max(np.abs(out[:, 2:4] - ref[:, 2:]))
    assert err_q < 1e-6, f"joint angle error {err_q:.3e} rad"
    assert err_qd < 1e-5, f"joint velocity error {err_qd:.3e} rad/s"
    # the force matters: without it the motion is visibly different
    assert np.max(np.abs(ref[:, :2] - _reference(False)[:, :2])) > 1e-3


def test_external_force_defaults_to_zero_and_rejects_nonfinite(plant_factory):
    p = plant_factory(2)
    p.init()
    assert p.get("fext.x") == 0.0 and p.get("fext.y") == 0.0
    p.fmu.fmi_call_logger = None
    with pytest.raises(Exception):
        p.set({"fext.x": float("nan")})
    assert "fext.x = nan" in p.messages() and "rejected" in p.messages()
    assert p.get("fext.x") == 0.0, "the previous value is kept"


def test_force_along_uncontrollable_motion_moves_locked_joints_robot(plant_factory):
    """At rest with zero torque, a push at C moves the robot (the force reaches the joints)."""
    p = plant_factory(2)
    p.init({"friction.fc": 0.0, "fext.x": 1.0})
    _, out = run(p, 0.05, 1e-3, ["qTrue[1]", "qTrue[2]", "ee.x"])
    assert out[-1, 2] - out[0, 2] > 1e-4, "C must move along +x under +x force"
