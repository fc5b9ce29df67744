"""How fast can any detector tell the assembly mode after the band? (issue #11, experiment 6)

An ideal-detector bound from the information a real robot has: 17-bit actuated encoders at
1 kHz, the torque that acted (measured), the model. For each experiment-6 scenario whose true
pose passes through the band |kappa| < band, from the sample the true pose leaves it, the two
hypotheses a = +-1 each predict the joint angles open loop (forward dynamics on DGM branch a,
RK4, the logged applied torques); the log-likelihood ratio of the measured angles under the
two (Gaussian, sigma = one LSB / sqrt(12)) accumulates sample by sample, and the earliest
sample at which it reaches ln(1e4) (the estimator's own odds) is when an ideal sequential test
could decide. Detectors, from most to least informed:

- ``oracle``: the plant's exact parameters and its true state at the start (more than a robot
  has: a lower bound on any latency);
- ``exact model``: exact parameters, the start angle and rate per axis free (least squares);
- ``calibrated model``: the controller's model (the scenario's model error) with its inertia,
  payload and friction scales fitted (Gauss-Newton) on the 100 ms before the band, where the
  mode is known; start free; and the same with the estimator's variance rule (the larger of
  sigma^2 and the better fit's own residual variance);
- ``model taken as exact``: the controller's model, start free (what a detector that ignores
  its model error sees: the false-alarm side).

Each accumulates from the band exit and from where |kappa| first reaches 0.1 and 0.05 after
the passage (inside the band: the samples a narrower estimator band would use). Along the push
that falls back, the modes' acceleration difference is set against the acceleration error of
experiment 4's parameter draws.

    python -m co_sim.mode_detectability --out DIR [--montecarlo-samples N]
"""
from __future__ import annotations

import argparse
import ctypes as C
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from fivebar_params import Params

from .failed_crossings import REFERENCE_BAND
from .model_error import controller_params, draw
from .scenario import ModelError

LSB = 2 * math.pi / 2 ** 17           # rad, one count of a 17-bit encoder
SIGMA_Q = LSB / math.sqrt(12.0)       # its quantization noise
DECIDE_LLR = math.log(1e4)            # the estimator's decide_llr: 1e4 : 1
HORIZON = 60                          # samples after the band exit
MONTECARLO_MAX = 50                   # Monte Carlo runs the experiment gives the bound (~1 s each)
NEVER_DECIDES = 1e6                   # decide_llr of an estimator that stays undecided (the largest)
DETECTORS = ("oracle", "exact model", "calibrated model", "calibrated, variance from its fit",
             "model taken as exact")
ROBUST = "calibrated, variance from its fit"
SCALES = ("inertia", "payload", "friction")   # the model's uncertain parameters (experiment 4)


# --- the ideal sequential test (pure numpy) ------------------------------------------------------
def rss_curve(y: np.ndarray, pred: np.ndarray, t: np.ndarray, free_start: bool,
              sens: np.ndarray | None = None) -> np.ndarray:
    """Residual sum of squares of the measured angles y (n, 2) against a prediction pred (n, 2)
    over the samples 0..m, for every m: least squares over the free parameters (per axis a start
    angle and rate when free_start; the columns sens (n, 2, p) shared by both axes: a linearised
    model parameter). rss[m] = 0 while the samples do not exceed the free parameters."""
    n = len(y)
    r = (y - pred).T.reshape(-1)                     # axis 1's samples, then axis 2's
    cols = []
    if free_start:
        for ax in range(2):
            for f in (np.ones(n), t - t[0]):
                c = np.zeros((2, n))
                c[ax] = f
                cols.append(c)
    if sens is not None:
        cols += [sens[:, :, p].T for p in range(sens.shape[2])]
    out = np.zeros(n)
    for m in range(n):
        idx = np.r_[0:m + 1, n:n + m + 1]
        rm = r[idx]
        if cols:
            X = np.stack([c.reshape(-1)[idx] for c in cols], axis=1)
            if len(rm) <= X.shape[1]:
                continue
            beta, *_ = np.linalg.lstsq(X, rm, rcond=None)
            rm = rm - X @ beta
        out[m] = float(rm @ rm)
    return out


