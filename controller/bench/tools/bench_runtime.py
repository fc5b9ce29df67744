"""Benchmark of the bench runtime (make bench-runtime): cycle statistics of the fmu backend in
real time at 1 kHz and 4 kHz, and the free-running real-time factor.

    .venv/bin/python controller/bench/tools/bench_runtime.py [--out DIR] [--duration S]

Prints a Markdown table (also written to DIR/bench-runtime.md).
"""
from __future__ import annotations

import argparse
import platform
import re
import subprocess
import time
from pathlib import Path

from controller.bench.tests.bench_trajectory import write_crossing
from controller.bench.tests.harness import BENCH, base_config, write_toml

STATS = re.compile(r"stats cycles (\d+) us\(min/mean/max/p99\): period (\S+) latency (\S+) exec (\S+) "
                   r"overruns (\d+) skipped (\d+)")


def run(cfg: dict, traj: Path, out: Path, name: str) -> dict:
    path = write_toml(out / f"{name}.toml", cfg)
    t0 = time.perf_counter()
    p = subprocess.run([str(BENCH), "--config", str(path), "--trajectory", str(traj),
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("build/bench-runtime"))
    ap.add_argument("--duration", type=float, default=3.0, help="trajectory length (s)")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    traj = write_crossing(a.out / "crossing.csv", duration=a.duration)
    rows = []
    for name, timing, period in (("realtime-1kHz", "realtime", "1 ms"), ("realtime-4kHz", "realtime", "250 us"),
                                 ("free-1kHz", "free", "1 ms")):
        cfg = base_config("fmu", timing)
        cfg["run"]["period"] = period
        rows.append(run(cfg, traj, a.out, name))
    lines = [f"fmu backend, crossing trajectory of {a.duration:g} s + 0.2 s settle, "
             f"{platform.machine()} {platform.processor() or ''}, {Path('/proc/loadavg').read_text().split()[0]} load",
             "", "| run | cycles | period us min/mean/max/p99 | latency us min/mean/max/p99 | "
             "exec us min/mean/max/p99 | overruns (skipped) | real-time factor (loop / process) |",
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
