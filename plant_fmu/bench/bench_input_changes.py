"""Torques that change at every 1 ms communication step (the 1 kHz controller case): speed
and accuracy of the plant's integrators, side by side in one invocation.

Scenarios (2 s, 1 ms step, from the free-crossing start, friction on or off as given):
  sine  -- a smooth sinusoid sampled and held (open loop; passes Type 2 singularities)
  pd    -- a PD law on the plant's own output (closed loop, a tracking controller)
Runs: each solver.method at the given tolerance, against two references with the same
piecewise-constant inputs (for `pd`: the same control law, closed loop): IDA at rtol 1e-11,
and, independent of it, Dormand-Prince at rtol 1e-13 with steps <= 0.1 ms ("fine").
Speed: wall time of the fmpy low-level loop (FMU2Slave: setReal, doStep, getReal), best of
--repeat runs, interleaved so that load affects all runs alike.

    .venv/bin/python plant_fmu/bench/bench_input_changes.py [--build build] [--out FILE]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from plant_fmu.tests.conftest import FREE_CROSSING, make_plant  # noqa: E402

STOP, H = 2.0, 1e-3
OUT = ["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa", "constraint.residual"]
METHODS = {"ida": 1, "dopri5": 2, "rk4": 3}


def sine_law(t: float, _y: np.ndarray) -> tuple[float, float]:
    """A smooth command, sampled and held: changes at every step."""
    return 0.01 * np.sin(20.0 * t), -0.01 * np.cos(30.0 * t)


def pd_law(q_start: np.ndarray) -> Callable[[float, np.ndarray], tuple[float, float]]:
    """PD tracking of q_start + 0.3 (sin(6 t + i) - sin(i)) on the measured q, qd."""
    def law(t: float, y: np.ndarray) -> tuple[float, float]:
        ref = q_start + 0.3 * (np.sin(6.0 * t + np.arange(2)) - np.sin(np.arange(2)))
        tau = 0.5 * (ref - y[:2]) - 0.025 * y[2:4]
        return float(tau[0]), float(tau[1])
    return law


def closed_loop(fmu_dir: Path, params: dict, law_name: str) -> tuple[float, np.ndarray, int]:
    """One 2 s run through the low-level fmpy API; returns wall time, outputs, solver steps."""
    p = make_plant(fmu_dir, 2)
    p.init(params)
    y = p.get_many(OUT)
    law = sine_law if law_name == "sine" else pd_law(y[:2].copy())
    vr_tau, vr_out = [p.vr["tau[1]"], p.vr["tau[2]"]], [p.vr[n] for n in OUT]
    n = int(round(STOP / H))
    out = np.empty((n + 1, len(OUT)))
    out[0] = y
    fmu = p.fmu
    t0 = time.perf_counter()
    for k in range(n):  # what a master does at every communication point
        fmu.setReal(vr_tau, list(law(k * H, y)))
        fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        y = np.array(fmu.getReal(vr_out))
        out[k + 1] = y
    wall = time.perf_counter() - t0
    steps = int(p.get("solver.nSteps"))
    p.free()
    return wall, out, steps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", type=Path, default=ROOT / "build")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "plant" / "bench_input_changes.json")
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--friction", action="store_true", help="keep the default friction (else off)")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    from fmpy import extract
    fmu_dir = Path(extract(str(a.build / "fmu" / "FiveBar.fmu")))
    base = dict(FREE_CROSSING)
    if a.friction:
        base = {k: v for k, v in base.items() if not k.startswith("friction")}
    res: dict = {"stop_s": STOP, "step_s": H, "rtol": a.rtol, "friction": a.friction}
    for law in ("sine", "pd"):
        _, ref, _ = closed_loop(fmu_dir, {**base, "solver.method": 1, "solver.rtol": 1e-11,
                                          "solver.atol": 1e-13}, law)
        _, fine, _ = closed_loop(fmu_dir, {**base, "solver.method": 2, "solver.rtol": 1e-13,
                                           "solver.atol": 1e-15, "solver.maxStep": 1e-4}, law)
        res[f"{law}_reference_ida_rtol1e-11_vs_fine_rad"] = float(np.max(np.abs(ref[:, :2] - fine[:, :2])))
        runs = {name: {**base, "solver.method": m, "solver.rtol": a.rtol, "solver.atol": a.rtol * 1e-2}
                for name, m in METHODS.items()}
        runs["dopri5_rtol1e-11"] = {**base, "solver.method": 2, "solver.rtol": 1e-11, "solver.atol": 1e-13}
        best = {k: np.inf for k in runs}
        for _ in range(a.repeat):  # interleaved: the machine is shared
            for name, params in runs.items():
                wall, out, steps = closed_loop(fmu_dir, params, law)
                best[name] = min(best[name], wall)
                res[f"{law}_{name}"] = {
                    "solver_steps": steps,
                    "max_joint_error_rad": float(np.max(np.abs(out[:, :2] - ref[:, :2]))),
                    "max_velocity_error_rad_s": float(np.max(np.abs(out[:, 2:4] - ref[:, 2:4]))),
                    "max_joint_error_vs_fine_rad": float(np.max(np.abs(out[:, :2] - fine[:, :2]))),
                    "max_constraint_residual_m": float(np.max(out[:, 5])),
                }
        for name in runs:
            res[f"{law}_{name}"].update(wall_s=best[name], realtime_factor=STOP / best[name])
        res[f"{law}_kappa_range_reference"] = [float(ref[:, 4].min()), float(ref[:, 4].max())]
        res[f"{law}_speedup_dopri5_vs_ida"] = best["ida"] / best["dopri5"]
        res[f"{law}_speedup_rk4_vs_dopri5"] = best["dopri5"] / best["rk4"]
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
