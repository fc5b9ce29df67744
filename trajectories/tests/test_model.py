"""The CasADi symbolic model against finite differences, against its own Lagrangian
formulation, and against the C model (controller.binding over the shared mechanics)."""
from __future__ import annotations

import numpy as np
import pytest

import fivebar_params
from trajectories import model

from .conftest import REPO, require


def random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses spread over both assembly modes of the working region, random rates."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(-0.04, 0.04, n), rng.uniform(0.02, 0.14, n)])
    return X, rng.normal(0, 0.5, (n, 2)), rng.normal(0, 5.0, (n, 2))


@pytest.fixture(scope="module", params=[0.0, 0.8], ids=["horizontal", "tilted"])
def par(request) -> fivebar_params.Params:
    return fivebar_params.load().with_changes(tilt=request.param)


def test_analytic_matches_lagrangian_formulation(par):
    fast, ref = model.build(par), model.build(par, "lagrange")
    X, Xd, Xdd = random_states(40, 1)
    a, b = model.evaluate(fast, X, Xd, Xdd), model.evaluate(ref, X, Xd, Xdd)
    assert np.ptp(a["kappa"]) > 1.0          # the sample spans both assembly modes
    for k in model.SAMPLE_OUTPUTS:
        if k in ("num", "den"):               # scaled differently; their ratio is tau_deg
            continue
        scale = max(1.0, float(np.max(np.abs(b[k]))))
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-10 * scale, err_msg=k)


def motion(t: np.ndarray, X0: np.ndarray, v: np.ndarray, a: np.ndarray, j: np.ndarray):
    """A cubic motion of C and its exact derivatives."""
    t = t[:, None]
    return (X0 + v * t + a * t**2 / 2 + j * t**3 / 6, v + a * t + j * t**2 / 2, a + j * t)


def test_kinematics_agree_with_finite_differences(par):
    mf = model.build(par)
    X, Xd, Xdd = random_states(10, 2)
    h = 1e-5
    for X0, v, a in zip(X, Xd, Xdd):
        t = np.array([-2 * h, -h, 0.0, h, 2 * h])
        e = model.evaluate(mf, *motion(t, X0, v, a, np.array([3.0, -2.0])))
        for pos, vel, acc in (("q", "qd", "qdd"), ("phi", "phid", "phidd")):
            fd1 = (e[pos][3] - e[pos][1]) / (2 * h)
            fd2 = (e[vel][3] - e[vel][1]) / (2 * h)
            np.testing.assert_allclose(e[vel][2], fd1, rtol=1e-6, atol=1e-8, err_msg=vel)
            np.testing.assert_allclose(e[acc][2], fd2, rtol=1e-5, atol=1e-6, err_msg=acc)
        np.testing.assert_allclose(e["kappa_dot"][2], (e["kappa"][3] - e["kappa"][1]) / (2 * h),
                                   rtol=1e-6, atol=1e-9)


def energy(par: fivebar_params.Params, e: dict) -> np.ndarray:
    """Kinetic + potential energy written directly from the bodies (independent of the model)."""
    T = 0.5 * par.I1 * np.sum(e["qd"] ** 2, 1) + 0.5 * par.mp * np.sum(e["Xd"] ** 2, 1)
    V = par.mp * e["X"][:, 1]
    for i, Ax in enumerate((-par.d / 2, par.d / 2)):
        q, qd, phi, phid = e["q"][:, i], e["qd"][:, i], e["phi"][:, i], e["phid"][:, i]
        vx = -par.l1 * np.sin(q) * qd - par.s2 * np.sin(phi) * phid
        vy = par.l1 * np.cos(q) * qd + par.s2 * np.cos(phi) * phid
        T += 0.5 * par.m2 * (vx**2 + vy**2) + 0.5 * par.I2 * phid**2
        V += par.m1 * par.s1 * np.sin(q) + par.m2 * (par.l1 * np.sin(q) + par.s2 * np.sin(phi))
    return T + par.g * np.sin(par.tilt) * V


def test_torque_power_balances_energy_rate(par):
    """tau . qd = dE/dt + friction power, along random motions (central differences)."""
    mf = model.build(par)
    X, Xd, Xdd = random_states(10, 3)
    h = 1e-5
    for X0, v, a in zip(X, Xd, Xdd):
        t = np.array([-h, 0.0, h])
        Xs = motion(t, X0, v, a, np.array([-4.0, 1.0]))
        e = model.evaluate(mf, *Xs)
        e["X"], e["Xd"] = Xs[0], Xs[1]
        E = energy(par, e)
        qd = e["qd"][1]
        friction = par.fv * qd + par.fc * np.tanh(qd / par.v_smooth)
        power = float(e["tau"][1] @ qd - friction @ qd)
        np.testing.assert_allclose(power, (E[2] - E[0]) / (2 * h), rtol=1e-6, atol=1e-9)


@pytest.fixture(scope="module")
def binding():
    require(REPO / "build" / "lib" / "libfivebar_controller.so", "make build")
    from controller import binding
    return binding


def test_matches_c_model(par, binding):
    """IGM, full-coordinate states and the full inverse dynamics of the C library."""
    mf = model.build(par)
    X, Xd, Xdd = random_states(30, 4)
    e = model.evaluate(mf, X, Xd, Xdd)
    for k in range(len(X)):
        q, phi = binding.igm(X[k], par)
        np.testing.assert_allclose(q, e["q"][k], atol=1e-12)
        np.testing.assert_allclose(phi, e["phi"][k], atol=1e-12)
        p, pd, pdd = binding.state_from_cartesian(X[k], Xd[k], Xdd[k], par)
        np.testing.assert_allclose(pd, np.r_[e["qd"][k], e["phid"][k]], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(pdd, np.r_[e["qdd"][k], e["phidd"][k]], rtol=1e-9, atol=1e-9)
        tau_c = binding.tau_full(np.r_[e["q"][k], e["phi"][k]], np.r_[e["qd"][k], e["phid"][k]],
                                 np.r_[e["qdd"][k], e["phidd"][k]], par)
        np.testing.assert_allclose(e["tau"][k], tau_c, rtol=1e-9, atol=1e-12)
        # and the plant's forward dynamics under our torque gives back our accelerations
        pdd_c, _ = binding.forward_dynamics(p, pd, e["tau"][k], par)
        np.testing.assert_allclose(pdd_c, pdd, rtol=1e-7, atol=1e-7)