def llr_curve(rss_plus: np.ndarray, rss_minus: np.ndarray, sigma: float = SIGMA_Q,
              free: int | None = None) -> np.ndarray:
    """Log-likelihood ratio of mode +1 against -1 (Gaussian residuals of variance sigma^2; with
    free = the number of fitted parameters, the variance is the larger of sigma^2 and the better
    fit's own residual variance, as the estimator does: a model error weakens the evidence)."""
    var = np.full(len(rss_plus), sigma * sigma)
    if free is not None:
        dof = 2 * np.arange(1, len(rss_plus) + 1) - free
        own = np.where(dof > 0, np.minimum(rss_plus, rss_minus) / np.maximum(dof, 1), 0.0)
        var = np.maximum(var, own)
    return (rss_minus - rss_plus) / (2.0 * var)


def first_decision(llr: np.ndarray, threshold: float = DECIDE_LLR) -> tuple[int | None, int]:
    """(first sample with |llr| >= threshold, the sign decided there); (None, 0) if none."""
    hit = np.flatnonzero(np.abs(llr) >= threshold)
    return (int(hit[0]), int(np.sign(llr[hit[0]]))) if len(hit) else (None, 0)


# --- the two hypotheses' predictions --------------------------------------------------------
class Dynamics:
    """Forward dynamics of one parameter set on a DGM branch, through the controller library."""

    def __init__(self, params: Params) -> None:
        from controller import binding
        self._lib = binding.lib()
        self._par = binding.params_to_c(params)
        self._p, self._pd, self._pdd = (C.c_double * 4)(), (C.c_double * 4)(), (C.c_double * 4)()
        self._lam = (C.c_double * 2)()

    def qdd(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, a: int) -> np.ndarray | None:
        """Joint accelerations on branch a, None where q has no pose on it."""
        D2 = C.c_double * 2
        if self._lib.fbc_state_from_joints(C.byref(self._par), D2(*q), D2(*qd), D2(0.0, 0.0), int(a),
                                           self._p, self._pd, self._pdd) != 0:
            return None
        if self._lib.fbc_forward_dynamics(C.byref(self._par), self._p, self._pd, D2(*tau),
                                          self._pdd, self._lam) != 0:
            return None
        return np.array(self._pdd[:2])

    def predict(self, q0: np.ndarray, qd0: np.ndarray, tau: np.ndarray, dt: float, a: int,
                substeps: int = 2) -> np.ndarray:
        """Joint angles (len(tau) + 1, 2) open loop from (q0, qd0), tau[k] acting over sample k
        to k + 1 (RK4); NaN from where branch a has no pose."""
        out = np.full((len(tau) + 1, 2), np.nan)
        x = np.r_[q0, qd0].astype(float)
        out[0] = x[:2]
        h = dt / substeps

        def f(x: np.ndarray, u: np.ndarray) -> np.ndarray | None:
            acc = self.qdd(x[:2], x[2:], u, a)
            return None if acc is None else np.r_[x[2:], acc]

        for k, u in enumerate(tau):
            for _ in range(substeps):
                k1 = f(x, u)
                k2 = None if k1 is None else f(x + 0.5 * h * k1, u)
                k3 = None if k2 is None else f(x + 0.5 * h * k2, u)
                k4 = None if k3 is None else f(x + h * k3, u)
                if k4 is None:
                    return out
                x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            out[k + 1] = x[:2]
        return out


def scaled(base: Params, e: np.ndarray) -> Params:
    """base with its inertias, payload and friction scaled by (1 + e) (experiment 4's errors)."""
    return controller_params(base, ModelError(*map(float, e)))


MAX_STEP = 0.1   # largest change of a scale per Gauss-Newton iteration


