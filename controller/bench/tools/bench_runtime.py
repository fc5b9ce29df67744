"""Benchmark of the bench runtime (make bench-runtime): cycle statistics of the fmu backend in
real time at 1 kHz and 4 kHz, and the free-running real-time factor.

    .venv/bin/python controller/bench/tools/bench_runtime.py [--out DIR] [--duration S]
        [--baseline OLD_BENCH [--baseline-fmu OLD.fmu] [--pairs N] [--callgrind]]

Prints a Markdown table (also written to DIR/bench-runtime.md). With --baseline: the free-running
run of this build and of a baseline binary, alternated N times in the same invocation (median and
spread of each, and their ratio), and with --callgrind the instructions per cycle of the cycle
thread of both (valgrind; difference of two trajectory lengths, so start-up is excluded).
"""
from __future__ import annotations

import argparse
import platform
import re
import statistics
import subprocess
import time
from pathlib import Path

from controller.bench.tests.bench_trajectory import write_crossing
from controller.bench.tests.harness import BENCH, FMU, base_config, write_toml

STATS = re.compile(r"stats cycles (\d+) us\(min/mean/p50/p99/max\): period (\S+) latency (\S+) exec (\S+) "
                   r"overruns (\d+) skipped (\d+)")


def run(cfg: dict, traj: Path, out: Path, name: str, bench: Path = BENCH) -> dict:
    path = write_toml(out / f"{name}.toml", cfg)
    t0 = time.perf_counter()
    p = subprocess.run([str(bench), "--config", str(path), "--trajectory", str(traj),
                        "--log", str(out / f"{name}.csv")], capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{name}: fivebar-bench failed ({p.returncode}): {p.stderr}")
    m = STATS.search((out / f"{name}.csv").read_text())
    if not m:
        raise SystemExit(f"{name}: no stats line in the log trailer")
    cycles = int(m.group(1))
    exec_mean_us = float(m.group(4).split("/")[1])
    period = float(cfg["run"]["period"].split()[0]) * {"ms": 1e-3, "us": 1e-6}[cfg["run"]["period"].split()[1]]
    return {"name": name, "cycles": cycles, "period": m.group(2), "latency": m.group(3), "exec": m.group(4),
            "overruns": int(m.group(5)), "skipped": int(m.group(6)), "wall": wall,
            "rtf_loop": cycles * period / (cycles * exec_mean_us * 1e-6),
            "rtf_process": cycles * period / wall, "warn": "warning" in p.stderr,
            "sim": cycles * period}


# what one cycle calls (inclusive costs) besides main's own code
CYCLE_CALLS = ("fmu_measure", "fbc_step", "fmu_apply", "bench_log_push_wait", "bench_log_push", "bench_stat_add",
               "bench_now_ns", "bench_signals_stop_requested", "bench_log_failed", "bench_log_note",
               "bench_next_deadline", "bench_sleep_until")


def _costs(cg: Path, inclusive: bool) -> dict[str, int]:
    text = subprocess.run(["callgrind_annotate", f"--inclusive={'yes' if inclusive else 'no'}", "--threshold=100",
                           str(cg)], capture_output=True, text=True, check=True).stdout
    costs: dict[str, int] = {}
    for m in re.finditer(r"^\s*([\d,]+) \([^)]*\)\s+\S*?:(\w+) \[", text, re.M):
        costs.setdefault(m.group(2), int(m.group(1).replace(",", "")))
    return costs


def cycle_instructions(bench: Path, cfg: dict, out: Path, name: str) -> float:
    """Instructions per control cycle on the cycle thread (callgrind): main's own code plus what
    one cycle calls (CYCLE_CALLS), difference between a 2 s and a 1 s trajectory per cycle (so
    the start-up, the trajectory's load and the log writer thread are not counted)."""
    counts = []
    cfg = {**cfg, "run": {**cfg["run"], "stats_interval": "3600 s"}}  # no window resets (wall-clock timed)
    for dur in (1.0, 2.0):
        traj = write_crossing(out / f"cg-{dur:g}.csv", duration=dur)
        path = write_toml(out / f"{name}-cg.toml", cfg)
        cg = out / f"{name}-{dur:g}.cg"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}",
                        str(bench), "--config", str(path), "--trajectory", str(traj),
                        "--log", str(out / f"{name}-cg.csv")], capture_output=True, text=True, timeout=600,
                       check=True)
        inc = _costs(cg, True)
        counts.append(_costs(cg, False)["main"] + sum(inc.get(f, 0) for f in CYCLE_CALLS))
        counts.append(int(STATS.search((out / f"{name}-cg.csv").read_text()).group(1)))
    return (counts[2] - counts[0]) / (counts[3] - counts[1])


