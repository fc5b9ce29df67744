"""bench-cosim: closed-loop real-time factor through fmpy and Monte Carlo throughput.

    .venv/bin/python -m co_sim.bench [--repeat 3] [--samples 40] [--out build/bench/cosim.md]
    .venv/bin/python -m co_sim.bench --montecarlo-only [--pairs 5] [--samples 400]

Prints a markdown block (also written to --out) for BENCHMARKS.md. --montecarlo-only: the
Monte Carlo throughput alone, steady state (warm workers), 1 and 2 workers alternated --pairs
times, with the per-sample breakdown measured in-process.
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
from .montecarlo import local_cluster, run_sample, sweep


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


def _warm_worker(scenario_path: str, out_file: str) -> None:
    """One sample in a worker: its imports, the FMU extraction and library loading done."""
    run_sample(scenario_path, 0, {"inertia": 0.0, "payload": 0.0, "friction": 0.0}, 0, out_file)


def _children_cpu() -> float:
    """CPU seconds (user + system) of this process's children: the cluster's nannies and workers."""
    import psutil

    total = 0.0
    for p in psutil.Process().children(recursive=True):
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.Error:
            pass
    return total


def steady_throughput(workers: int, samples: int) -> tuple[float, float]:
    """Samples per second of a sweep on a LocalCluster whose workers are warm (each ran one
    sample first: imports, FMU extraction), from the sweep's call to its last sample (the
    aggregate's table and plot, a fixed cost after the samples, excluded); and that aggregate's
    time. Returns (samples/s, aggregate s)."""
    from distributed import Client

    d = Path(tempfile.mkdtemp(prefix="cosim-mc-"))
    try:
        with local_cluster(workers) as cluster, Client(cluster) as client:
            client.run(_warm_worker, str(SCEN), str(d / "warm.json"))
            last = [0.0, 0.0]
            kids0 = _children_cpu()
            t0, c0 = time.perf_counter(), time.process_time()

            def done(name: str, i: int) -> None:
                last[:] = time.perf_counter(), time.process_time()
            sweep([SCEN], d / "sweep", samples, scheduler=cluster.scheduler_address, progress=False,
                  on_sample=done)
            t_end = time.perf_counter()
            kids = _children_cpu() - kids0
        return samples / (last[0] - t0), t_end - last[0], (last[1] - c0) / samples, kids / samples
    finally:
        shutil.rmtree(d, ignore_errors=True)


def sample_breakdown(n: int = 30) -> dict[str, float]:
    """Where one warm sample's time goes (ms), in-process: the parts are timed by wrapping the
    functions simulate calls; 'loop' is simulate's own stepping loop (plant + controller +
    sensor/actuator models + row building)."""
    from . import master, scenario as scen, trajectory_file

    parts: dict[str, float] = {}
    orig = {}

    def wrap(mod, name: str, key: str) -> None:
        f = orig[(mod, name)] = getattr(mod, name)

        def timed(*a, **k):
            t = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                parts[key] = parts.get(key, 0.0) + time.perf_counter() - t
        setattr(mod, name, timed)

    d = Path(tempfile.mkdtemp(prefix="cosim-mc-"))
    ranges = {"inertia": 0.1, "payload": 0.1, "friction": 0.1}
    try:
        run_sample(str(SCEN), 0, ranges, 1, str(d / "warm.json"))
        for mod, name, key in ((master, "Fmu", "plant FMU instantiate"),
                               (master, "make_controller", "controller create"),
                               (scen, "load", "scenario TOML"),
                               (trajectory_file, "read_cached", "trajectory CSV read"),
                               (master, "simulate", "simulate (all)")):
            wrap(mod, name, key)
        loop = 0.0
        t0 = time.perf_counter()
        for i in range(n):
            loop += run_sample(str(SCEN), i, ranges, 1, str(d / f"s{i}.json"))["loop_time_s"]
        total = time.perf_counter() - t0
    finally:
        for (mod, name), f in orig.items():
            setattr(mod, name, f)
        shutil.rmtree(d, ignore_errors=True)
    out = {k: v / n * 1e3 for k, v in parts.items()}
    out["loop (plant + controller stepping)"] = loop / n * 1e3
    out["sample (all)"] = total / n * 1e3
    inner = sum(out[k] for k in ("plant FMU instantiate", "controller create", "loop (plant + controller stepping)"))
    traj = out.get("trajectory CSV read", 0.0)
    out["rest of simulate (params, summary, log arrays)"] = out["simulate (all)"] - inner - traj
    out["outside simulate (scenario, draw, JSON write)"] = out["sample (all)"] - out["simulate (all)"]
    return out


def montecarlo_only(pairs: int, samples: int) -> list[str]:
    rates: dict[int, list[float]] = {1: [], 2: []}
    aggs: list[float] = []
    cpu: dict[int, list[float]] = {1: [], 2: []}
    wcpu: dict[int, list[float]] = {1: [], 2: []}
    loads = [os.getloadavg()[0]]
    for _ in range(pairs):
        for w in (1, 2):
            r, agg, c, k = steady_throughput(w, samples)
            rates[w].append(r)
            aggs.append(agg)
            cpu[w].append(c)
            wcpu[w].append(k)
        loads.append(os.getloadavg()[0])
    ratios = [b / a for a, b in zip(rates[1], rates[2])]
    lines = [f"Monte Carlo steady state ({samples} samples of {SCEN.name} per sweep, warm workers, "
             f"1 and 2 workers alternated {pairs} times; load average {min(loads):.1f}-{max(loads):.1f}):", "",
             "| workers | samples/s median | min-max | runs | client + scheduler CPU per sample (ms) | "
             "workers + nannies CPU per sample (ms) |", "|---|---|---|---|---|---|"]
    for w in (1, 2):
        v = rates[w]
        lines.append(f"| {w} | {statistics.median(v):.1f} | {min(v):.1f}-{max(v):.1f} | "
                     f"{' / '.join(f'{x:.1f}' for x in v)} | {statistics.median(cpu[w]) * 1e3:.2f} | "
                     f"{statistics.median(wcpu[w]) * 1e3:.2f} |")
    # two cores: 1 worker runs at one sample per worker-CPU; 2 workers share both cores with the
    # client and scheduler, so at best 2 / (all CPU per sample)
    w1, all2 = statistics.median(wcpu[1]), statistics.median(wcpu[2]) + statistics.median(cpu[2])
    lines += ["", f"CPU bound on 2 cores (load-independent): 2 x {w1 * 1e3:.1f} / {all2 * 1e3:.1f} ms = "
              f"{2 * w1 / all2:.2f}x (1 worker: one sample per worker CPU of a sample; 2 workers: two cores "
              "for the workers' and the client's and scheduler's CPU per sample)"]
    lines += ["", f"2 / 1 workers, pair by pair: median {statistics.median(ratios):.2f}x "
              f"({min(ratios):.2f}-{max(ratios):.2f}x); aggregate (table + plot, after the samples, not "
              f"counted): {statistics.median(aggs):.2f} s", "",
              "One warm sample in-process (ms, 30 samples):", "", "| part | ms |", "|---|---|"]
    for k, v in sample_breakdown().items():
        lines.append(f"| {k} | {v:.2f} |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--out", default=str(sc.REPO_ROOT / "build" / "bench" / "cosim.md"))
    ap.add_argument("--montecarlo-only", action="store_true", help="steady-state Monte Carlo throughput only")
    ap.add_argument("--pairs", type=int, default=5, help="with --montecarlo-only: 1/2-worker pairs")
    a = ap.parse_args()
    if a.montecarlo_only:
        text = "\n".join(montecarlo_only(a.pairs, a.samples)) + "\n"
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).with_name("montecarlo-throughput.md").write_text(text)
        print(text)
        return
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
    lines += ["", f"Monte Carlo throughput ({a.samples} samples of {SCEN.name}; the LocalCluster's "
              "start-up is timed apart):", "",
              "| workers | cluster start-up (s) | sweep (s) | samples/s |", "|---|---|---|---|"]
    for workers in (1, 2):
        d = Path(tempfile.mkdtemp(prefix="cosim-bench-"))
        try:
            t0 = time.perf_counter()
            with local_cluster(workers) as cluster:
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