def calibrate(base: Params, log: dict[str, np.ndarray], segments: list[tuple[int, int]], mode: int,
              iterations: int = 8, step: float = 1e-3) -> np.ndarray:
    """The model's scales (inertia, payload, friction) fitted where the mode is known (mode):
    Gauss-Newton over the segments [i, j) of the log jointly, each with its own free start angle
    and rate per axis, predicted open loop from the logged state at i under the logged torques."""
    e = np.zeros(len(SCALES))
    for _ in range(iterations):
        J, r = [], []
        for i, j in segments:
            y, t, q0, qd0, tau = _window(log, i, j)
            dt = float(t[1] - t[0])
            pred = Dynamics(scaled(base, e)).predict(q0, qd0, tau, dt, mode)
            sens = np.stack([(Dynamics(scaled(base, e + step * np.eye(3)[k])).predict(
                q0, qd0, tau, dt, mode) - pred) / step for k in range(3)], axis=2)
            # the free start per axis projected out of the residual and the sensitivities
            B = np.c_[np.ones(len(t)), t - t[0]]
            P = np.eye(len(t)) - B @ np.linalg.pinv(B)
            for ax in range(2):
                J.append(P @ sens[:, ax, :])
                r.append(P @ (y[:, ax] - pred[:, ax]))
        J, r = np.vstack(J), np.concatenate(r)
        if not np.all(np.isfinite(J)) or not np.all(np.isfinite(r)):
            raise ValueError(f"calibration of the model's scales at e = {e.tolist()}: the prediction "
                             "left the reachable poses")
        d, *_ = np.linalg.lstsq(J, r, rcond=None)
        d *= min(1.0, MAX_STEP / np.max(np.abs(d)))   # a poorly excited scale must not jump
        e = e + d
        if np.max(np.abs(d)) < 1e-5:
            break
    return e


# --- one logged run -------------------------------------------------------------------------
def band_exit(kappa: np.ndarray, band: float) -> int | None:
    """First sample outside the band after the true pose's last sample in it (None: never in it
    or still in it at the end)."""
    inside = np.flatnonzero(np.abs(kappa) < band)
    if not len(inside) or inside[-1] + 1 >= len(kappa):
        return None
    return int(inside[-1]) + 1


def _window(log: dict[str, np.ndarray], i: int, j: int):
    """Samples [i, j): measured angles, times, true start state, torques acting between them."""
    y = np.c_[log["q1_meas"][i:j], log["q2_meas"][i:j]]
    q0 = np.array([log["q1"][i], log["q2"][i]])
    qd0 = np.array([log["qd1"][i], log["qd2"][i]])
    tau = np.c_[log["tau1_applied"][i:j - 1], log["tau2_applied"][i:j - 1]]
    return y, log["t"][i:j], q0, qd0, tau


START_KAPPA = (0.05, 0.1)   # accumulation also from where the true |kappa| first reaches these
CALIBRATION = (4, 25)       # segments x samples before the band entry for the calibrated model


