"""CasADi symbolic model of the five-bar, written in C-space (x, y).

Independent of the C mechanics on purpose (the tests compare the two): the
pose of every body is a function of C = X = (x, y) through the IGM with fixed
working modes, which is smooth through Type 2 singularities. Dynamics split
the paper's way (METHOD.md eq. 5):

    tau = w_b + J^T w_p,      J = dX/dq = (dq/dX)^-1

* ``w_b``: the actuated side: proximal links + rotors (I1 about Ai), their
  gravity, and the joint friction.
* ``w_p``: the wrench reduced to C of everything else (distal links and
  payload), ``d/dt dL_p/dXd - dL_p/dX`` with ``L_p = T_p(X, Xd) - V_p(X)``.

Two formulations of the same quantities: ``lagrange`` (automatic
differentiation of the IGM and of L_p: the reference) and ``analytic``
(closed-form loop kinematics and virtual power, 5x cheaper: what the planner
differentiates). ``dq/dX`` loses rank exactly at kappa = 0, so ``J^T w_p`` is
kept as a smooth numerator over a smooth denominator (``adj(dq/dX)^T w_p /
det(dq/dX)``, or by Cramer ``l1 s_i (.. x ..) / kappa``); the numerator
vanishes at kappa = 0 iff the Briot criterion t_s^T w_p = 0 holds (t_s spans
the null space of dq/dX there).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from fivebar_params import Params

# Output order of ModelFunctions.sample (one column per sample when mapped).
SAMPLE_OUTPUTS = (
    "q", "qd", "qdd", "phi", "phid", "phidd", "kappa", "kappa_dot",
    "type1", "elbow_gap", "acos_arg", "w_b", "w_p", "t_s", "num", "den",
    "tau", "tau_deg", "criterion",
)

CROSSING_OUTPUTS = ("tau", "tau_deg", "kappa", "kappa_dot", "criterion", "speed")


@dataclass(frozen=True)
class ModelFunctions:
    """Compiled CasADi functions of one parameter set.

    ``sample(X, Xd, Xdd) -> SAMPLE_OUTPUTS`` evaluates everything at one
    instant (tau by plain division: not at kappa = 0).
    ``crossing(X, Xd, Xdd, Xddd) -> CROSSING_OUTPUTS`` evaluates at a
    kappa = 0 instant, the torque by continuity (l'Hopital on num/den along the
    motion; exact when the criterion holds there). A separate function so that
    no 0/0 of ``sample`` enters the derivatives the solver uses.
    """

    params: Params
    sample: ca.Function
    crossing: ca.Function
    igm: ca.Function
    geometry: ca.Function


def _igm_expr(p: Params, X: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """q, phi, elbows B (2x2, one column per leg) and the acos arguments."""
    A = [(-p.d / 2, 0.0), (p.d / 2, 0.0)]
    q, phi, B, c = [], [], [], []
    for i in range(2):
        dx, dy = X[0] - A[i][0], X[1] - A[i][1]
        rho = ca.sqrt(dx**2 + dy**2)
        ci = (p.l1**2 + rho**2 - p.l2**2) / (2 * p.l1 * rho)
        qi = ca.atan2(dy, dx) + p.working_mode[i] * ca.acos(ci)
        Bi = ca.vertcat(A[i][0] + p.l1 * ca.cos(qi), A[i][1] + p.l1 * ca.sin(qi))
        phi.append(ca.atan2(X[1] - Bi[1], X[0] - Bi[0]))
        q.append(qi)
        B.append(Bi)
        c.append(ci)
    return ca.vertcat(*q), ca.vertcat(*phi), ca.horzcat(*B), ca.vertcat(*c)


def _dt(expr: ca.SX, X: ca.SX, Xd: ca.SX, Xdd: ca.SX | None = None, Xddd: ca.SX | None = None,
        Xd_sym: ca.SX | None = None, Xdd_sym: ca.SX | None = None) -> ca.SX:
    """Time derivative of expr(X[, Xd[, Xdd]]) along the motion."""
    out = ca.jtimes(expr, X, Xd)
    if Xd_sym is not None:
        out += ca.jtimes(expr, Xd_sym, Xdd)
    if Xdd_sym is not None:
        out += ca.jtimes(expr, Xdd_sym, Xddd)
    return out


def _cross(a: ca.SX, b: ca.SX) -> ca.SX:
    return a[0] * b[1] - a[1] * b[0]


def _perp(a: ca.SX) -> ca.SX:
    return ca.vertcat(-a[1], a[0])


def _lagrange(p: Params, X: ca.SX, Xd: ca.SX, Xdd: ca.SX) -> dict[str, ca.SX]:
    """Reference formulation: everything by automatic differentiation of the IGM
    and of the Lagrangian in X (slow to evaluate, simple to trust)."""
    q, phi, B, c = _igm_expr(p, X)
    Jq = ca.jacobian(q, X)           # dq/dX
    qd = Jq @ Xd
    qdd = _dt(qd, X, Xd) + Jq @ Xdd
    Jphi = ca.jacobian(phi, X)
    phid = Jphi @ Xd
    phidd = _dt(phid, X, Xd) + Jphi @ Xdd
    gy = p.g * np.sin(p.tilt)
    T_p = 0.5 * p.mp * ca.dot(Xd, Xd)
    V_p = gy * p.mp * X[1]
    for i in range(2):
        u = ca.vertcat(ca.cos(phi[i]), ca.sin(phi[i]))
        G = X - (p.l2 - p.s2) * u                     # distal COM
        vG = ca.jtimes(G, X, Xd)
        T_p += 0.5 * p.m2 * ca.dot(vG, vG) + 0.5 * p.I2 * phid[i] ** 2
        V_p += gy * p.m2 * G[1]
    dL_dXd = ca.gradient(T_p, Xd)
    w_p = _dt(dL_dXd, X, Xd, Xdd, Xd_sym=Xd) - ca.gradient(T_p - V_p, X)
    # J^T w_p = adj(Jq)^T w_p / det(Jq)
    adj = ca.vertcat(ca.horzcat(Jq[1, 1], -Jq[0, 1]), ca.horzcat(-Jq[1, 0], Jq[0, 0]))
    U = ca.horzcat(*(ca.vertcat(ca.cos(phi[i]), ca.sin(phi[i])) for i in range(2)))
    return dict(q=q, qd=qd, qdd=qdd, phi=phi, phid=phid, phidd=phidd, B=B, acos_arg=c,
                w_p=w_p, num=adj.T @ w_p, den=Jq[0, 0] * Jq[1, 1] - Jq[0, 1] * Jq[1, 0],
                U=U, kappa=ca.sin(phi[1] - phi[0]), type1=ca.sin(phi - q))


def _analytic(p: Params, X: ca.SX, Xd: ca.SX, Xdd: ca.SX) -> dict[str, ca.SX]:
    """Fast formulation: closed-form loop kinematics and virtual power (no trig
    in the derivatives; what the planner's solver differentiates)."""
    l1, l2, gy = p.l1, p.l2, p.g * np.sin(p.tilt)
    out: dict[str, list] = {k: [] for k in ("q", "qd", "qdd", "phi", "phid", "phidd", "B", "c")}
    w_p = p.mp * (Xdd + ca.vertcat(0, gy))
    U, S = [], []
    for i, Ax in enumerate((-p.d / 2, p.d / 2)):
        r = X - ca.vertcat(Ax, 0.0)
        rho = ca.norm_2(r)
        c = (l1**2 + rho**2 - l2**2) / (2 * l1 * rho)
        rh = r / rho
        uq = c * rh + p.working_mode[i] * ca.sqrt(1 - c**2) * _perp(rh)   # unit vector A->B
        Bi = ca.vertcat(Ax, 0.0) + l1 * uq
        u = (X - Bi) / l2                                                # unit vector B->C
        e, eq = _perp(u), _perp(uq)
        s, cq = _cross(uq, u), ca.dot(uq, u)                             # sin, cos(phi - q)
        qd = ca.dot(u, Xd) / (l1 * s)                                    # from (C-B).Cd = l1 l2 s qd
        phid = (ca.dot(e, Xd) - l1 * qd * ca.dot(eq, e)) / l2
        # u.Cdd = l1 (s qdd - qd^2 cq) - l2 phid^2
        qdd = (ca.dot(u, Xdd) + l1 * qd**2 * cq + l2 * phid**2) / (l1 * s)
        Bdd = l1 * (qdd * eq - qd**2 * uq)
        phidd = ca.dot(Xdd - Bdd, e) / l2
        # distal link: virtual power with dphi/dX = (e - (cq/s) u)/l2, dG/dX = I - (l2-s2) e dphi/dX
        dphi = (e - (cq / s) * u) / l2
        aG = Xdd - (l2 - p.s2) * (phidd * e - phid**2 * u) + ca.vertcat(0, gy)
        dG = ca.DM.eye(2) - (l2 - p.s2) * e @ dphi.T
        w_p += p.m2 * dG.T @ aG + p.I2 * phidd * dphi
        for k, v in (("q", ca.atan2(uq[1], uq[0])), ("qd", qd), ("qdd", qdd), ("B", Bi), ("c", c),
                     ("phi", ca.atan2(u[1], u[0])), ("phid", phid), ("phidd", phidd)):
            out[k].append(v)
        U.append(u)
        S.append(s)
    # tau_deg = Jq^-T w_p with Jq^T = [u1/(l1 s1), u2/(l1 s2)]: Cramer, det[u1, u2] = kappa
    num = ca.vertcat(l1 * S[0] * _cross(w_p, U[1]), l1 * S[1] * _cross(U[0], w_p))
    res = {k: ca.vertcat(*v) for k, v in out.items() if k not in ("B", "c")}
    return dict(res, B=ca.horzcat(*out["B"]), acos_arg=ca.vertcat(*out["c"]), w_p=w_p,
                num=num, den=_cross(U[0], U[1]), U=ca.horzcat(*U), kappa=_cross(U[0], U[1]),
                type1=ca.vertcat(*S))


@lru_cache(maxsize=8)
def build(p: Params, formulation: str = "analytic") -> ModelFunctions:
    """Build (once per parameter set) the symbolic model; formulation
    "analytic" (fast, used by the planner) or "lagrange" (reference)."""
    X, Xd, Xdd, Xddd = (ca.SX.sym(n, 2) for n in ("X", "Xd", "Xdd", "Xddd"))
    f = {"analytic": _analytic, "lagrange": _lagrange}[formulation](p, X, Xd, Xdd)
    q, qd, qdd, phi, phid, phidd, B, c = (f[k] for k in ("q", "qd", "qdd", "phi", "phid", "phidd",
                                                            "B", "acos_arg"))
    w_p, num, den, U, kappa = f["w_p"], f["num"], f["den"], f["U"], f["kappa"]
    kappa_dot = ca.jtimes(kappa, X, Xd)
    gy = p.g * np.sin(p.tilt)  # in-plane gravity along -y
    # Actuated side: proximal links + rotors about Ai, friction at the joints.
    friction = p.fv * qd + p.fc * ca.tanh(qd / p.v_smooth)
    w_b = p.I1 * qdd + gy * p.m1 * p.s1 * ca.cos(q) + friction
    tau_deg = num / den
    tau = w_b + tau_deg

    # Uncontrollable direction, smooth over the band: the right singular vector
    # of A = l2 [u1; u2] for its smallest singular value, ez x (u1 - u2)/|u1 - u2|.
    du = U[:, 0] - U[:, 1]
    t_s = ca.vertcat(-du[1], du[0]) / ca.norm_2(du)
    # normalised by |w_p| (regularised by 1e-12 N: at rest w_p = 0 and 0/0 would
    # poison the solver's derivatives through the shared function)
    criterion = ca.dot(t_s, w_p) / ca.sqrt(ca.dot(w_p, w_p) + 1e-24)

    # Type 1 measure sin(phi_i - q_i), and the gap |B1 - B2| (degenerate at 0).
    type1 = f["type1"]
    elbow_gap = ca.norm_2(B[:, 0] - B[:, 1])

    outs = dict(q=q, qd=qd, qdd=qdd, phi=phi, phid=phid, phidd=phidd, kappa=kappa,
                kappa_dot=kappa_dot, type1=type1, elbow_gap=elbow_gap, acos_arg=c,
                w_b=w_b, w_p=w_p, t_s=t_s, num=num, den=den, tau=tau, tau_deg=tau_deg,
                criterion=criterion)
    sample = ca.Function("sample", [X, Xd, Xdd], [outs[k] for k in SAMPLE_OUTPUTS],
                         ["X", "Xd", "Xdd"], list(SAMPLE_OUTPUTS))

    # At kappa = 0: tau_deg = (d num/dt) / (d den/dt) (valid when num = 0 there).
    num_dot = _dt(num, X, Xd, Xdd, Xddd, Xd_sym=Xd, Xdd_sym=Xdd)
    den_dot = _dt(den, X, Xd)
    tau_deg_c = num_dot / den_dot
    crossing = ca.Function("crossing", [X, Xd, Xdd, Xddd],
                           [w_b + tau_deg_c, tau_deg_c, kappa, kappa_dot, criterion,
                            ca.norm_2(Xd)],
                           ["X", "Xd", "Xdd", "Xddd"], list(CROSSING_OUTPUTS))

    igm = ca.Function("igm", [X], [q, phi])
    geometry = ca.Function("geometry", [X], [kappa, type1, elbow_gap, c],
                           ["X"], ["kappa", "type1", "elbow_gap", "acos_arg"])
    return ModelFunctions(p, sample, crossing, igm, geometry)


def evaluate(mf: ModelFunctions, X: np.ndarray, Xd: np.ndarray, Xdd: np.ndarray) -> dict[str, np.ndarray]:
    """All SAMPLE_OUTPUTS at n samples (arrays of shape (n, 2) in, (n, k) out)."""
    X, Xd, Xdd = (np.atleast_2d(np.asarray(a, float)) for a in (X, Xd, Xdd))
    n = X.shape[0]
    res = mf.sample.map(n)(X.T, Xd.T, Xdd.T)
    return {k: np.asarray(v).T for k, v in zip(SAMPLE_OUTPUTS, res)}
