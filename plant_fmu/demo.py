"""demo-plant: the FiveBar FMU passing through a Type 2 singularity, free and torque-driven.

    .venv/bin/python plant_fmu/demo.py [--fmu build/fmu/FiveBar.fmu] [--out results/plant]

Writes free_crossing.png, torque_crossing.png (kappa, joint angles, energy, loop-closure
residual, the end-effector path with the robot drawn before, at and after the crossing)
and the time series as CSV.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import fivebar_params  # noqa: E402

OUT = ["q[1]", "q[2]", "qd[1]", "qd[2]", "phi[1]", "phi[2]", "ee.x", "ee.y", "kappa",
       "constraint.residual", "constraint.residualSolver", "energy.kinetic", "energy.potential", "energy.total",
       "elbow1.x", "elbow1.y", "elbow2.x", "elbow2.y", "tauApplied[1]", "tauApplied[2]"]

SCENARIOS = {
    "free_crossing": ("Free coasting through kappa = 0 (no torque, no friction)",
                      {"qd0[1]": 1.0, "qd0[2]": -1.0, "friction.fv": 0.0, "friction.fc": 0.0}, None,
                      2.0),
    "torque_crossing": ("Torque-driven from rest: tau = (0.02, -0.02) N.m, reference friction",
                        {}, (0.02, -0.02), 1.0),
}


def simulate(fmu: Path, params: dict, tau: tuple[float, float] | None, stop: float) -> np.ndarray:
    inp = None
    if tau is not None:
        inp = np.array([(0.0, *tau, 0.0, 0.0), (stop, *tau, 0.0, 0.0)],  # no external force
                       dtype=[("time", float), ("tau[1]", float), ("tau[2]", float),
                              ("fext.x", float), ("fext.y", float)])
    return simulate_fmu(str(fmu), stop_time=stop, output_interval=1e-3, start_values=params,
                        input=inp, output=OUT)


def plot(res: np.ndarray, title: str, path: Path) -> None:
    t, kappa = res["time"], res["kappa"]
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5))
    fig.suptitle(f"FiveBar FMU: {title}")
    cross = np.flatnonzero(np.diff(np.sign(kappa)) != 0)
    for a in ax.flat[:5]:
        for c in cross:
            a.axvline(t[c], color="0.8", lw=0.8)
    ax[0, 0].plot(t, kappa)
    ax[0, 0].axhline(0, color="k", lw=0.5)
    ax[0, 0].set(title="kappa = sin(phi2 - phi1) (sign = assembly mode)", xlabel="t [s]")
    ax[0, 1].plot(t, res["q[1]"], label="q1")
    ax[0, 1].plot(t, res["q[2]"], label="q2")
    ax[0, 1].set(title="actuated joints", xlabel="t [s]", ylabel="rad")
    ax[0, 1].legend()
    E = res["energy.total"]
    ax[0, 2].plot(t, res["energy.kinetic"], label="kinetic")
    ax[0, 2].plot(t, E, label="total")
    ax[0, 2].set(title=f"energy (total drift {np.ptp(E) / max(abs(E[0]), 1e-300):.1e} relative)"
                 if "no friction" in title else "energy (friction dissipates, torque works)",
                 xlabel="t [s]", ylabel="J")
    ax[0, 2].legend()
    ax[1, 0].semilogy(t, np.maximum(res["constraint.residualSolver"], 1e-18), label="integrator's solution")
    ax[1, 0].semilogy(t, np.maximum(res["constraint.residual"], 1e-18), label="reported (projected)")
    ax[1, 0].set(title="loop-closure residual |Phi(p)|", xlabel="t [s]", ylabel="m")
    ax[1, 0].legend()
    ax[1, 1].plot(t, res["tauApplied[1]"], label="tau1 applied")
    ax[1, 1].plot(t, res["tauApplied[2]"], label="tau2 applied")
    ax[1, 1].set(title="applied torques", xlabel="t [s]", ylabel="N.m")
    ax[1, 1].legend()
    a = ax[1, 2]
    a.plot(res["ee.x"], res["ee.y"], color="0.6", lw=1, label="path of C")
    par = fivebar_params.load()
    picks = [0] + ([cross[0], min(cross[0] + 150, len(t) - 1)] if len(cross) else [len(t) - 1])
    for k, color in zip(picks, ["tab:blue", "tab:red", "tab:green"]):
        xs = [-par.d / 2, res["elbow1.x"][k], res["ee.x"][k], res["elbow2.x"][k], par.d / 2]
        ys = [0, res["elbow1.y"][k], res["ee.y"][k], res["elbow2.y"][k], 0]
        a.plot(xs, ys, "-o", color=color, ms=3, label=f"t = {t[k]:.3f} s, kappa = {kappa[k]:+.2f}")
    a.set(title="robot (A1, B1, C, B2, A2)", xlabel="x [m]", ylabel="y [m]", aspect="equal")
    a.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", type=Path, default=ROOT / "build" / "fmu" / "FiveBar.fmu")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "plant")
    a = ap.parse_args()
    if not a.fmu.exists():
        print(f"demo-plant: {a.fmu} does not exist (run make build)", file=sys.stderr)
        return 2
    a.out.mkdir(parents=True, exist_ok=True)
    for name, (title, params, tau, stop) in SCENARIOS.items():
        res = simulate(a.fmu, params, tau, stop)
        kappa = res["kappa"]
        n_cross = int(np.count_nonzero(np.diff(np.sign(kappa)) != 0))
        plot(res, title, a.out / f"{name}.png")
        np.savetxt(a.out / f"{name}.csv", np.column_stack([res[n] for n in res.dtype.names]),
                   delimiter=",", header=",".join(res.dtype.names), comments="")
        print(f"{name}: {n_cross} crossing(s) of kappa = 0, max loop residual "
              f"{res['constraint.residualSolver'].max():.2e} m (integrator), "
              f"{res['constraint.residual'].max():.2e} m (reported) -> {a.out / (name + '.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