def analyse(log: dict[str, np.ndarray], plant: Params, model: Params, band: float,
            horizon: int = HORIZON, with_signal: bool = True) -> dict[str, Any]:
    """The ideal detectors on one run that passes through the band: for each start (the band
    exit, and where |kappa| first reaches START_KAPPA after the passage) LLR curves toward the
    true mode, the first decision (ms after the band exit, negative: before it) and its sign."""
    kap = np.abs(log["kappa"])
    i0 = band_exit(log["kappa"], band)
    faults = np.flatnonzero(log["fault_code"] != 0)
    # before the first fault (a stopped robot may coast through the band)
    res: dict[str, Any] = {"min_abs_kappa": float(np.min(kap[:faults[0] + 1] if len(faults) else kap)),
                           "in_band": i0 is not None}
    if i0 is not None:
        passage = int(np.argmin(kap[:i0]))
        entry = int(np.flatnonzero(kap[:passage] >= band)[-1]) + 1
        # a pose stopped by a fault before the band coasts through it: not the detector's case
        res["in_band"] = bool(not len(faults) or entry <= faults[0])
    if not res["in_band"]:
        return res
    mode = int(np.sign(log["kappa"][i0]))
    n_seg, seg = CALIBRATION
    segments = [(entry - (m + 1) * seg, entry - m * seg) for m in range(n_seg) if entry - (m + 1) * seg >= 0]
    e_cal = calibrate(model, log, segments, int(np.sign(log["kappa"][entry - 1])))
    models = {"exact model": Dynamics(plant), "calibrated model": Dynamics(scaled(model, e_cal)),
              "model taken as exact": Dynamics(model)}
    end = min(i0 + horizon, len(log["t"]))
    starts = {"band exit": i0}
    for lv in START_KAPPA:
        k = passage + int(np.flatnonzero(kap[passage:i0] >= lv)[0]) if np.any(kap[passage:i0] >= lv) else None
        if k is not None and lv < band:
            starts[f"abs(kappa) = {lv:g}"] = k
    t_exit = float(log["t"][i0])
    res.update({"exit_index": i0, "t_exit": t_exit, "true_mode": mode, "passage_index": passage,
                "entry_index": entry, "scales_calibrated": e_cal.tolist(),
                "scales_true": (1.0 / (1.0 + np.array([model.I1 / plant.I1 - 1, model.mp / plant.mp - 1,
                                                        model.fv / plant.fv - 1])) - 1.0).tolist(),
                "starts": {}})
    for sname, i in starts.items():
        y, t, q0, qd0, tau = _window(log, i, end)
        dt = float(t[1] - t[0])
        preds = {name: {a: d.predict(q0, qd0, tau, dt, a) for a in (1, -1)} for name, d in models.items()}
        rss = {"oracle": {a: rss_curve(y, preds["exact model"][a], t, False) for a in (1, -1)},
               **{name: {a: rss_curve(y, p[a], t, True) for a in (1, -1)} for name, p in preds.items()}}
        rss[ROBUST] = rss["calibrated model"]
        ms = (1e3 * (t - t_exit)).round(6)
        out = {"start_ms": float(ms[0]), "start_abs_kappa": float(kap[i]), "ms": ms.tolist(),
               "detectors": {}}
        for name in DETECTORS:
            llr = mode * llr_curve(rss[name][1], rss[name][-1],   # toward the true mode
                                   free=4 if name == ROBUST else None)
            k, sgn = first_decision(llr)
            at = len(t) - 1 if k is None else k
            out["detectors"][name] = {
                "llr_true": llr.tolist(), "decision_ms": None if k is None else float(ms[k]),
                "abs_kappa_at_decision": None if k is None else float(kap[i + k]),
                "decided_right": None if k is None else sgn > 0,
                "wrong_llr_max": float(max(0.0, -np.min(llr))),
                # the residuals (RMS, LSB) of the true and the wrong hypothesis' fits at the
                # decision (or the horizon): the model error against the modes' difference
                "true_rms_lsb": float(np.sqrt(rss[name][mode][at] / (2 * (at + 1))) / LSB),
                "wrong_rms_lsb": float(np.sqrt(rss[name][-mode][at] / (2 * (at + 1))) / LSB)}
        res["starts"][sname] = out
    if with_signal:
        res["signal"] = signal(log, i0, end, plant)
    return res


def signal(log: dict[str, np.ndarray], i0: int, end: int, plant: Params,
           draws: int = 50, seed: int = 1) -> list[dict[str, float]]:
    """Along the run after the band exit: |kappa|, the difference of the two hypotheses'
    accelerations (exact model), its position effect 0.5 da T^2 after T = 10 and 20 ms in LSB,
    and the largest acceleration error of the true hypothesis over experiment 4's model-error
    draws (inertias and payload +-30 %, friction +-50 %)."""
    exact = Dynamics(plant)
    ranges = {"inertia": 0.3, "payload": 0.3, "friction": 0.5}
    drawn = [Dynamics(controller_params(plant, draw(ranges, seed, i))) for i in range(draws)]
    out = []
    for k in range(i0, end, 5):
        q = np.array([log["q1"][k], log["q2"][k]])
        qd = np.array([log["qd1"][k], log["qd2"][k]])
        u = np.array([log["tau1_applied"][k], log["tau2_applied"][k]])
        mode = int(np.sign(log["kappa"][k]))
        right, wrong = exact.qdd(q, qd, u, mode), exact.qdd(q, qd, u, -mode)
        if right is None or wrong is None:
            continue
        da = float(np.linalg.norm(right - wrong))
        err = max(float(np.linalg.norm(d.qdd(q, qd, u, mode) - right)) for d in drawn)
        out.append({"ms": 1e3 * float(log["t"][k] - log["t"][i0]), "abs_kappa": float(abs(log["kappa"][k])),
                    "da": da, "lsb_10ms": 0.5 * da * 0.01 ** 2 / LSB, "lsb_20ms": 0.5 * da * 0.02 ** 2 / LSB,
                    "da_param_max": err})
    return out


