"""bench-cosim: closed-loop real-time factor through fmpy and Monte Carlo throughput.

    .venv/bin/python -m co_sim.bench [--repeat 3] [--samples 40] [--out build/bench/cosim.md]

Prints a markdown block (also written to --out) for BENCHMARKS.md.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from . import scenario as sc
from .fmu import Fmu
from .master import CONTROLLER_FMUS, PLANT_FMU, PLANT_INPUTS, PLANT_OUTPUTS, simulate
from .montecarlo import sweep


def plant_only(fmu: Path, log: dict, start: dict) -> float:
    """Seconds the plant FMU alone takes to replay a run's applied torques (open loop)."""
    f = Fmu(fmu, PLANT_INPUTS, PLANT_OUTPUTS, start, "replay", start_time=float(log["t"][0]))
    t, h = float(log["t"][0]), float(log["t"][1] - log["t"][0])
    taus = list(zip(log["tau1_applied"][:-1].tolist(), log["tau2_applied"][:-1].tolist()))
    t0 = time.perf_counter()
    for tau in taus:
        f.step(t, h, tau)
        t += h
    wall = time.perf_counter() - t0
    f.free()
    return wall

SCEN = Path(__file__).resolve().parent / "scenarios" / "robust-multimodel.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--out", default=str(sc.REPO_ROOT / "build" / "bench" / "cosim.md"))
    a = ap.parse_args()
    base = sc.load(SCEN)
    lines = [f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
             f"scenario {SCEN.name} ({base.trajectory_name} trajectory, 1 kHz).", "",
             f"Medians of {a.repeat} runs. Whole run: set-up (FMU instantiation, trajectory, "
             "controller) + loop; loop: the stepping alone; plant alone: the plant FMU replaying "
             "the run's torques open loop (the floor of the loop time).", "",
             "| plant | controller | sim time (s) | whole run (s) | real-time factor | loop (s) | "
             "loop real-time factor | plant alone (s) |", "|---|---|---|---|---|---|---|---|"]
    for fmi in (2, 3):
        for impl in ("binding", "fmu"):
            if not PLANT_FMU[fmi].exists() or (impl == "fmu" and not CONTROLLER_FMUS[fmi].exists()):
                lines.append(f"| FMI {fmi} | {impl} | (FMU not built) | | |")
                continue
            s = base.with_changes("plant", fmi_version=fmi).with_changes("controller", implementation=impl)
            simulate(s)  # warm-up: FMU extraction, library loading
            walls, loops, sim = [], [], 0.0
            for _ in range(a.repeat):
                res = simulate(s)
                walls.append(res.summary["wall_time_s"])
                loops.append(res.summary["loop_time_s"])
                sim = res.summary["sim_time_s"]
            w, lp = statistics.median(walls), statistics.median(loops)
            q0 = {"q0[1]": res.log["q1"][0], "q0[2]": res.log["q2"][0],
                  "assemblyMode0": 1 if res.log["kappa"][0] > 0 else -1}
            p = statistics.median(plant_only(PLANT_FMU[fmi], res.log, q0) for _ in range(a.repeat))
            lines.append(f"| FMI {fmi} | {impl} | {sim:.3f} | {w:.3f} | {sim / w:.1f}x | {lp:.3f} | "
                         f"{sim / lp:.1f}x | {p:.3f} |")
    from distributed import LocalCluster

    lines += ["", f"Monte Carlo throughput ({a.samples} samples of {SCEN.name}; the LocalCluster's "
              "start-up is timed apart):", "",
              "| workers | cluster start-up (s) | sweep (s) | samples/s |", "|---|---|---|---|"]
    for workers in (1, 2):
        d = Path(tempfile.mkdtemp(prefix="cosim-bench-"))
        try:
            t0 = time.perf_counter()
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster:
                up = time.perf_counter() - t0
                t1 = time.perf_counter()
                sweep([SCEN], d, a.samples, scheduler=cluster.scheduler_address, progress=False)
                wall = time.perf_counter() - t1
        finally:
            shutil.rmtree(d, ignore_errors=True)
        lines.append(f"| {workers} | {up:.2f} | {wall:.2f} | {a.samples / wall:.1f} |")
    lines += ["", f"Load average during the run (other work on the machine skews the figures): "
              f"{os.getloadavg()[0]:.2f}"]
    text = "\n".join(lines) + "\n"
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
