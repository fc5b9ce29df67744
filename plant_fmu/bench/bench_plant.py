"""bench-plant: speed of the FiveBar plant FMU, with MuJoCo beside it on the same robot.

Scenario: the free (coasting) crossing of a Type 2 singularity, 2 s at a 1 ms
communication step, no friction, zero torque (FMU and MuJoCo alike), plus co-simulation-like
runs whose torque changes at every step (a sampled sinusoid, a PD law on the plant's output),
each with the three integrators (solver.method 1 = IDA, 2 = Dormand-Prince, 3 = RK4, the
default) side by side; the accuracy under changing torques is in bench_input_changes.py (run
from here too). Printed last: the headline (default solver, torque changing at every step, from
C) beside MuJoCo's Euler C loop of the same invocation, run alternately with it, as a ratio. Every wall-clock figure has
its instruction count per communication step beside it (callgrind: the marginal cost of 500
more steps, so start-up is not in it; repeatable on a loaded machine, wall clock is not).

    .venv/bin/python plant_fmu/bench/bench_plant.py [--build build] [--out results/plant/bench.json]
    .venv/bin/python plant_fmu/bench/bench_plant.py --baseline OTHER/FiveBar.so --out FILE
        (only: this build against another binary, side by side: the FMU's default solver and
        solver.method 2)
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import fivebar_params  # noqa: E402
from plant_fmu.tests.conftest import FREE_CROSSING, make_plant, run  # noqa: E402

STOP, H = 2.0, 1e-3
METHODS = (("ida", "1"), ("dopri5", "2"), ("rk4", "3"))


def c_driver(build: Path, *args: str, so: Path | None = None) -> dict[str, str]:
    out = subprocess.run([str(build / "plant_fmu" / "fivebar_fmu_driver"),
                          str(so or build / "fmu" / "FiveBar_fmi2" / "FiveBar.so"), *args],
                         capture_output=True, text=True, check=True).stdout
    return dict(re.findall(r"(\w+)=(\S+)", out))


def instructions(build: Path, *args: str, so: Path | None = None) -> float | None:
    """Instructions per communication step of the C driver under callgrind: the difference
    between 1000 and 500 steps, over 500 (start-up and instantiation cancel out). A
    load-independent cost figure."""
    import shutil
    import tempfile
    if not shutil.which("valgrind"):
        return None
    counts = []
    for stop in ("0.5", "1.0"):
        with tempfile.TemporaryDirectory() as d:
            out = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={d}/cg.out",
                                  str(build / "plant_fmu" / "fivebar_fmu_driver"),
                                  str(so or build / "fmu" / "FiveBar_fmi2" / "FiveBar.so"), "repeat=1",
                                  *args, f"stop={stop}"],
                                 capture_output=True, text=True, check=True).stderr
        m = re.search(r"I\s+refs:\s+([\d,]+)", out)
        if not m:
            return None
        counts.append(int(m.group(1).replace(",", "")))
    return (counts[1] - counts[0]) / 500


def compare_with(build: Path, baseline: Path, rounds: int = 10) -> dict:
    """This build against another FMI 2 FiveBar.so (e.g. a copy of the previous build) in the
    C driver, the FMU's default solver (method=0) and solver.method 2: rounds interleaved (the
    machine is shared), best us/step of each, and instructions per step (callgrind)."""
    current = build / "fmu" / "FiveBar_fmi2" / "FiveBar.so"
    cases = {"free": [], "torque_changing_every_step": ["vary=0.01"],
             "pd_closed_loop": ["pd=0.5", "qd1=0", "qd2=0"]}
    res: dict = {"baseline": str(baseline)}
    for method in ("0", "2"):
        for case, args in cases.items():
            best = {"baseline": np.inf, "current": np.inf}
            for _ in range(rounds):
                for tag, so in (("baseline", baseline), ("current", current)):
                    r = c_driver(build, f"method={method}", "rtol=1e-8", *args, "repeat=3", so=so)
                    best[tag] = min(best[tag], float(r["us_per_comm_step"]))
            row = {f"{tag}_us_per_step": v for tag, v in best.items()}
            row["wall_ratio_current_over_baseline"] = best["current"] / best["baseline"]
            for tag, so in (("baseline", baseline), ("current", current)):
                row[f"{tag}_instructions_per_step"] = instructions(build, f"method={method}", "rtol=1e-8",
                                                                   *args, so=so)
            if row["baseline_instructions_per_step"] and row["current_instructions_per_step"]:
                row["instruction_ratio_current_over_baseline"] = (row["current_instructions_per_step"]
                                                                  / row["baseline_instructions_per_step"])
            res[f"{'default' if method == '0' else 'dopri5'}_{case}"] = row
    return res


def residual_cost(build: Path) -> dict[str, str]:
    out = subprocess.run([str(build / "plant_fmu" / "fivebar_residual_bench")], capture_output=True,
                         text=True, check=True).stdout
    return dict(re.findall(r"(\w+)=([\d.]+)", out))


def fmpy_loop(fmu_dir: Path, rtol: float, method: int, tau=None, repeat: int = 3) -> tuple[float, np.ndarray]:  # noqa: ANN001
    """Low-level FMU2Slave master loop (set tau, doStep, get outputs); best wall time."""
    best, out = np.inf, None
    for _ in range(repeat):
        p = make_plant(fmu_dir, 2)
        p.init({**FREE_CROSSING, "solver.rtol": rtol, "solver.atol": rtol * 1e-2, "solver.method": method})
        t0 = time.perf_counter()
        _, o = run(p, STOP, H, ["qTrue[1]", "qTrue[2]", "kappa"],
                   tau=tau if tau is not None else (lambda t: (0.0, 0.0)))
        best = min(best, time.perf_counter() - t0)
        out = o
        p.free()
    return best, out


def mjcf(par: fivebar_params.Params, integrator: str) -> str:
    """The five-bar in MuJoCo: two serial legs, closed by a `connect` equality at C."""
    tiny = 1e-10  # MuJoCo needs positive inertia; a point mass has none
    leg = """
    <body name="prox{i}" pos="{x} 0 0">
      <joint name="q{i}" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{m1}" diaginertia="{I1} {I1} {I1}"/>
      <body name="dist{i}" pos="{l1} 0 0">
        <joint name="r{i}" type="hinge" axis="0 0 1"/>
        <inertial pos="{s2} 0 0" mass="{m2}" diaginertia="{I2} {I2} {I2}"/>
        <site name="end{i}" pos="{l2} 0 0"/>
        {payload}
      </body>
    </body>"""
    payload = (f'<body name="payload" pos="{par.l2} 0 0"><inertial pos="0 0 0" mass="{par.mp}" '
               f'diaginertia="{tiny} {tiny} {tiny}"/></body>')
    legs = "".join(leg.format(i=i, x=x, m1=par.m1, I1=par.I1, l1=par.l1, l2=par.l2, s2=par.s2, m2=par.m2,
                              I2=par.I2, payload=payload if i == 1 else "")
                   for i, x in ((1, -par.d / 2), (2, par.d / 2)))
    return f"""<mujoco model="fivebar">
  <option timestep="{H}" gravity="0 0 0" integrator="{integrator}"/>
  <worldbody>{legs}
  </worldbody>
  <equality>
    <connect site1="end1" site2="end2" solref="0.002 1"/>
  </equality>
