"""make bench-cia402: the cia402 backend's figures for BENCHMARKS.md.

- bus budget of the shipped layout (cia402.toml) at 1 Mbit/s and 500 kbit/s at 1 kHz, and of
  the full layout at 1 Mbit/s (the numbers of bench_bus.c, as `fivebar-bench --check` prints
  them);
- SYNC-to-last-TPDO and wake-up latency p50/p99/max of real-time runs through the virtual
  drives with the bus model (frames take their bit time): 1 kHz at 1 Mbit/s, and 250 Hz at
  250 kbit/s (the same bits per period; the Python drives answer in ~0.3-2 ms);
- 1 kHz through the bus model on its own clock (master in lockstep): each cycle's time from
  its start to its last TPDO in bus time, p50/p99/max, and the TPDOs late for the window
  (compact and full at 1 Mbit/s, compact at 500 kbit/s);
- time from kill -9 of the master to the drives' quick stop (heartbeat consumer 0x1016).
"""
from __future__ import annotations

import argparse
import re
import subprocess
import time
from pathlib import Path

from controller.bench.tests.bench_trajectory import write_crossing
from controller.bench.tests.harness import (BENCH, BENCH_DIR, base_config, drives_for, run_bench,
                                            write_toml)

SYNC = re.compile(r"sync_to_tpdo us\(p50/p99/max\): (\S+)")
LAT = re.compile(r"latency (\S+)")
STALE = re.compile(r"cycles (\d+) .* stale (\d+)")


# bit rate, layout, tpdo_window (None: the shipped 0.7), passive-joint encoder (TPDO3 of node 1)
BUDGETS = ((1000000, "compact", None, False), (500000, "compact", None, False),
           (1000000, "full", None, False), (1000000, "compact", None, True),
           (1000000, "compact", 0.73, True), (500000, "compact", 0.73, True),
           (1000000, "full", 0.73, True))


def budget(out: Path) -> list[str]:
    rows = []
    for rate, layout, window, passive in BUDGETS:
        text = (BENCH_DIR / "cia402.toml").read_text()
        text = text.replace("bit_rate = 1000000", f"bit_rate = {rate}\nbus_check = \"warn\"")
        text = text.replace('pdo_layout = "compact"', f'pdo_layout = "{layout}"')
        text = text.replace('boot_timeout = "5 s"', 'boot_timeout = "10 ms"')  # no drives: the numbers only
        if window is not None:
            text = text.replace("tpdo_window = 0.7 ", f"tpdo_window = {window} ")
        if passive:
            text += "\n[estimator]\npassive_sensor = true\n\n[passive_sensor]\nnode = 1\ncounts_per_rev = 131072\n"
        tag = f"{rate}-{layout}-{window or 0.7}{'-passive' if passive else ''}"
        path = out / f"budget-{tag}.toml"
        path.write_text(text)
        p = subprocess.run([str(BENCH), "--check", "--config", str(path)], capture_output=True,
                           text=True, timeout=30)
        line = next(ln for ln in p.stdout.splitlines() if ln.startswith("bus "))
        label = f"{rate // 1000} kbit/s, {layout}" + (" + passive encoder" if passive else "") + \
            (f", tpdo_window {window}" if window is not None else "")
        rows.append(f"| {label} | {line} |")
    return rows


def latency(out: Path, traj: Path, period: str, rate: int) -> str:
    cfg = base_config("cia402", "realtime")
    cfg["run"]["period"] = period
    cfg["cia402"].update(bit_rate=rate, tpdo_window=0.9, tpdo_max_missed=1000, bus_check="warn")
    tag = f"{period.replace(' ', '')}-{rate // 1000}k"
    with drives_for(out, cfg, traj, ["--bit-rate", str(rate)]) as d:
        run = run_bench(write_toml(out / f"lat-{tag}.toml", cfg), traj, out / f"lat-{tag}.csv")
        d.stop()
    stats = next((ln for ln in run.log_path.read_text().splitlines() if ln.startswith("# stats")), "")
    sync = SYNC.search(stats)
    lat = LAT.search(stats)
    stale = STALE.search(stats)
    result = "completed" if run.returncode == 0 else run.stderr.strip().splitlines()[-1]
    return (f"| {period} | {rate // 1000} kbit/s | {lat.group(1) if lat else '-'} | "
            f"{sync.group(1) if sync else '-'} | "
            f"{f'{stale.group(2)} of {stale.group(1)}' if stale else '-'} | {result} |")


