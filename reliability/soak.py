"""Soak run: repeated Type 2 crossings back and forth, software in the loop, free running.

One fivebar-bench process (fmu backend, timing "free") follows a trajectory made of N crossings
alternating in direction (the bench's own 0.6 s crossing, then its time reversal, with a rest
between), so the robot changes assembly mode 2 x N times in one run. Measured:
  - constraint residual |C - B2| - l2 of the plant's state, from the log (exact q, C along
    leg 1), per crossing: its maximum must not drift;
  - the bench process's resident memory, read from /proc at each progress line it prints:
    no growth after the start-up;
  - the log: one row per cycle, none dropped (the trailer's log_dropped), the trailer written;
  - tracking error and torque per crossing, and every crossing completed (kappa changes sign).

    .venv/bin/python reliability/soak.py --minutes 10 --out build/soak --report build/soak/report.md
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import fivebar_params  # noqa: E402
from controller.bench.tests.bench_trajectory import HEADER, write_crossing  # noqa: E402
from controller.bench.tests.harness import BENCH, base_config, write_toml  # noqa: E402
from co_sim.log import read_csv  # noqa: E402

CROSSING_S = 0.6   # one crossing (bench_trajectory.write_crossing default)
REST_S = 0.1       # rest between crossings


def back_and_forth(path: Path, n_crossings: int, period: float = 1e-3) -> Path:
    """A trajectory CSV of n_crossings crossings, alternately forward and time-reversed."""
    one = write_crossing(path.with_suffix(".one.csv"), duration=CROSSING_S, period=period)
    rows = np.array([[float(v) for v in ln.split(",")] for ln in one.read_text().splitlines()
                     if ln and not ln.startswith("#") and not ln.startswith("t,")])
    rev = rows[::-1].copy()
    rev[:, [3, 4, 9, 10]] *= -1.0  # velocities change sign under time reversal; accelerations don't
    rest_n = int(round(REST_S / period))
    out, t = [], 0.0
    for k in range(n_crossings):
        seg = rows if k % 2 == 0 else rev
        hold = np.repeat(seg[-1:], rest_n, axis=0)
        hold[:, [3, 4, 5, 6, 9, 10, 11, 12]] = 0.0
        for r in (seg[1:] if k else seg), hold:
            for row in r:
                out.append(row)
    out = np.array(out)
    out[:, 0] = np.arange(len(out)) * period
    lines = ["# generator = reliability/soak.py (back-and-forth crossings)",
             f"# crossings = {n_crossings}", HEADER]
    lines += [",".join(repr(float(v)) for v in r) for r in out]
    path.write_text("\n".join(lines) + "\n")
    one.unlink()
    return path


def rss_kib(pid: int) -> int | None:
    try:
        for ln in Path(f"/proc/{pid}/status").read_text().splitlines():
            if ln.startswith("VmRSS:"):
                return int(ln.split()[1])
    except OSError:
        return None
    return None


@dataclass
class SoakResult:
    sim_minutes: float
    wall_s: float
    crossings_planned: int
    crossings_done: int
    rows: int
    rows_expected: int
    log_dropped: int
    exit_code: int
    residual_first_m: float      # max |C - B2| - l2 over the first pair of crossings
    residual_last_m: float       # ... over the last pair
    residual_max_m: float
    rss_start_kib: int           # after 10 % of the run
    rss_end_kib: int
    rss_max_kib: int
    track_err_first_mm: float
    track_err_last_mm: float
    torque_max_Nm: float
    result: str                  # the log trailer's result line
    timing: str                  # "free" or "realtime"


def run_soak(minutes: float, out: Path, timing: str = "free") -> SoakResult:
    """Run the bench on minutes of back-and-forth crossings; the figures, whatever the outcome."""
    out.mkdir(parents=True, exist_ok=True)
    n = max(2, int(math.ceil(minutes * 60.0 / (CROSSING_S + REST_S))))
    traj = back_and_forth(out / "back_and_forth.csv", n)
    cfg = base_config("fmu", timing)
    cfg["run"]["stats_interval"] = "1 s"
    cfg["run"]["settle"] = "0.0 s"
    cfg["fmu"]["encoder_counts"] = 0  # exact q in the log: the residual is the plant's own
    cfg["run"]["log_capacity"] = 1 << 16
    conf = write_toml(out / "soak.toml", cfg)
    log = out / "soak-log.csv"
    t0 = time.monotonic()
    p = subprocess.Popen([str(BENCH), "--config", str(conf), "--trajectory", str(traj), "--log", str(log)],
                         stderr=subprocess.PIPE, text=True)
    rss: list[int] = []
    err: list[str] = []
    for line in p.stderr:  # one progress line per stats_interval: sample the memory then
        err.append(line)
        if "t=" in line and (r := rss_kib(p.pid)) is not None:
            rss.append(r)
    p.wait()
    wall = time.monotonic() - t0
    if not rss:
        rss = [0]
    data = read_csv(log)
    trailer = [ln[2:] for ln in log.read_text().splitlines() if ln.startswith("# ")]
    dropped = int(next(ln.split()[1] for ln in trailer if ln.startswith("log_dropped")))
    par = fivebar_params.load()
    q1, q2, x, y = data["q1"], data["q2"], data["x"], data["y"]
    b2 = np.stack([par.d / 2 + par.l1 * np.cos(q2), par.l1 * np.sin(q2)])
    resid = np.abs(np.hypot(x - b2[0], y - b2[1]) - par.l2)
    t = data["t"]
    # crossing k (and the rest after it): t in [k, k + 1) x (CROSSING_S + REST_S); the ramp after is left out
    which = np.floor(t / (CROSSING_S + REST_S) + 1e-9).astype(int)
    chunks = [c for c in (np.flatnonzero(which == c) for c in range(n)) if len(c)]
    # first and last pair of crossings reached (one each way: the two directions differ)
    first, last = np.concatenate(chunks[:2]), np.concatenate(chunks[-2:])
    k = data["kappa"]
    done = sum(1 for c in chunks if len(k[c]) and np.sign(k[c][0]) != np.sign(k[c][-1]))
    err_mm = np.hypot(x - data["x_ref"], y - data["y_ref"]) * 1e3
    # one row per period from the first sample to the last one logged (none missing)
    rows_expected = int(round(t[-1] / 1e-3)) + 1
    result = next((ln for ln in trailer if ln.startswith("result ")), "result missing")
    i10 = max(0, len(rss) // 10)
    return SoakResult(
        sim_minutes=float(data["t"][-1] / 60.0), wall_s=wall, crossings_planned=n, crossings_done=done,
        rows=len(x), rows_expected=rows_expected, log_dropped=dropped, exit_code=p.returncode,
        result=result, timing=timing,
        residual_first_m=float(resid[first].max()), residual_last_m=float(resid[last].max()),
        residual_max_m=float(resid.max()), rss_start_kib=rss[i10], rss_end_kib=rss[-1],
        rss_max_kib=max(rss), track_err_first_mm=float(err_mm[first].max()),
        track_err_last_mm=float(err_mm[last].max()),
        torque_max_Nm=float(np.max(np.abs(np.concatenate([data["tau1"], data["tau2"]])))))


def section(timing: str) -> str:
    return f"## Soak: repeated crossings back and forth (SIL, timing = {timing})"


def report(res: SoakResult, cmd: str) -> str:
    return "\n".join([
        section(res.timing), "",
        f"Command: `{cmd}` (on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, 2 shared cores)", "",
        "| figure | value |", "|---|---|",
        f"| trajectory time simulated | {res.sim_minutes:.2f} min ({res.crossings_planned} crossings, "
        f"{res.crossings_done} completed) |",
        f"| wall time | {res.wall_s:.1f} s |",
        f"| log rows / expected | {res.rows} / {res.rows_expected} (dropped {res.log_dropped}) |",
        f"| constraint residual, max over the first / last pair of crossings | {res.residual_first_m:.3g} m / "
        f"{res.residual_last_m:.3g} m |",
        f"| constraint residual, max over the run | {res.residual_max_m:.3g} m |",
        f"| bench RSS after 10 % / at the end / max | {res.rss_start_kib} / {res.rss_end_kib} / "
        f"{res.rss_max_kib} KiB |",
        f"| tracking error, max over the first / last pair of crossings | {res.track_err_first_mm:.4f} / "
        f"{res.track_err_last_mm:.4f} mm |",
        f"| max applied torque | {res.torque_max_Nm:.3f} N.m |",
        f"| bench exit status, log trailer | {res.exit_code}, `{res.result}` |", ""])


def merge_section(text: str, heading: str, section: str) -> str:
    """text with the section under `heading` replaced by `section` (appended when absent)."""
    head, sep, rest = text.partition(heading)
    tail = rest[rest.index("\n## ") + 1:] if sep and "\n## " in rest else ""
    return head.rstrip("\n") + "\n\n" + section.rstrip("\n") + "\n" + ("\n" + tail if tail else "")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0, help="trajectory time to simulate")
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "soak")
    ap.add_argument("--timing", choices=("free", "realtime"), default="free")
    ap.add_argument("--report", type=Path, help="write the figures (markdown) here")
    a = ap.parse_args()
    res = run_soak(a.minutes, a.out, a.timing)
    print(json.dumps(asdict(res), indent=1))
    (a.out / "soak.json").write_text(json.dumps(asdict(res), indent=1))
    if a.report:  # replace the soak section, keep the others
        text = a.report.read_text() if a.report.exists() else "# Reliability benchmarks\n"
        cmd = f"make soak SOAK_MINUTES={a.minutes:g} SOAK_TIMING={a.timing}"
        a.report.write_text(merge_section(text, section(a.timing), report(res, cmd)))
    ok = (res.exit_code == 0 and res.rows == res.rows_expected and res.log_dropped == 0
          and res.crossings_done == res.crossings_planned)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
