"""bench-cosim: closed-loop real-time factor through fmpy and Monte Carlo throughput.

    .venv/bin/python -m co_sim.bench [--repeat 3] [--samples 40] [--out build/bench/cosim.md]

Prints a markdown block (also written to --out) for co_sim/BENCHMARKS.part.md.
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
from .master import CONTROLLER_FMU, PLANT_FMU, simulate
from .montecarlo import sweep

SCEN = Path(__file__).resolve().parent / "scenarios" / "robust-multimodel.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--samples", type=int, default=40)
    ap.add_argument("--out", default=str(sc.REPO_ROOT / "build" / "bench" / "cosim.md"))
    a = ap.parse_args()
    base = sc.load(SCEN)
    lines = [f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
             f"scenario {SCEN.name} ({base.trajectory_name} trajectory, 1 kHz).", "",
             "| plant | controller | sim time (s) | wall time median of "
             f"{a.repeat} (s) | real-time factor |", "|---|---|---|---|---|"]
    for fmi in (2, 3):
        for impl in ("binding", "fmu"):
            if not PLANT_FMU[fmi].exists() or (impl == "fmu" and not CONTROLLER_FMU.exists()):
                lines.append(f"| FMI {fmi} | {impl} | (FMU not built) | | |")
                continue
            s = base.with_changes("plant", fmi_version=fmi).with_changes("controller", implementation=impl)
            simulate(s)  # warm-up: FMU extraction, library loading
            walls, sim = [], 0.0
            for _ in range(a.repeat):
                sm = simulate(s).summary
                walls.append(sm["wall_time_s"])
                sim = sm["sim_time_s"]
            w = statistics.median(walls)
            lines.append(f"| FMI {fmi} | {impl} | {sim:.3f} | {w:.3f} | {sim / w:.1f}x |")
    lines += ["", f"Monte Carlo throughput ({a.samples} samples of {SCEN.name}, LocalCluster "
              "start-up included):", "", "| workers | wall time (s) | samples/s |", "|---|---|---|"]
    for workers in (1, 2):
        d = Path(tempfile.mkdtemp(prefix="cosim-bench-"))
        try:
            t0 = time.perf_counter()
            sweep([SCEN], d, a.samples, workers=workers, progress=False)
            wall = time.perf_counter() - t0
        finally:
            shutil.rmtree(d, ignore_errors=True)
        lines.append(f"| {workers} | {wall:.2f} | {a.samples / wall:.2f} |")
    text = "\n".join(lines) + "\n"
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