def bus_clock(out: Path, traj: Path, rate: int, layout: str = "compact") -> str:
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(bit_rate=1000000, tpdo_window=0.7, tpdo_timeout="20 ms", tpdo_max_missed=1,
                         pdo_layout=layout)
    tag = f"{rate // 1000}k-{layout}"
    with drives_for(out, cfg, traj, ["--bit-rate", str(rate), "--bus-clock", "--tpdo-window", "0.7"]) as d:
        run = run_bench(write_toml(out / f"clock-{tag}.toml", cfg), traj, out / f"clock-{tag}.csv")
        end = d.stop()[-1]
    w = sorted(end["bus_windows_us"])
    pct = "/".join(f"{w[min(len(w) - 1, int(q * len(w)))]:.1f}" for q in (0.5, 0.99)) if w else "-/-"
    late = end["bus_late"][0] if end["bus_late"] else None
    first = (f"first: cycle {late['cycle']} (first judged {end['bus_first_judged_cycle']}), "
             f"0x{late['cob_id']:X} ends {late['end_us']:.1f} us" if late else "-")
    result = "completed" if run.returncode == 0 else run.stderr.strip().splitlines()[-1]
    return (f"| {rate // 1000} kbit/s, {layout} | {len(w)} | {pct}/{f'{w[-1]:.1f}' if w else '-'} | "
            f"{end['bus_late_count']} ({first}) | {result} |")


def kill9(out: Path, traj: Path) -> str:
    cfg = base_config("cia402", "realtime")
    cfg["run"]["period"] = "4 ms"
    cfg["cia402"].update(tpdo_window=0.9, tpdo_max_missed=10, master_heartbeat_period="10 ms",
                         drive_heartbeat_timeout="30 ms")
    log = out / "kill.csv"
    for old in (log, log.with_name("kill.csv.partial")):  # a previous run's rows must not count
        old.unlink(missing_ok=True)
    with drives_for(out, cfg, traj) as d:
        p = subprocess.Popen([str(BENCH), "--config", str(write_toml(out / "kill.toml", cfg)),
                              "--trajectory", str(traj), "--log", str(log)], stderr=subprocess.DEVNULL)
        partial = log.with_name("kill.csv.partial")
        while p.poll() is None and not (partial.exists() and partial.read_text().count("\n") > 60):
            time.sleep(0.005)
        t_kill = time.monotonic()
        p.kill()
        p.wait()
        time.sleep(0.3)
        events = d.stop()
    lost = [e for e in events if e["event"] == "master-lost"]
    cells = [f"node {e['node']}: {(e['t_reaction'] - t_kill) * 1e3:.1f} ms after kill -9 "
             f"({(e['t_reaction'] - e['t_last_master_heartbeat']) * 1e3:.1f} ms after the last heartbeat), "
             f"torque {e['torque_before']:.3f} -> {e['torque_after']:.3f} N.m" for e in lost]
    return "; ".join(cells) or "no quick stop (!)"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("build/bench-cia402"))
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    traj = write_crossing(a.out / "crossing.csv")
    lines = ["Bus budget of the shipped config (controller/bench/cia402.toml) at 1 kHz:", "",
             "| bit rate | budget |", "|---|---|", *budget(a.out), "",
             "Real-time runs through the virtual drives and the bus model (us, p50/p99/max for SYNC to "
             "the last TPDO; min/mean/p50/p99/max for the wake-up latency):", "",
             "| period | bus | wake-up latency | SYNC to last TPDO | stale cycles | result |",
             "|---|---|---|---|---|---|",
             latency(a.out, traj, "1 ms", 1000000), latency(a.out, traj, "4 ms", 250000), "",
             "1 kHz through the bus model on its own clock, master in lockstep, config 1 Mbit/s, "
             "window 0.7 x period = 700 us (us in bus time from the cycle's start):", "",
             "| bus | cycles judged | start to last TPDO p50/p99/max | late TPDOs | result |",
             "|---|---|---|---|---|",
             bus_clock(a.out, traj, 1000000), bus_clock(a.out, traj, 1000000, "full"),
             bus_clock(a.out, traj, 500000), "",
             "kill -9 of the master mid-crossing, heartbeat consumer 30 ms (master heartbeat 10 ms): "
             + kill9(a.out, traj)]
    text = "\n".join(lines) + "\n"
    (a.out / "bench-cia402.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