def compare(a: argparse.Namespace, traj: Path) -> str:
    """This build against a baseline binary, free running, alternated in one invocation."""
    builds = {"baseline": (a.baseline, a.baseline_fmu or FMU), "this build": (BENCH, FMU)}
    rtf: dict[str, list[float]] = {k: [] for k in builds}
    exec_med: dict[str, list[float]] = {k: [] for k in builds}
    for i in range(a.pairs):
        for key, (bench, fmu) in builds.items():
            cfg = base_config("fmu", "free")
            cfg["fmu"]["path"] = str(fmu)
            r = run(cfg, traj, a.out, f"cmp-{key.replace(' ', '-')}", bench)
            rtf[key].append(r["rtf_loop"])
            exec_med[key].append(float(r["exec"].split("/")[1]))
    lines = [f"free running, {a.pairs} runs of each alternated, load {Path('/proc/loadavg').read_text().split()[0]} "
             "at the end", "", "| binary | loop real-time factor median (min-max) | exec mean us median (min-max) |"
             + (" instructions per cycle (callgrind) |" if a.callgrind else ""),
             "|---|---|---|" + ("---|" if a.callgrind else "")]
    for key, (bench, fmu) in builds.items():
        row = (f"| {key} | {statistics.median(rtf[key]):.1f} ({min(rtf[key]):.1f}-{max(rtf[key]):.1f}) | "
               f"{statistics.median(exec_med[key]):.2f} ({min(exec_med[key]):.2f}-{max(exec_med[key]):.2f}) |")
        if a.callgrind:
            cfg = base_config("fmu", "free")
            cfg["fmu"]["path"] = str(fmu)
            row += f" {cycle_instructions(bench, cfg, a.out, key.replace(' ', '-')):.0f} |"
        lines.append(row)
    ratios = [n / b for n, b in zip(rtf["this build"], rtf["baseline"])]
    lines += ["", f"ratio this build / baseline, run by run: median {statistics.median(ratios):.2f}x "
              f"({min(ratios):.2f}-{max(ratios):.2f}x)"]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("build/bench-runtime"))
    ap.add_argument("--duration", type=float, default=3.0, help="trajectory length (s)")
    ap.add_argument("--baseline", type=Path, help="a previous build's fivebar-bench to compare with")
    ap.add_argument("--baseline-fmu", type=Path, help="its FiveBar.fmu (default: this build's)")
    ap.add_argument("--pairs", type=int, default=5, help="alternated runs of each binary")
    ap.add_argument("--callgrind", action="store_true", help="also instructions per cycle (valgrind)")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    traj = write_crossing(a.out / "crossing.csv", duration=a.duration)
    if a.baseline:
        text = compare(a, traj)
        (a.out / "bench-runtime-compare.md").write_text(text)
        print(text)
        return
    rows = []
    for name, timing, period in (("realtime-1kHz", "realtime", "1 ms"), ("realtime-4kHz", "realtime", "250 us"),
                                 ("free-1kHz", "free", "1 ms")):
        cfg = base_config("fmu", timing)
        cfg["run"]["period"] = period
        rows.append(run(cfg, traj, a.out, name))
    lines = [f"fmu backend, crossing trajectory of {a.duration:g} s + 0.2 s settle, "
             f"{platform.machine()} {platform.processor() or ''}, {Path('/proc/loadavg').read_text().split()[0]} load",
             "", "| run | cycles | period us min/mean/p50/p99/max | latency us min/mean/p50/p99/max | "
             "exec us min/mean/p50/p99/max | overruns (skipped) | real-time factor (loop / process) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['name']} | {r['cycles']} | {r['period']} | {r['latency']} | {r['exec']} | "
                     f"{r['overruns']} ({r['skipped']}) | {r['rtf_loop']:.1f} / {r['rtf_process']:.1f} |")
    if any(r["warn"] for r in rows):
        lines += ["", "Ran without SCHED_FIFO/mlockall (not permitted here): latencies are those of a "
                  "normal time-shared process."]
    text = "\n".join(lines) + "\n"
    (a.out / "bench-runtime.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