</mujoco>"""


def mujoco_run(par: fivebar_params.Params, p0: np.ndarray, v0: np.ndarray, integrator: str) -> dict:
    import mujoco
    m = mujoco.MjModel.from_xml_string(mjcf(par, integrator))
    d = mujoco.MjData(m)
    n = int(round(STOP / H))

    def reset() -> None:
        mujoco.mj_resetData(m, d)
        # qpos = (q1, phi1 - q1, q2, phi2 - q2), the distal joints are relative
        d.qpos[:] = [p0[0], p0[2] - p0[0], p0[1], p0[3] - p0[1]]
        d.qvel[:] = [v0[0], v0[2] - v0[0], v0[1], v0[3] - v0[1]]
        mujoco.mj_forward(m, d)

    wall_py = wall_c = np.inf
    for _ in range(3):  # best of 3, as for the FMU
        reset()
        q = np.empty((n + 1, 2))
        q[0] = d.qpos[[0, 2]]
        t0 = time.perf_counter()
        for k in range(n):  # python loop, one mj_step per communication step (as a master would)
            mujoco.mj_step(m, d)
            q[k + 1] = d.qpos[[0, 2]]
        wall_py = min(wall_py, time.perf_counter() - t0)
        reset()
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)  # the same steps inside MuJoCo's C loop
        wall_c = min(wall_c, time.perf_counter() - t0)
    ends = [d.xpos[m.body(b).id] + d.xmat[m.body(b).id].reshape(3, 3) @ [par.l2, 0, 0]
            for b in ("dist1", "dist2")]
    return {"wall_python_loop_s": wall_py, "rtf_python_loop": STOP / wall_py, "wall_c_loop_s": wall_c,
            "rtf_c_loop": STOP / wall_c, "q": q,
            "final_closure_m": float(np.linalg.norm(ends[0] - ends[1]))}


MJ_STEPS = """import sys, mujoco
m = mujoco.MjModel.from_xml_string(sys.stdin.read())
d = mujoco.MjData(m)
p0, v0 = [float(x) for x in sys.argv[2].split(",")], [float(x) for x in sys.argv[3].split(",")]
d.qpos[:] = [p0[0], p0[2] - p0[0], p0[1], p0[3] - p0[1]]
d.qvel[:] = [v0[0], v0[2] - v0[0], v0[1], v0[3] - v0[1]]
mujoco.mj_forward(m, d)
mujoco.mj_step(m, d, nstep=int(sys.argv[1]))
"""


def mujoco_instructions(par: fivebar_params.Params, p0: np.ndarray, v0: np.ndarray) -> float | None:
    """Instructions per step of MuJoCo's Euler C loop on the same start (callgrind, marginal:
    20001 against 1 step, over 20000; the Python start-up cancels out, to ~1.5 M instructions
    with a fixed hash seed)."""
    import os
    import shutil
    if not shutil.which("valgrind"):
        return None
    counts = []
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    for n in ("1", "20001"):
        out = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
                              "-c", MJ_STEPS, n, ",".join(map(repr, map(float, p0))),
                              ",".join(map(repr, map(float, v0)))],
                             input=mjcf(par, "Euler"), capture_output=True, text=True, check=True,
                             env=env).stderr
        counts.append(int(re.search(r"I\s+refs:\s+([\d,]+)", out).group(1).replace(",", "")))
    return (counts[1] - counts[0]) / 20000


def interleaved_headline(build: Path, par: fivebar_params.Params, p0: np.ndarray, v0: np.ndarray,
                         rounds: int = 15) -> dict:
    """The default solver with the torque changing at every step (C driver) and MuJoCo's Euler
    C loop (mj_step, nstep = 2000) alternately, `rounds` times; best of each. On a shared
    machine the load changes within seconds: only interleaved runs make a fair ratio."""
    import mujoco
    m = mujoco.MjModel.from_xml_string(mjcf(par, "Euler"))
    d = mujoco.MjData(m)
    n = int(round(STOP / H))
    best_ours, best_mj = np.inf, np.inf
    for _ in range(rounds):
        r = c_driver(build, "method=0", "rtol=1e-8", "vary=0.01", "repeat=3")
        best_ours = min(best_ours, float(r["wall"]))
        mujoco.mj_resetData(m, d)
        d.qpos[:] = [p0[0], p0[2] - p0[0], p0[1], p0[3] - p0[1]]
        d.qvel[:] = [v0[0], v0[2] - v0[0], v0[1], v0[3] - v0[1]]
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        best_mj = min(best_mj, time.perf_counter() - t0)
    ours_i = instructions(build, "method=0", "rtol=1e-8", "vary=0.01")
    mj_i = mujoco_instructions(par, p0, v0)
    return {"rounds": rounds, "default_solver_torque_changing_rtf": STOP / best_ours,
            "mujoco_euler_c_loop_rtf": STOP / best_mj, "ratio": best_mj / best_ours,
            "default_solver_instructions_per_step": ours_i, "mujoco_euler_instructions_per_step": mj_i,
            "instruction_ratio": mj_i / ours_i if ours_i and mj_i else None}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", type=Path, default=ROOT / "build")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "plant" / "bench.json")
    ap.add_argument("--baseline", type=Path, help="another FMI 2 FiveBar.so: compare solver.method 2 "
                    "with it (C driver, interleaved) and stop")
    a = ap.parse_args()
    if a.baseline:
        res = compare_with(a.build, a.baseline)
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(json.dumps(res, indent=2))
        print(json.dumps(res, indent=2))
        return 0
    from fmpy import extract
    fmu_dir = Path(extract(str(a.build / "fmu" / "FiveBar.fmu")))
    res: dict = {"scenario": "free crossing, 2 s, 1 ms communication step, zero torque, no friction"}

    # best of 10 runs each (the machine is shared: the best run is the least disturbed one);
    # both integrators in the same invocation, one after the other
    for name, m in METHODS:
        meth = f"method={m}"
        res[f"c_driver_{name}_rtol1e-8"] = c_driver(a.build, meth, "rtol=1e-8", "repeat=10")
        res[f"c_driver_{name}_rtol1e-6"] = c_driver(a.build, meth, "rtol=1e-6", "repeat=10")
        res[f"c_driver_{name}_rtol1e-8_torque_changing_every_step"] = c_driver(
            a.build, meth, "rtol=1e-8", "vary=0.01", "repeat=10")
        res[f"c_driver_{name}_rtol1e-8_pd_closed_loop"] = c_driver(
            a.build, meth, "rtol=1e-8", "pd=0.5", "qd1=0", "qd2=0", "repeat=10")
    res["residual_cost"] = residual_cost(a.build)
    counts = {}
    for name, m in METHODS:
        counts[f"free_{name}_rtol1e-8"] = instructions(a.build, f"method={m}", "rtol=1e-8")
        counts[f"torque_changing_{name}_rtol1e-8"] = instructions(a.build, f"method={m}", "rtol=1e-8",
                                                                  "vary=0.01")
    res["instructions_per_comm_step"] = counts
    fmu_q = {}
    for name, m in METHODS:
        wall, fmu_q[name] = fmpy_loop(fmu_dir, 1e-8, int(m), repeat=5)
        res[f"fmpy_low_level_loop_{name}_rtol1e-8"] = {"wall_s": wall, "realtime_factor": STOP / wall}
    # reference for joint errors: the FMU at rtol 1e-11
    p = make_plant(fmu_dir, 2)
    p.init({**FREE_CROSSING, "solver.rtol": 1e-11, "solver.atol": 1e-13, "solver.method": 1})
    p0 = p.get_many(["qTrue[1]", "qTrue[2]", "phi[1]", "phi[2]"])
    v0 = p.get_many(["qd[1]", "qd[2]", "phid[1]", "phid[2]"])
    _, ref = run(p, STOP, H, ["qTrue[1]", "qTrue[2]", "kappa"])
    p.free()
    for name, q in fmu_q.items():
        res[f"fmu_{name}_rtol1e-8_max_joint_error_rad"] = float(np.max(np.abs(q[:, :2] - ref[:, :2])))
    res["kappa_range_reference"] = [float(ref[:, 2].min()), float(ref[:, 2].max())]
    try:
        import mujoco
        res["mujoco_version"] = mujoco.__version__
        res["interleaved_default_vs_mujoco_euler"] = interleaved_headline(a.build, fivebar_params.load(), p0, v0)
        for integ in ("Euler", "implicitfast", "RK4"):
            mj = mujoco_run(fivebar_params.load(), p0, v0, integ)
            key = f"mujoco_{integ}_1ms"
            res[key] = {k: v for k, v in mj.items() if k != "q"}
            res[key]["max_joint_error_rad"] = float(np.max(np.abs(mj["q"] - ref[:, :2])))
    except ImportError as e:
        res["mujoco"] = f"not available: {e}"
    # torques changing at every step: speed through fmpy and accuracy against references
    import bench_input_changes as bic
    changing = a.out.with_name("bench_input_changes.json")
    sys.argv = [sys.argv[0], "--build", str(a.build), "--out", str(changing)]
    bic.main()
    res["torque_changing_every_step"] = json.loads(changing.read_text())
    res["headline"] = headline(res)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))
    print("\n".join(f"{k}: {v}" for k, v in res["headline"].items()))
    return 0


def headline(res: dict) -> dict:
    """The default solver (RK4) with the torque changing at every 1 ms step, from C, against
    MuJoCo's Euler C loop measured in this invocation; accuracy from bench_input_changes."""
    ours = res["c_driver_rk4_rtol1e-8_torque_changing_every_step"]
    rtf = float(ours["realtime_factor"])
    h = {"default_solver_torque_changing_rtf": rtf,
         "default_solver_torque_changing_instructions_per_step":
             res["instructions_per_comm_step"]["torque_changing_rk4_rtol1e-8"],
         "default_solver_max_loop_residual_m": float(ours["max_residual"])}
    ch = res["torque_changing_every_step"]
    h["default_solver_joint_error_vs_fine_rad"] = max(ch[f"{law}_rk4"]["max_joint_error_vs_fine_rad"]
                                                      for law in ("sine", "pd"))
    if "interleaved_default_vs_mujoco_euler" in res:
        il = res["interleaved_default_vs_mujoco_euler"]
        h["interleaved_default_solver_torque_changing_rtf"] = il["default_solver_torque_changing_rtf"]
        h["interleaved_mujoco_euler_c_loop_rtf"] = il["mujoco_euler_c_loop_rtf"]
        h["ratio_default_solver_over_mujoco_euler_c_loop"] = il["ratio"]
        h["instruction_ratio_mujoco_euler_over_default_solver"] = il["instruction_ratio"]
    h["load_average"] = Path("/proc/loadavg").read_text().split()[0]
    return h


if __name__ == "__main__":
    sys.exit(main())
