"""An independent five-bar model in minimal coordinates q = (q1, q2), for checking the FMU.

Written from the bodies, not from the FMU's full-coordinate equations: positions of the
elbows, the distal COMs and C come from the direct geometric model; velocities from
complex-step derivatives of those positions (exact to rounding); the Lagrangian
L = T(q, qd) - V(q) gives Mr(q) qdd + Mr_dot qd - 1/2 d/dq(qd^T Mr qd) + dV/dq = Q, with
dMr/dq by central differences. The payload is one point mass at C (not split per leg).
Valid only away from Type 2 singularities (the DGM chart breaks down there).
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from fivebar_params import Params


def points(par: Params, q: np.ndarray, mode: int) -> dict[str, np.ndarray]:
    """Body points for actuated angles q (complex q allowed, for the complex step)."""
    A1 = np.array([-par.d / 2, 0.0])
    A2 = np.array([par.d / 2, 0.0])
    B1 = A1 + par.l1 * np.array([np.cos(q[0]), np.sin(q[0])])
    B2 = A2 + par.l1 * np.array([np.cos(q[1]), np.sin(q[1])])
    e = B2 - B1
    s = np.sqrt(e[0] ** 2 + e[1] ** 2)
    hh = np.sqrt(par.l2 ** 2 - s ** 2 / 4)
    C = (B1 + B2) / 2 + mode * hh * np.array([-e[1], e[0]]) / s
    G1 = B1 + par.s2 / par.l2 * (C - B1)
    G2 = B2 + par.s2 / par.l2 * (C - B2)
    P1 = A1 + par.s1 * np.array([np.cos(q[0]), np.sin(q[0])])
    P2 = A2 + par.s1 * np.array([np.cos(q[1]), np.sin(q[1])])
    return {"B1": B1, "B2": B2, "C": C, "G1": G1, "G2": G2, "P1": P1, "P2": P2}


def jacobians(par: Params, q: np.ndarray, mode: int) -> dict[str, np.ndarray]:
    """d(point)/dq (2x2 each) by complex step, plus distal-link angular rates per qd."""
    hstep = 1e-30
    cols: dict[str, list[np.ndarray]] = {}
    for j in range(2):
        qc = q.astype(complex)
        qc[j] += 1j * hstep
        for k, v in points(par, qc, mode).items():
            cols.setdefault(k, []).append(v.imag / hstep)
    J = {k: np.column_stack(v) for k, v in cols.items()}
    p = points(par, q.astype(float), mode)
    for i, B in ((1, "B1"), (2, "B2")):
        u = p["C"] - p[B]                      # distal link vector, |u| = l2
        du = J["C"] - J[B]
        J[f"w{i}"] = (u[0] * du[1] - u[1] * du[0]) / par.l2 ** 2  # phid_i = w_i . qd
    return J


def mass_matrix(par: Params, q: np.ndarray, mode: int) -> np.ndarray:
    J = jacobians(par, q, mode)
    M = par.I1 * np.eye(2)
    for i in (1, 2):
        M += par.m2 * J[f"G{i}"].T @ J[f"G{i}"] + par.I2 * np.outer(J[f"w{i}"], J[f"w{i}"])
    M += par.mp * J["C"].T @ J["C"]
    return M


def potential_gradient(par: Params, q: np.ndarray, mode: int) -> np.ndarray:
    """dV/dq, V = g sin(tilt) * sum(m y) (gravity along -y in the tilted plane)."""
    J = jacobians(par, q, mode)
    gy = par.g * np.sin(par.tilt)
    return gy * (par.m1 * (J["P1"][1] + J["P2"][1]) + par.m2 * (J["G1"][1] + J["G2"][1])
                 + par.mp * J["C"][1])


def acceleration(par: Params, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, mode: int,
                 fext: np.ndarray | None = None) -> np.ndarray:
    """qdd; fext (N, base frame) acts at C: generalized force J_C(q)^T fext."""
    M = mass_matrix(par, q, mode)
    eps = 1e-6
    dM = []
    for j in range(2):
        e = np.zeros(2)
        e[j] = eps
        dM.append((mass_matrix(par, q + e, mode) - mass_matrix(par, q - e, mode)) / (2 * eps))
    Mdot = dM[0] * qd[0] + dM[1] * qd[1]
    dT = 0.5 * np.array([qd @ dM[j] @ qd for j in range(2)])
    Q = tau - par.fv * qd - par.fc * np.tanh(qd / par.v_smooth)
    if fext is not None:
        Q = Q + jacobians(par, q, mode)["C"].T @ fext
    return np.linalg.solve(M, Q - Mdot @ qd + dT - potential_gradient(par, q, mode))


def simulate(par: Params, q0: np.ndarray, qd0: np.ndarray, mode: int, stop: float, h: float,
             tau, tau_max: float | None = None, fext=None) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """Zero-order-hold torques tau(t_k) (and external force fext(t_k) at C, N, if given) on each
    [t_k, t_k + h] (as a co-simulation master); returns times and states (q1, q2, qd1, qd2) at
    the communication points."""
    n = int(round(stop / h))
    ts = np.arange(n + 1) * h
    x = np.concatenate([q0, qd0]).astype(float)
    xs = [x]
    for k in range(n):
        u = np.asarray(tau(ts[k]), float)
        if tau_max is not None:
            u = np.clip(u, -tau_max, tau_max)
        f = None if fext is None else np.asarray(fext(ts[k]), float)
        sol = solve_ivp(lambda t, z: np.concatenate([z[2:], acceleration(par, z[:2], z[2:], u, mode, f)]),
                        (ts[k], ts[k + 1]), x, method="DOP853", rtol=1e-12, atol=1e-13)
        x = sol.y[:, -1]
        xs.append(x)
    return ts, np.array(xs)