# --- experiment 6's scenarios -------------------------------------------------------------------
def run(montecarlo_samples: int = 0, mc_scenario: Path | None = None, **settings: Any) -> dict[str, Any]:
    """Every experiment-6 case (estimator on, as in its table; settings: its [estimator]
    overrides) and the first Monte Carlo draws of nominal crossings (experiment 4's model errors,
    on mc_scenario, default experiment 6's): the ideal detectors after each band passage."""
    from . import failed_crossings as fc
    from .log import FAULT_FAILED_CROSSING
    from .master import plant_params, simulate
    rows = []
    for case in fc.CASES:
        hits = np.flatnonzero(simulate(fc.case_scenario(case, True, **settings)).log["fault_code"]
                              == FAULT_FAILED_CROSSING)
        # the data: the same run with an estimator that never decides, identical up to the
        # estimator's decision and, after it, not stopped by it (its law: the simplified model)
        s = fc.case_scenario(case, True, **{**settings, "decide_llr": NEVER_DECIDES})
        log = simulate(s).log
        plant = plant_params(s)
        r = analyse(log, plant, controller_params(plant, s.model_error), REFERENCE_BAND)
        if r["in_band"] and np.any(log["mode_est"][r["exit_index"]:r["exit_index"] + HORIZON] != 0):
            raise RuntimeError(f"{case.cause} / {case.version}: the estimator with decide_llr = "
                               f"{NEVER_DECIDES:g} decided: the bound's run is not the undecided one")
        r.update({"cause": case.cause, "version": case.version, "failed": fc.truth(log)["failed"],
                  "estimator_ms": (1e3 * float(log["t"][hits[0]] - r["t_exit"])
                                   if len(hits) and r["in_band"] else None)})
        rows.append(r)
    mc = []
    s0 = fc.sc.load(mc_scenario or fc.MC_SCENARIO)
    ranges = {k: s0.montecarlo[k] for k in SCALES}
    for i in range(montecarlo_samples):
        s = s0.with_model_error(draw(ranges, s0.montecarlo["seed"], i))
        log = simulate(s).log
        plant = plant_params(s)
        r = analyse(log, plant, controller_params(plant, s.model_error), REFERENCE_BAND, with_signal=False)
        mc.append({"sample": i, "in_band": r["in_band"], "true_mode": r.get("true_mode"),
                   "starts": {sn: {n: {k: d[k] for k in ("decision_ms", "decided_right", "wrong_llr_max",
                                                          "true_rms_lsb")}
                                   for n, d in st["detectors"].items()}
                              for sn, st in r.get("starts", {}).items()}})
    return {"lsb_rad": LSB, "sigma_q_rad": SIGMA_Q, "decide_llr": DECIDE_LLR, "horizon": HORIZON,
            "band": REFERENCE_BAND, "cases": rows, "montecarlo": mc}


