"""Rest-to-rest crossings of Type 2 singularities, planned in C-space.

Variants (same endpoints, duration, crossing instants):

* ``naive``: straight line start -> end, a degree-6 polynomial time law that
  reaches the line's kappa = 0 point at the chosen crossing instant. No
  optimisation, criterion ignored.
* ``criterion``: B-spline of C, minimum torque effort (or time) under the
  limits, kappa(t_c) = 0 pinned, Briot criterion t_s^T w_p = 0 at t_c.
* ``robust``: as ``criterion``, and on every grid sample inside the band
  |kappa| < kappa_band: |J^T w_p| <= tau_deg_max, |t_s^T w_p| (N) <=
  band_criterion_tol, plus the band's integral of |J^T w_p|^2 in the objective.
  The band's sample set depends on the solution: re-solved until it is stable.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np
from scipy.interpolate import BSpline
from scipy.optimize import brentq

import fivebar_params
from fivebar_params import Params

from . import config as config_mod
from . import model, spline
from .config import PlannerConfig
from .trajectory import CRITERION_MET, Trajectory

VARIANTS = ("naive", "criterion", "robust")
Progress = Callable[[str], None]
# mu_init 1e-3: the default 0.1 wastes ~100 iterations re-centring a good start;
# adaptive mu: the band solves of robust converged in every setting tried with it,
# with the monotone default some stalled (e.g. tol = 1e-8: 500 iterations).
_IPOPT_OPTIONS: dict = {"mu_init": 1e-3, "mu_strategy": "adaptive"}
# Band solves of robust: warm start from the previous solve's primal-dual point. Pushes
# and mu_init 1e-5 keep IPOPT near it (cold, the band solve took 80-180 iterations, and
# varied with round-off: the first steps threw the near-optimal start far away).
_WARM_OPTIONS: dict = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-5,
                       "warm_start_mult_bound_push": 1e-5, "mu_init": 1e-5}


class PlanningError(ValueError):
    """An infeasible request: the message names the constraint that fails."""


class SolverFailure(RuntimeError):
    """IPOPT did not converge; nothing is written out."""

    def __init__(self, status: str, worst: list[tuple[str, float]], iterations: int):
        self.status, self.worst, self.iterations = status, worst, iterations
        viol = ", ".join(f"{n} (violated by {v:.3g})" for n, v in worst) or "none measurable"
        super().__init__(f"IPOPT failed: status {status} after {iterations} iterations; "
                         f"most violated constraints: {viol}")


# ----------------------------------------------------------------------------- checks
def _pose(mf: model.ModelFunctions, X: tuple[float, float]) -> dict[str, np.ndarray]:
    with np.errstate(all="ignore"):
        return {k: v[0] for k, v in model.evaluate(mf, X, [0.0, 0.0], [0.0, 0.0]).items()}


def check_pose(mf: model.ModelFunctions, cfg: PlannerConfig, name: str,
               X: tuple[float, float]) -> int:
    """Validate one pose against the workspace and clearances; return its assembly mode."""
    p = mf.params
    for i, A in enumerate((-p.d / 2, p.d / 2)):
        rho = math.hypot(X[0] - A, X[1])
        if not abs(p.l1 - p.l2) < rho < p.l1 + p.l2:
            raise PlanningError(
                f"{name} = ({X[0]:.6g}, {X[1]:.6g}) m is outside the workspace: "
                f"|C - A{i + 1}| = {rho:.6g} m not in ({abs(p.l1 - p.l2):.6g}, {p.l1 + p.l2:.6g})")
    e = _pose(mf, X)
    s1 = np.abs(e["type1"]).min()
    if s1 < cfg.type1_min:
        raise PlanningError(f"{name} = {X}: Type 1 clearance |sin(phi_i - q_i)| = {s1:.4g} "
                            f"< limits.type1_min = {cfg.type1_min}")
    if e["elbow_gap"][0] < cfg.elbow_gap_min:
        raise PlanningError(f"{name} = {X}: |B1 - B2| = {e['elbow_gap'][0]:.4g} m "
                            f"< limits.elbow_gap_min = {cfg.elbow_gap_min}")
    k = float(e["kappa"][0])
    if abs(k) < 1e-6:
        raise PlanningError(f"{name} = {X} lies on the Type 2 singularity (kappa = {k:.3g})")
    return 1 if k > 0 else -1


def _modes(mf: model.ModelFunctions, cfg: PlannerConfig) -> list[int]:
    """Assembly mode of each segment between crossings, checked against the poses."""
    a0 = check_pose(mf, cfg, "endpoints.start", cfg.start)
    modes = [a0 * (-1) ** j for j in range(len(cfg.crossings) + 1)]
    a1 = check_pose(mf, cfg, "endpoints.end", cfg.end)
    if a1 != modes[-1]:
        raise PlanningError(
            f"endpoints.start {cfg.start} (mode {a0:+d}) and endpoints.end {cfg.end} (mode {a1:+d}) "
            f"are {'in the same' if a0 == a1 else 'in different'} assembly mode(s), but "
            f"timing.crossings asks for {len(cfg.crossings)} crossing(s)")
    for s, x, y in cfg.via:
        a = check_pose(mf, cfg, f"endpoints.via at s = {s}", (x, y))
        want = modes[sum(c < s for c in cfg.crossings)]
        if a != want:
            raise PlanningError(f"endpoints.via ({x}, {y}) at s = {s} is in mode {a:+d}, but the "
                                f"crossings {list(cfg.crossings)} put mode {want:+d} there")
    return modes


# ----------------------------------------------------------------------------- naive
def _naive(mf: model.ModelFunctions, cfg: PlannerConfig) -> tuple[BSpline, float]:
    """Straight line with a degree-6 time law crossing kappa = 0 at s_c."""
    if len(cfg.crossings) != 1 or cfg.via:
        raise PlanningError("variant naive plans a single crossing without via points "
                            f"(got crossings = {list(cfg.crossings)}, via = {list(cfg.via)})")
    P0, P1 = np.array(cfg.start), np.array(cfg.end)
    lam = np.linspace(0.0, 1.0, 401)
    with np.errstate(all="ignore"):
        e = model.evaluate(mf, P0 + lam[:, None] * (P1 - P0), np.zeros((lam.size, 2)),
                           np.zeros((lam.size, 2)))
    for name, bad in (("Type 1 clearance limits.type1_min", np.abs(e["type1"]).min(1) < cfg.type1_min),
                      ("limits.elbow_gap_min", e["elbow_gap"][:, 0] < cfg.elbow_gap_min)):
        if np.any(bad | ~np.isfinite(e["kappa"][:, 0])):
            raise PlanningError(f"variant naive: the straight line start -> end violates {name}")
    k = e["kappa"][:, 0]
    flips = np.flatnonzero(np.sign(k[1:]) != np.sign(k[:-1]))
    if flips.size != 1:
        raise PlanningError(f"variant naive: the straight line start -> end crosses kappa = 0 "
                            f"{flips.size} times, not once")
    kap = lambda l: float(_pose(mf, tuple(P0 + l * (P1 - P0)))["kappa"][0])  # noqa: E731
    lam_c = brentq(kap, lam[flips[0]], lam[flips[0] + 1], xtol=1e-15)
    # sigma(s): sigma(0)=0, sigma(1)=1, zero slope and curvature at both ends, sigma(s_c)=lam_c
    sc = cfg.crossings[0]
    rows, rhs = [], []
    pw = lambda s, m: [math.perm(n, m) * s ** (n - m) if n >= m else 0.0 for n in range(7)]  # noqa: E731
    for s, m, v in ((0, 0, 0), (0, 1, 0), (0, 2, 0), (1, 0, 1), (1, 1, 0), (1, 2, 0), (sc, 0, lam_c)):
        rows.append(pw(float(s), m))
        rhs.append(v)
    coef = np.linalg.solve(np.array(rows), np.array(rhs))
    ss = np.linspace(0, 1, 2001)
    slope = np.polynomial.polynomial.polyval(ss, np.polynomial.polynomial.polyder(coef))
    if slope.min() < -1e-12:
        raise PlanningError(f"variant naive: no monotone time law puts the crossing at s = {sc} "
                            f"(the line crosses at {lam_c:.3f} of its length); move timing.crossings")
    # The degree-6 polynomial, exactly, as a single-segment B-spline.
    knots = np.r_[np.zeros(7), np.ones(7)]
    nodes = np.linspace(0, 1, 7)
    Bm = spline.basis(nodes, 7, 6, 0)[0]  # same basis as clamped knots with n_ctrl = 7
    sig = np.polynomial.polynomial.polyval(nodes, coef)
    ctrl = np.linalg.solve(Bm, P0 + sig[:, None] * (P1 - P0))
    return BSpline(knots, ctrl, 6), sc


# ----------------------------------------------------------------------------- NLP
class _IterationReport(ca.Callback):
    """IPOPT iteration callback: calls ``progress`` every ``every`` iterations."""

    def __init__(self, nx: int, ng: int, n_p: int, every: int = 10):
        ca.Callback.__init__(self)
        self.sizes = {"x": nx, "lam_x": nx, "g": ng, "lam_g": ng, "lam_p": n_p, "f": 1}
        self.every, self.count, self.progress, self.label = every, 0, None, ""
        self.construct("iteration_report", {})

    def start(self, label: str, progress: Progress | None) -> None:
        self.count, self.progress, self.label = 0, progress, label

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        n = self.sizes.get(ca.nlpsol_out(i), 0)
        return ca.Sparsity.dense(n) if n else ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        self.count += 1
        if self.progress and self.count % self.every == 0:
            self.progress(f"{self.label}: IPOPT iteration {self.count}, objective {float(arg[1]):.6g}")
        return [0]


@dataclass
class _Solve:
    ctrl: np.ndarray
    duration: float
    status: str
    iterations: int
    seconds: float


class _Problem:
    """The NLP for one configuration: grid, basis matrices, constraint groups."""

    def __init__(self, mf: model.ModelFunctions, cfg: PlannerConfig, modes: list[int]):
        self.mf, self.cfg, self.modes = mf, cfg, modes
        n = cfg.n_samples
        grid = np.linspace(0.0, 1.0, n + 1)
        h = 1.0 / n
        keep = np.ones(grid.size, bool)
        for sc in cfg.crossings:  # the crossing instants are evaluated apart (by continuity)
            keep &= np.abs(grid - sc) > 0.25 * h
        self.s = grid[keep]
        w = np.gradient(self.s)          # trapezoid-like weights in s
        self.w = w / w.sum()
        self.seg = np.array([sum(c < s for c in cfg.crossings) for s in self.s])
        self.B = spline.basis(self.s, cfg.n_ctrl, cfg.degree, 2)
        self.Bc = spline.basis(np.array(cfg.crossings), cfg.n_ctrl, cfg.degree, 3)
        self.Bv = spline.basis(np.array([v[0] for v in cfg.via]), cfg.n_ctrl, cfg.degree, 0)[0] \
            if cfg.via else None

    def ctrl_points(self, free: ca.MX) -> ca.MX:
        c = self.cfg
        start = ca.DM(np.tile(c.start, (3, 1)))
        end = ca.DM(np.tile(c.end, (3, 1)))
        return ca.vertcat(start, free, end)

    def initial_guess(self) -> np.ndarray:
        """Least-squares fit of a polyline through start, via points, end (min-jerk per piece)."""
        c = self.cfg
        knots_s = [0.0] + [v[0] for v in c.via] + [1.0]
        pts = [c.start] + [(v[1], v[2]) for v in c.via] + [c.end]
        s = np.linspace(0, 1, 400)
        X = np.zeros((s.size, 2))
        for j in range(len(pts) - 1):
            m = (s >= knots_s[j]) & (s <= knots_s[j + 1])
            u = (s[m] - knots_s[j]) / (knots_s[j + 1] - knots_s[j])
            sig = 10 * u**3 - 15 * u**4 + 6 * u**5
            X[m] = np.array(pts[j]) + sig[:, None] * (np.array(pts[j + 1]) - np.array(pts[j]))
        N = spline.basis(s, c.n_ctrl, c.degree, 0)[0]
        fixed = np.vstack([np.tile(c.start, (3, 1)), np.zeros((c.n_ctrl - 6, 2)), np.tile(c.end, (3, 1))])
        rhs = X - N @ fixed
        free, *_ = np.linalg.lstsq(N[:, 3:-3], rhs, rcond=None)
        return free

    def _sample_function(self, tau_max: float) -> tuple[ca.Function, list[tuple[str, int, float, float]]]:
        """One grid sample's constraint rows and effort terms, as a function of its
        lifted z = (X, Xd, Xdd) and its assembly mode: mapped over the grid for the
        NLP, differentiated once (not once per sample) for the Hessian."""
        cfg, mf, inf = self.cfg, self.mf, math.inf
        z, mode = ca.SX.sym("z", 6), ca.SX.sym("mode")
        out = dict(zip(model.SAMPLE_OUTPUTS, mf.sample(z[0:2], z[2:4], z[4:6])))
        sgn1 = ca.DM(np.sign(_pose(mf, tuple(cfg.start))["type1"]))
        band = f"band |kappa| < {cfg.kappa_band}"
        # (the multiplied form |num| <= tau_deg_max |kappa| was tried: more iterations)
        rows = [("ideal torque |tau|/tau_max <= 1", out["tau"] / tau_max, -1.0, 1.0),
                ("joint speed |qd|/limits.qd_max <= 1", out["qd"] / cfg.qd_max, -1.0, 1.0),
                ("Type 1 clearance limits.type1_min", sgn1 * out["type1"], cfg.type1_min, inf),
                ("B1 = B2 clearance limits.elbow_gap_min", out["elbow_gap"], cfg.elbow_gap_min, inf),
                ("assembly mode between crossings (sign of kappa)", out["kappa"] * mode, 0.0, inf),
                (f"{band}: |J^T w_p| <= robust.tau_deg_max", out["tau_deg"],
                 -cfg.tau_deg_max, cfg.tau_deg_max),
                (f"{band}: |t_s^T w_p| <= robust.band_criterion_tol",
                 ca.dot(out["t_s"], out["w_p"]), -cfg.band_criterion_tol, cfg.band_criterion_tol)]
        f = ca.Function("sample_nlp", [z, mode],
                        [ca.vertcat(*(e for _, e, _, _ in rows)), ca.sumsqr(out["tau"]),
                         ca.sumsqr(out["tau_deg"])], ["z", "mode"], ["g", "tau2", "tau_deg2"])
        return f, [(name, e.numel(), lb, ub) for name, e, lb, ub in rows]

    def _build(self) -> None:
        """The NLP, once per problem: criterion and robust differ only in bounds/parameters.

        Built in SX directly; its Hessian is assembled from one sample's Hessian mapped
        over the grid plus the small Hessian of the control-point part (letting CasADi
        differentiate the 80 unrolled samples as one graph cost ~0.6 s per build)."""
        cfg, mf = self.cfg, self.mf
        p = mf.params
        tau_max = cfg.tau_max if cfg.tau_max > 0 else p.tau_max
        n = self.s.size
        free = ca.SX.sym("free", cfg.n_ctrl - 6, 2)
        Tsym = ca.SX.sym("T")
        T = Tsym if cfg.free_duration else ca.SX(cfg.duration)
        # Lifted: the samples' (X, Xd, Xdd) are variables tied to P by equalities,
        # so the model's derivatives are block-diagonal (cheap).
        Z = ca.SX.sym("Z", 6, n)
        band_mask = ca.SX.sym("band_mask", n)      # 1 on band samples (robust), else 0
        P = self.ctrl_points(free)
        N0, N1, N2 = (ca.DM(b) for b in self.B)
        groups: list[tuple[str, ca.SX, float, float]] = []
        inf = math.inf

        def bound(name: str, expr: ca.SX, lb: float, ub: float) -> None:
            groups.append((name, ca.vec(expr), lb, ub))

        bound("lifting", Z - ca.horzcat(N0 @ P, N1 @ P / T, N2 @ P / T**2).T, 0.0, 0.0)
        fs, rows = self._sample_function(tau_max)
        mode = ca.DM(np.array([self.modes[j] for j in self.seg], float)).T
        gs, tau2, deg2 = fs.map(n)(Z, mode)
        # per-sample rows -> one group each; (group index, first row in fs's g, rows)
        sample_groups, r0 = [], 0
        for name, size, lb, ub in rows:
            if name.startswith("band"):
                continue          # appended last (their bounds are switched per solve)
            sample_groups.append((len(groups), r0, size))
            bound(name, gs[r0:r0 + size, :], lb, ub)
            r0 += size
        n_rest = len(groups)
        C0, C1, C2, C3 = (ca.DM(b) for b in self.Bc)
        Xc, Xdc, Xddc, Xdddc = C0 @ P, C1 @ P / T, C2 @ P / T**2, C3 @ P / T**3
        rest = [0]                 # groups depending on (free, T) only, or linearly on Z
        for j, sc in enumerate(cfg.crossings):
            c = dict(zip(model.CROSSING_OUTPUTS,
                         mf.crossing(Xc[j, :].T, Xdc[j, :].T, Xddc[j, :].T, Xdddc[j, :].T)))
            tag = f"crossing {j + 1} (t = {sc:g} T)"
            bound(f"{tag}: kappa = 0", c["kappa"], 0.0, 0.0)
            bound(f"{tag}: d kappa/dt >= limits.kappa_rate_min", c["kappa_dot"] * self.modes[j + 1],
                  cfg.kappa_rate_min, inf)
            bound(f"{tag}: speed >= limits.cross_speed_min", c["speed"], cfg.cross_speed_min, inf)
            bound(f"{tag}: ideal torque (by continuity) |tau|/tau_max <= 1", c["tau"] / tau_max, -1.0, 1.0)
            bound(f"{tag}: criterion t_s^T w_p = 0", c["criterion"], 0.0, 0.0)
        if self.Bv is not None:
            Xv = ca.DM(self.Bv) @ P
            for j, (s, x, y) in enumerate(cfg.via):
                bound(f"via point {j + 1} at s = {s}", (Xv[j, :].T - ca.DM([x, y])) / p.l1, 0.0, 0.0)
        rest += list(range(n_rest, len(groups)))
        self.band_groups = (len(groups), len(groups) + 1)
        for name, size, lb, ub in rows:
            if name.startswith("band"):
                sample_groups.append((len(groups), r0, size))
                bound(name, gs[r0:r0 + size, :], lb, ub)
                r0 += size
        # objective = T * (sum_k a_k tau2_k + b_k mask_k deg2_k) [+ T / duration]
        k_eff = 1.0 if cfg.objective == "effort" else 1e-3
        a = k_eff * self.w / (tau_max**2 * cfg.duration)
        b = cfg.band_weight * self.w / (tau_max**2 * cfg.duration)
        J = T * (ca.dot(ca.DM(a), tau2.T) + ca.dot(ca.DM(b) * band_mask, deg2.T))
        if cfg.objective != "effort":
            J += T / cfg.duration
        xs = [ca.vec(free)] + ([Tsym] if cfg.free_duration else []) + [ca.vec(Z)]
        self.groups = groups
        self.g_sizes = [e.size1() for _, e, _, _ in groups]
        x, g = ca.vertcat(*xs), ca.vertcat(*(e for _, e, _, _ in groups))
        self.n_free = free.numel()
        nlp = ca.Function("nlp", [x, band_mask], [J, g], ["x", "p"], ["f", "g"])
        derivatives = self._derivatives(fs, sample_groups, rest, xs, nlp, mode, a, b)
        self.iteration_report = _IterationReport(x.numel(), g.numel(), band_mask.numel())
        opts = {"print_time": False, "error_on_fail": False, **derivatives,
                "show_eval_warnings": False, "iteration_callback": self.iteration_report}
        ipopt = {"print_level": 0, "sb": "yes", "max_iter": cfg.max_iter, "tol": cfg.tol,
                 "constr_viol_tol": 1e-12, **_IPOPT_OPTIONS}
        self.solver = ca.nlpsol("planner", "ipopt", nlp, {**opts, "ipopt": ipopt})
        # the band solves start from the previous solution, multipliers included
        self.solver_warm = ca.nlpsol("planner_warm", "ipopt", nlp,
                                     {**opts, "ipopt": {**ipopt, **_WARM_OPTIONS}})
        self.g_fun = ca.Function("g", [x, band_mask], [g])
        self.P_fun = ca.Function("P", [x], [P, T])

    def _derivatives(self, fs: ca.Function, sample_groups: list[tuple[int, int, int]],
                     rest: list[int], xs: list[ca.SX], nlp: ca.Function, mode: ca.DM,
                     a: np.ndarray, b: np.ndarray) -> dict[str, ca.Function]:
        """IPOPT's derivatives, assembled from one sample's derivatives mapped over the grid.

        Block structure of x = (free, [T], Z): the sample rows depend on their own z
        only, the objective on the z's and on T (a factor T); the other groups
        (lifting, crossings, via points) on (free, T) and linearly on Z. Returns the
        gradient of f, the Jacobian of g and the upper triangle of the Hessian of the
        Lagrangian sigma f + lam^T g, with the signatures nlpsol expects."""
        cfg = self.cfg
        n, nT = self.s.size, (1 if cfg.free_duration else 0)
        off = [int(o) for o in np.cumsum([0] + self.g_sizes)]
        x_sx = ca.vertcat(*xs)
        nr = x_sx.numel() - 6 * n                  # (free, [T])
        # one sample: rows g(z), objective T (a_k tau2 + b_k mask_k deg2)
        z, md, Ts = ca.SX.sym("z", 6), ca.SX.sym("mode"), ca.SX.sym("T")
        lam = ca.SX.sym("lam", fs.size1_out(0))
        sa, sb = ca.SX.sym("a"), ca.SX.sym("b")    # sigma a_k, sigma b_k mask_k
        g1, t2, d2 = fs(z, md)
        obj = sa * t2 + sb * d2
        v = ca.vertcat(z, Ts) if nT else z
        jac1 = ca.Function("sample_jac", [z, md], [ca.jacobian(g1, z)]).map(n)
        grad1 = ca.Function("sample_grad", [z, md], [t2, d2, ca.gradient(t2, z),
                                                   ca.gradient(d2, z)]).map(n)
        h1 = ca.Function("sample_d2", [z, md, Ts, lam, sa, sb],
                         [ca.triu(ca.hessian(ca.dot(lam, g1) + Ts * obj, v)[0])]).map(n)
        # the other groups: small, differentiated directly (T / duration in f is linear)
        xr = ca.vertcat(xs[0], *(xs[1:2] if nT else []))
        g_rest = ca.vertcat(*(self.groups[k][1] for k in rest))
        lam_r = ca.SX.sym("lam_r", g_rest.numel())
        jr = ca.Function("rest_d1", [x_sx], [ca.jacobian(g_rest, x_sx)])
        hr = ca.Function("rest_d2", [x_sx, lam_r],
                         [ca.triu(ca.hessian(ca.dot(lam_r, g_rest), xr)[0])])

        x, pm = ca.MX.sym("x", x_sx.numel()), ca.MX.sym("p", n)
        sig, lg = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", off[-1])
        Zm = ca.reshape(x[nr:], 6, n)
        Tm = x[nr - 1] if nT else ca.MX(cfg.duration)
        A, Bm = ca.DM(a).T, ca.DM(b).T * pm.T       # per-sample objective weights (1 x n)

        # gradient of f: z_k part T (a_k dtau2 + b_k m_k ddeg2); T part the bracket + 1/duration
        tau2, deg2, dt2, dd2 = grad1(Zm, mode)
        gz = ca.vec(Tm * (dt2 * ca.repmat(A, 6, 1) + dd2 * ca.repmat(Bm, 6, 1)))
        gT = [ca.dot(A, tau2) + ca.dot(Bm, deg2)
              + (1.0 / cfg.duration if cfg.objective != "effort" else 0.0)] if nT else []
        grad_f = ca.densify(ca.vertcat(ca.MX(nr - nT, 1), *gT, gz))   # IPOPT takes it dense

        # Jacobian of g, group by group in g's order
        Jr, Jg = jr(x), jac1(Zm, mode)
        rows, r_off = [], {}
        i0 = 0
        for k in rest:
            r_off[k] = i0
            i0 += self.g_sizes[k]
        by_group = {k: (r0, size) for k, r0, size in sample_groups}
        for k in range(len(self.groups)):
            if k in r_off:
                rows.append(Jr[r_off[k]:r_off[k] + self.g_sizes[k], :])
            else:
                r0, size = by_group[k]
                blk = ca.diagcat(*(Jg[r0:r0 + size, 6 * j:6 * j + 6] for j in range(n)))
                rows.append(ca.horzcat(ca.MX(size * n, nr), blk))
        jac_g = ca.vertcat(*rows)

        # Hessian: sample blocks on the diagonal (+ their T row), the rest's (free, T) block
        order = sorted(by_group, key=lambda k: by_group[k][0])      # fs's row order
        lam_s = ca.vertcat(*(ca.reshape(lg[off[k]:off[k + 1]], by_group[k][1], n) for k in order))
        H = h1(Zm, mode, Tm, lam_s, sig * A, sig * Bm)
        nv = 6 + nT
        blocks = [H[:, nv * j:nv * (j + 1)] for j in range(n)]
        Hr = hr(x, ca.vertcat(*(lg[off[k]:off[k + 1]] for k in rest)))
        zz = ca.diagcat(*(blk[0:6, 0:6] for blk in blocks))
        if nT:
            top = ca.vertcat(ca.MX(nr - 1, 6 * n), ca.horzcat(*(blk[0:6, 6].T for blk in blocks)))
            Hr += ca.vertcat(ca.MX(nr - 1, nr),
                             ca.horzcat(ca.MX(1, nr - 1), sum(blk[6, 6] for blk in blocks)))
        else:
            top = ca.MX(nr, 6 * n)
        hess = ca.blockcat([[Hr, top], [ca.MX(6 * n, nr), zz]])
        return {"grad_f": ca.Function("nlp_grad_f", [x, pm], [nlp(x, pm)[0], grad_f], ["x", "p"],
                                      ["f", "grad_f_x"]),
                "jac_g": ca.Function("nlp_jac_g", [x, pm], [nlp(x, pm)[1], jac_g], ["x", "p"],
                                     ["g", "jac_g_x"]),
                "hess_lag": ca.Function("nlp_hess_l", [x, pm, sig, lg], [hess],
                                        ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}

    def solve(self, variant: str, guess: np.ndarray, T0: float, band: np.ndarray | None,
              progress: Progress | None, warm: dict | None = None) -> tuple[_Solve, dict]:
        """Solve one variant from a guess of the free control points (and T), or warm
        from a previous solve's raw IPOPT result ``warm`` (x, lam_g, lam_x)."""
        if not hasattr(self, "solver"):
            self._build()
        cfg = self.cfg
        n = self.s.size
        mask = np.zeros(n)
        lbg, ubg = [], []
        for k, ((name, _, lb, ub), size) in enumerate(zip(self.groups, self.g_sizes)):
            lo, hi = np.full(size, lb, float), np.full(size, ub, float)
            if k in self.band_groups:
                inside = np.zeros(n, bool)
                if variant == "robust" and band is not None:
                    inside[band] = True
                rows = np.repeat(inside, size // n)
                lo[~rows], hi[~rows] = -np.inf, np.inf
            lbg.append(lo)
            ubg.append(hi)
        if variant == "robust" and band is not None:
            mask[band] = 1.0
        Pg = np.vstack([np.tile(cfg.start, (3, 1)), guess, np.tile(cfg.end, (3, 1))])
        Zg = np.hstack([self.B[0] @ Pg, self.B[1] @ Pg / T0, self.B[2] @ Pg / T0**2]).T
        x0 = np.concatenate([guess.ravel(order="F")] + ([[T0]] if cfg.free_duration else [])
                            + [Zg.ravel(order="F")])
        if progress:
            progress(f"{variant}: IPOPT solving ({x0.size} variables, "
                     f"{sum(self.g_sizes)} constraints)")
        self.iteration_report.start(variant, progress)
        t0 = time.perf_counter()
        if warm is None:
            solver, start = self.solver, {"x0": x0}
        else:   # the previous solve's primal-dual point (the guess is its control points)
            solver, start = self.solver_warm, {"x0": warm["x"], "lam_g0": warm["lam_g"],
                                               "lam_x0": warm["lam_x"]}
        r = solver(**start, p=mask, lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
        seconds = time.perf_counter() - t0
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        iters = int(stats.get("iter_count", -1))
        x = np.asarray(r["x"], float).ravel()
        if not stats.get("success", False):
            # judge the constraints on the trajectory of the final control points
            # (the lifted sample variables may not match them yet)
            Pf, Tf = (np.asarray(v, float) for v in self.P_fun(x))
            Tf = float(Tf.ravel()[0])
            Zf = np.hstack([self.B[0] @ Pf, self.B[1] @ Pf / Tf, self.B[2] @ Pf / Tf**2]).T
            x = np.concatenate([x[:self.n_free + (1 if cfg.free_duration else 0)], Zf.ravel(order="F")])
            g = np.asarray(self.g_fun(x, mask), float).ravel()
            lo, hi = np.concatenate(lbg), np.concatenate(ubg)
            worst, i0 = [], 0
            for (name, *_), size in zip(self.groups, self.g_sizes):
                v = g[i0:i0 + size]
                viol = float(np.max(np.maximum(lo[i0:i0 + size] - v, v - hi[i0:i0 + size]), initial=0.0))
                if not np.isfinite(viol) or viol > 1e-6:
                    worst.append((name, viol if np.isfinite(viol) else math.inf))
                i0 += size
            worst.sort(key=lambda nv: -nv[1])
            raise SolverFailure(status, worst[:3], iters)
        P, T = self.P_fun(x)
        ctrl = np.asarray(P, float)
        dur = float(T)
        Z = x[self.n_free + (1 if cfg.free_duration else 0):].reshape((6, n), order="F")
        kap = np.asarray(self.mf.sample.map(n)(Z[0:2], Z[2:4], Z[4:6])[
            model.SAMPLE_OUTPUTS.index("kappa")], float).ravel()
        return _Solve(ctrl, dur, status, iters, seconds), {"kappa": kap, "raw": r}


@lru_cache(maxsize=16)
def _problem(p: Params, cfg: PlannerConfig) -> _Problem:
    """One NLP per (robot, settings): building it costs about as much as solving it."""
    mf = model.build(p)
    return _Problem(mf, cfg, _modes(mf, cfg))


# ----------------------------------------------------------------------------- API
def plan(variant: str = "robust", config: PlannerConfig | str | Path | None = None,
         params: Params | str | Path | None = None,
         progress: Progress | None = None) -> Trajectory:
    """Plan a trajectory; raises PlanningError (infeasible request) or SolverFailure."""
    if variant not in VARIANTS:
        raise PlanningError(f"variant = {variant!r} is not one of {VARIANTS}")
    cfg = config if isinstance(config, PlannerConfig) else config_mod.load(config)
    par_source = "fivebar_params/fivebar.toml" if params is None else (
        "<Params object>" if isinstance(params, Params) else str(params))
    p = params if isinstance(params, Params) else fivebar_params.load(params)
    mf = model.build(p)
    modes = _modes(mf, cfg)
    info: dict = {}
    t0 = time.perf_counter()
    if variant == "naive":
        if progress:
            progress("naive: straight line, polynomial time law")
        spl, sc = _naive(mf, cfg)
        duration = cfg.duration
        info.update(status="not optimised (naive)", iterations=0, rounds=0)
    else:
        prob = _problem(p, cfg)
        guess, T0 = prob.initial_guess(), cfg.duration
        res, sol = prob.solve("criterion", guess, T0, None, progress)
        iters, rounds = res.iterations, 1
        if variant == "robust":
            band = np.zeros(0, int)
            for _ in range(cfg.max_band_rounds):
                inside = np.flatnonzero(np.abs(sol["kappa"]) < cfg.kappa_band)
                if np.all(np.isin(inside, band)):
                    break
                band = np.union1d(band, inside)
                if progress:
                    progress(f"robust: band |kappa| < {cfg.kappa_band} holds {band.size} samples")
                res, sol = prob.solve("robust", res.ctrl[3:-3], res.duration, band, progress,
                                      warm=sol["raw"])
                iters += res.iterations
                rounds += 1
            else:
                inside = np.flatnonzero(np.abs(sol["kappa"]) < cfg.kappa_band)
                if not np.all(np.isin(inside, band)):
                    raise SolverFailure("band sample set did not settle", [
                        ("solver.max_band_rounds", float(cfg.max_band_rounds))], iters)
        duration = res.duration
        spl = BSpline(spline.knots(cfg.n_ctrl, cfg.degree), res.ctrl, cfg.degree)
        info.update(status=res.status, iterations=iters, rounds=rounds)
    info["solve_time_s"] = time.perf_counter() - t0
    traj = Trajectory(spl, duration, [sc * duration for sc in cfg.crossings], p)
    traj.metadata = {
        "variant": variant,
        "robot_params": {"source": par_source, **{k: v for k, v in p.as_dict().items()}},
        "working_mode": list(p.working_mode),
        "assembly_modes": modes,
        "planner": {"source": "trajectories/planner.toml" if config is None else str(
            config) if not isinstance(config, PlannerConfig) else "<PlannerConfig object>",
            **{k: (list(v) if isinstance(v, tuple) else v) for k, v in cfg.as_dict().items()}},
        "solver": info,
    }
    traj.metadata["report"] = report(traj, cfg)
    return traj


def report(traj: Trajectory, cfg: PlannerConfig) -> dict:
    """Figures of merit: crossing speed, criterion residual, torque peaks, band term.

    Peaks are over a 4000-interval grid without the crossing instants themselves
    (reported apart: the torque there is a limit, or infinite for naive)."""
    t = np.linspace(0.0, traj.duration, 4001)
    for tc in traj.crossing_times:
        t = t[np.abs(t - tc) > 1e-9 * traj.duration]
    e = traj.evaluate(t)
    band = np.abs(e["kappa"][:, 0]) < cfg.kappa_band
    out = {"duration_s": traj.duration, "dense_grid_s": traj.duration / 4000,
           "peak_abs_tau_Nm": float(np.max(np.abs(e["tau"]))),
           "peak_abs_qd_rad_s": float(np.max(np.abs(e["qd"]))),
           "min_abs_type1": float(np.min(np.abs(e["type1"]))),
           "min_elbow_gap_m": float(np.min(e["elbow_gap"])),
           "kappa_sign_changes": int(np.sum(np.diff(np.sign(e["kappa"][:, 0][e["kappa"][:, 0] != 0])) != 0)),
           "band": cfg.kappa_band,
           "band_max_abs_tau_deg_Nm": float(np.max(np.abs(e["tau_deg"][band]))) if band.any() else 0.0,
           "band_max_abs_ts_wp_N": float(np.max(np.abs(np.sum(e["t_s"] * e["w_p"], 1)[band])))
           if band.any() else 0.0,
           "crossings": []}
    mf = model.build(traj.params)
    for tc in traj.crossing_times:
        X, Xd, Xdd, Xddd = (a[0] for a in traj.cartesian(tc))
        c = dict(zip(model.CROSSING_OUTPUTS, (np.asarray(v).ravel() for v in mf.crossing(X, Xd, Xdd, Xddd))))
        met = abs(float(c["criterion"][0])) < CRITERION_MET
        out["crossings"].append({
            "t_s": tc, "speed_m_s": float(c["speed"][0]), "kappa": float(c["kappa"][0]),
            "kappa_dot_1_s": float(c["kappa_dot"][0]), "criterion_residual": float(c["criterion"][0]),
            # the limit exists only when the criterion holds; otherwise |tau| -> infinity
            "tau_by_continuity_Nm": [float(v) for v in c["tau"]] if met else None})
    return out