def plot(result: dict[str, Any], path: Path) -> None:
    """LLR toward the true mode per scenario that passes the band, per detector, accumulated from
    the band exit (solid) and from |kappa| = 0.1 (dashed), with the decision threshold, the
    estimator's fault 12 and the 20 ms goal."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [r for r in result["cases"] if r["in_band"]]
    fig, axes = plt.subplots(len(rows), 1, figsize=(8, 2.7 * len(rows)), sharex=True, squeeze=False)
    for ax, r in zip(axes[:, 0], rows):
        for sname, ls in (("band exit", "-"), ("abs(kappa) = 0.1", "--")):
            st = r["starts"].get(sname)
            if st is None:
                continue
            for i, name in enumerate(DETECTORS):
                ax.plot(st["ms"], st["detectors"][name]["llr_true"], f"C{i}", ls=ls,
                        label=f"{name}, from {sname}")
        for v in (DECIDE_LLR, -DECIDE_LLR):
            ax.axhline(v, color="k", ls=":", lw=0.8)
        if r["estimator_ms"] is not None:
            ax.axvline(r["estimator_ms"], color="r", lw=1, label="estimator's fault 12")
        ax.axvline(0, color="0.5", lw=0.8)
        ax.axvline(20, color="0.5", ls="--", lw=0.8, label="goal: 20 ms")
        ax.set_yscale("symlog", linthresh=10)
        ax.set_ylim(-1e3, 1e6)
        ax.set_ylabel("LLR toward true mode")
        ax.set_title(f"{r['cause']}: {r['version']} (true mode {r['true_mode']:+d})", fontsize=9)
    axes[0, 0].plot([], [], "r", lw=1, label="estimator's fault 12 (where it trips)")
    axes[0, 0].legend(fontsize=6, loc="upper left", ncol=2)
    axes[-1, 0].set_xlabel(f"ms after the true pose leaves |kappa| < {result['band']:g} "
                           "(solid: accumulated from there, dashed: from |kappa| = 0.1)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def summary(result: dict[str, Any]) -> dict[str, Any]:
    """The figures the README quotes (docs/figures/figures.json)."""
    keep = ("decision_ms", "abs_kappa_at_decision", "decided_right", "wrong_llr_max", "true_rms_lsb",
            "wrong_rms_lsb")
    cases = []
    for r in result["cases"]:
        row = {"cause": r["cause"], "version": r["version"], "failed": r["failed"],
               "in_band": r["in_band"], "min_abs_kappa": r["min_abs_kappa"]}
        if r["in_band"]:
            row.update({"estimator_ms": r["estimator_ms"], "true_mode": r["true_mode"],
                        "scales_calibrated": r["scales_calibrated"], "scales_true": r["scales_true"],
                        "starts": {sn: {"start_ms": st["start_ms"], "start_abs_kappa": st["start_abs_kappa"],
                                        **{n: {k: d[k] for k in keep} for n, d in st["detectors"].items()}}
                                   for sn, st in r["starts"].items()},
                        "signal": [g for g in r["signal"] if round(g["ms"]) in (0, 10, 20, 30, 40)]})
        cases.append(row)
    mc = [m for m in result["montecarlo"] if m["in_band"]]
    starts = sorted({sn for m in mc for sn in m["starts"]})
    return {"band": result["band"], "decide_llr": result["decide_llr"], "cases": cases, "montecarlo": {
        "samples": len(result["montecarlo"]), "in_band": len(mc), "by_start": {sn: {n: {
            "wrong": sum(1 for m in mc if sn in m["starts"] and m["starts"][sn][n]["decided_right"] is False),
            "undecided": sum(1 for m in mc if sn in m["starts"] and m["starts"][sn][n]["decided_right"] is None),
            "decision_ms_max": max((m["starts"][sn][n]["decision_ms"] for m in mc if sn in m["starts"]
                                    and m["starts"][sn][n]["decision_ms"] is not None), default=None),
            "wrong_llr_max": max((m["starts"][sn][n]["wrong_llr_max"] for m in mc if sn in m["starts"]),
                                 default=None)}
            for n in DETECTORS} for sn in starts}}}


def _ms(d: dict[str, Any]) -> str:
    if d["decision_ms"] is None:
        return "-"
    k = f" (abs(kappa) {d['abs_kappa_at_decision']:.2f})"
    return f"{d['decision_ms']:.0f}{k}" if d["decided_right"] else f"**wrong** at {d['decision_ms']:.0f}{k}"


START_ORDER = ("band exit", *(f"abs(kappa) = {lv:g}" for lv in reversed(START_KAPPA)))


def _in_order(starts: dict[str, Any]) -> list[tuple[str, Any]]:
    """The starts from the band exit inward (figures.json sorts its keys)."""
    return [(sn, starts[sn]) for sn in START_ORDER if sn in starts]


def render(f: dict[str, Any]) -> str:
    """The bound as markdown (the report's section and controller/README.md's generated block)."""
    band = f["band"]
    head = ("| cause | version | accumulated from (ms, abs(kappa)) | " + " | ".join(DETECTORS) +
            " | estimator's fault 12 |")
    lines = [f"Ideal sequential test (log-LR >= ln(1e4) = {f['decide_llr']:.2f}), decision in ms after the "
             f"true pose leaves abs(kappa) < {band:g} (negative: before), abs(kappa) there:", "", head,
             "|" + "---|" * (len(DETECTORS) + 4)]
    for c in f["cases"]:
        if not c["in_band"]:
            continue
        for sn, st in _in_order(c["starts"]):
            est = "-" if c["estimator_ms"] is None else f"{c['estimator_ms']:.0f}"
            lines.append(f"| {c['cause']} | {c['version']} | {sn} ({st['start_ms']:.0f}, "
                         f"{st['start_abs_kappa']:.2f}) | " + " | ".join(_ms(st[n]) for n in DETECTORS) +
                         f" | {est} |")
    for c in f["cases"]:
        if not (c["in_band"] and c["failed"]):
            continue
        ex, inner = c["starts"]["band exit"], c["starts"].get("abs(kappa) = 0.1")
        reach = "out of reach" if (ex["exact model"]["decision_ms"] or math.inf) > 20 else "within reach"
        def at(d: dict[str, Any]) -> str:
            return "never" if d["decision_ms"] is None else f"{d['decision_ms']:.0f} ms"
        lines += ["", f"{c['cause']}, {c['version']}: accumulated from the band exit alone, a test that "
                  f"does not know the state there decides at the earliest {at(ex['exact model'])} "
                  f"after it with the exact model ({at(ex['calibrated model'])} calibrated), one that "
                  f"knows it (oracle) at {at(ex['oracle'])}: 20 ms is {reach} for a detector that "
                  "ignores the band's samples."
                  + ("" if inner is None else f" Accumulated from abs(kappa) = 0.1 inside the band: "
                     f"{at(inner['calibrated model'])} (calibrated model).")
                  + ("" if c["estimator_ms"] is None else f" The estimator's fault 12: {c['estimator_ms']:.0f} ms.")]
    out = [c for c in f["cases"] if not c["in_band"]]
    lines += ["", "Not through the band before their first fault (mode certain, min abs(kappa)): " +
              "; ".join(f"{c['cause']}, {c['version']} ({c['min_abs_kappa']:.3f})" for c in out) + "."]
    for c in f["cases"]:
        if not (c["in_band"] and c["failed"]):
            continue
        lines += ["", f"Distinguishing signal, {c['cause']}, {c['version']} (exact model; parameter error: "
                  "the largest error of the true hypothesis' acceleration over 50 of experiment 4's "
                  "draws, inertias and payload +-30 %, friction +-50 %):", "",
                  "| ms after the band exit | abs(kappa) | modes' acceleration difference da (rad/s²) | "
                  "0.5 da (10 ms)² (LSB) | 0.5 da (20 ms)² (LSB) | parameter error of the acceleration (rad/s²) |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {g['ms']:.0f} | {g['abs_kappa']:.3f} | {g['da']:.2f} | {g['lsb_10ms']:.2f} | "
                  f"{g['lsb_20ms']:.2f} | {g['da_param_max']:.2f} |" for g in c["signal"]]
        lines += ["", f"Model scales (inertia, payload, friction) relative to the controller's model: "
                  f"calibrated before the band {', '.join(f'{v:+.3f}' for v in c['scales_calibrated'])}, "
                  f"true {', '.join(f'{v:+.3f}' for v in c['scales_true'])}."]
    mc = f["montecarlo"]
    if mc["samples"]:
        lines += ["", f"False-alarm side, {mc['in_band']} of the first {mc['samples']} Monte Carlo crossings "
                  "through the band (experiment 4's draws): wrong decisions / undecided / latest decision (ms):",
                  "", "| accumulated from | " + " | ".join(DETECTORS) + " |", "|" + "---|" * (len(DETECTORS) + 1)]
        for sn, by in _in_order(mc["by_start"]):
            lines.append(f"| {sn} | " + " | ".join(
                f"{d['wrong']} / {d['undecided']} / " + ("-" if d["decision_ms_max"] is None else
                                                         f"{d['decision_ms_max']:.0f}")
                for d in (by[n] for n in DETECTORS)) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m co_sim.mode_detectability", description=__doc__)
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--montecarlo-samples", type=int, default=0)
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    result = run(a.montecarlo_samples)
    plot(result, a.out / "mode_detectability.png")
    (a.out / "mode_detectability.json").write_text(json.dumps(summary(result), indent=2) + "\n")
    print(f"wrote {a.out / 'mode_detectability.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
