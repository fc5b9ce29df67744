"""fivebar-bench with the fmu backend (software in the loop): crossing, timing modes,
signals, start check, and input validation before anything is enabled."""
from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from .harness import (BENCH, BENCH_DIR, RUN_TIMEOUT, Run, base_config, check_log_complete, crossed,
                      run_bench, start_row, tracking_error_mm, write_toml)


def test_shipped_sil_config_crosses_in_real_time(crossing: Path, tmp_path: Path) -> None:
    run = run_bench(BENCH_DIR / "sil.toml", crossing, tmp_path / "sil.csv")
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log), "assembly mode did not change"
    err = tracking_error_mm(log)
    assert err.max() < 5.0 and err[-1] < 0.5, (err.max(), err[-1])
    assert log["saturated"].sum() == 0 and np.all(log["fault_code"] == 0)
    assert log["tau1"][-1] == 0.0 and log["tau2"][-1] == 0.0, "did not end at zero torque"
    assert "trajectory completed" in run.stderr
    # cycle statistics once a second on stderr and in the log trailer
    assert "period" in run.stderr and "overruns" in run.stderr
    assert any(ln.startswith("result completed") for ln in run.trailer())


def test_planner_robust_trajectory_crosses(robust: Path, tmp_path: Path) -> None:
    cfg = write_toml(tmp_path / "sil.toml", base_config("fmu", "free"))
    run = run_bench(cfg, robust, tmp_path / "robust.csv")
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run, float(np.diff(run.log()["t"][:2])[0]))
    assert crossed(log)


def test_free_running_log_equals_real_time_log(crossing: Path, tmp_path: Path) -> None:
    runs = []
    for timing in ("realtime", "free"):
        cfg_d = base_config("fmu", timing)
        cfg_d["run"]["stats_interval"] = "100 ms"
        cfg = write_toml(tmp_path / f"{timing}.toml", cfg_d)
        run = run_bench(cfg, crossing, tmp_path / f"{timing}.csv")
        assert run.returncode == 0, run.stderr
        runs.append(run)
    rt, free = (r.data_lines() for r in runs)
    assert len(rt) > 500
    assert rt == free, "free-running log differs from the real-time one"
    assert "timing=realtime" in " ".join(runs[0].trailer())
    assert "timing=free" in " ".join(runs[1].trailer())
    # statistics every stats_interval while running (0.82 s of real time: 7 or 8 lines)
    periodic = [ln for ln in runs[0].stderr.splitlines() if ln.startswith("fivebar-bench: t=")]
    assert len(periodic) >= 6 and all("latency" in ln and "overruns" in ln for ln in periodic), periodic


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_mid_trajectory_ramps_to_zero(crossing: Path, tmp_path: Path, sig: int) -> None:
    cfg = write_toml(tmp_path / "rt.toml", base_config("fmu", "realtime"))
    log_path = tmp_path / "sig.csv"
    p = subprocess.Popen([str(BENCH), "--config", str(cfg), "--trajectory", str(crossing),
                          "--log", str(log_path)], stderr=subprocess.PIPE, text=True)
    # wait (bounded) until ~150 control periods are in the log, then signal
    deadline = time.monotonic() + RUN_TIMEOUT
    partial = log_path.with_name(log_path.name + ".partial")  # renamed to log_path at the end
    while time.monotonic() < deadline and p.poll() is None:
        if partial.exists() and partial.read_text().count("\n") > 150:
            break
        time.sleep(0.01)
    assert p.poll() is None, "the run ended before the signal"
    p.send_signal(sig)
    _, err = p.communicate(timeout=RUN_TIMEOUT)
    run = Run(p.returncode, err, log_path)
    assert run.returncode == 1, err
    name = "SIGTERM" if sig == signal.SIGTERM else "SIGINT"
    assert name in err and "stopped by signal" in err
    log = check_log_complete(run)
    assert log["t"][-1] < 0.6, "not mid-trajectory"
    assert log["fault_code"][-1] == 107
    first = int(np.argmax(log["fault_code"] != 0))
    assert np.all(log["fault_code"][first:] == 107), "fault code not latched"
    # ramp: |tau| non-increasing from the signal on, ending at exactly zero
    for c in ("tau1", "tau2"):
        tail = np.abs(log[c][first:])
        assert np.all(np.diff(tail) <= 1e-15) and tail[-1] == 0.0, (c, tail)
    assert len(log["t"]) - first == 20, "ramp_down = 20 ms is 20 periods"


@pytest.mark.parametrize("what, words", [
    ("position", ["q1", "position_tolerance", "not enabled"]),
    ("assembly mode", ["assembly mode", "not enabled"]),
])
def test_start_pose_mismatch_refuses_to_enable(crossing: Path, tmp_path: Path, what: str,
                                               words: list[str]) -> None:
    cfg = base_config("fmu", "free")
    r = start_row(crossing)
    if what == "position":  # the plant 2 degrees off the trajectory start on q1
        cfg["fmu"]["q0"] = [float(r[7]) + np.radians(2.0), float(r[8])]
    else:                   # the right angles, the other assembly mode
        cfg["fmu"]["assembly_mode0"] = 1 if r[13] < 0 else -1
    run = run_bench(write_toml(tmp_path / "c.toml", cfg), crossing, tmp_path / "m.csv")
    assert run.returncode == 4, run.stderr
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    # a run that fails before its first cycle writes no log and prints the failure, not stats
    assert not run.log_path.exists() and "no log written" in run.stderr, run.stderr
    assert "cycles" not in run.stderr, run.stderr


GOOD = base_config("fmu", "free")


def _without(section: str, key: str) -> dict:
    cfg = base_config("fmu", "free")
    del cfg[section][key]
    return cfg


def _with(section: str, key: str, value: object) -> dict:
    cfg = base_config("fmu", "free")
    cfg[section][key] = value
    return cfg


BAD_CONFIGS = {
    "unknown key": (_with("controller", "wn_typo", 3.0), ["[controller] wn_typo", "unknown key"]),
    "unknown section": ({**base_config("fmu", "free"), "extra": {"a": 1}}, ["unknown section [extra]"]),
    "missing gains": (_without("controller", "wn"), ["[controller] wn", "missing"]),
    "missing zeta": (_without("controller", "zeta"), ["[controller] zeta", "missing"]),
    "missing variant": (_without("controller", "variant"), ["[controller] variant", "missing"]),
    "missing backend": (_without("run", "backend"), ["[run] backend", "missing"]),
    "wrong unit": (_with("run", "period", "1 m"), ["[run] period", "unit 'm' is wrong"]),
    "wrong unit gain": (_with("controller", "wn", "60 N.m"), ["[controller] wn", "unit 'N.m'"]),
    "out of range": (_with("controller", "zeta", -1.0), ["[controller] zeta", "out of range"]),
    "period range": (_with("run", "period", "1 s"), ["[run] period", "out of range"]),
    "bad choice": (_with("run", "timing", "fast"), ["[run] timing", "realtime, free"]),
    "bad type": (_with("run", "settle", True), ["[run] settle", "number"]),
    "hysteresis": (_with("controller", "kappa_off", 0.3), ["kappa_off"]),
    "both gain forms": (_with("controller", "kp", 3600.0), ["kp", "not both"]),
    "stale steps": (_with("controller", "stale_steps", -3), ["[controller] stale_steps = -3", "out of range"]),
    "stale speed unit": (_with("controller", "stale_qd_ref_min", "0.1 m"),
                         ["[controller] stale_qd_ref_min", "unit 'm'"]),
    # 20 periods of 1 ms at 0.001 rad/s = 2e-5 rad: under one count of the 17-bit encoders
    "stale check below one count": (_with("controller", "stale_qd_ref_min", "0.001 rad/s"),
                                    ["[controller] stale_steps = 20", "not more than one encoder count"]),
}


@pytest.mark.parametrize("name", sorted(BAD_CONFIGS))
def test_bad_config_rejected_naming_the_key(crossing: Path, tmp_path: Path, name: str) -> None:
    cfg, words = BAD_CONFIGS[name]
    path = write_toml(tmp_path / "bad.toml", cfg)
    log = tmp_path / "never.csv"
    run = run_bench(path, crossing, log)
    assert run.returncode == 2, run.stderr
    assert str(path) in run.stderr
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    assert not log.exists(), "the log was opened: validation came too late"


def test_toml_syntax_error_names_the_line(crossing: Path, tmp_path: Path) -> None:
    path = tmp_path / "syntax.toml"
    path.write_text('[run]\nbackend = "fmu"\nperiod = = 1\n')
    run = run_bench(path, crossing, tmp_path / "never.csv")
    assert run.returncode == 2 and f"{path}:3" in run.stderr, run.stderr


@pytest.mark.parametrize("where", ["comment", "string", "multi-line string"])
def test_non_ascii_config_rejected_naming_line_and_column(crossing: Path, tmp_path: Path,
                                                          where: str) -> None:
    """Any byte >= 0x80 is refused before toml++ 3.3.0 sees it: the multi-line string case
    reaches __builtin_unreachable() inside it (marzer/tomlplusplus#190)."""
    path = write_toml(tmp_path / "base.toml", base_config("fmu", "free"))
    text = path.read_bytes()
    extra = {"comment": b"# r\xc3\xa9glage\n", "string": b'# x\nname = "\xc2\xb5s"\n',
             "multi-line string": b'# x\ns = """\\\n\xc2\xa7"""\n'}[where]
    path.write_bytes(extra + text)
    log = tmp_path / "never.csv"
    run = run_bench(path, crossing, log)
    line, col = (1, 4) if where == "comment" else (2, 9) if where == "string" else (3, 1)
    assert run.returncode == 2, run.stderr
    assert f"{path}:{line}: column {col}: byte 0x" in run.stderr and "not ASCII" in run.stderr, run.stderr
    assert not log.exists()


def _corrupt(crossing: Path, tmp: Path, how: str) -> tuple[Path, str]:
    lines = crossing.read_text().splitlines()
    hdr = next(i for i, ln in enumerate(lines) if ln.startswith("t,"))
    row = hdr + 10  # a data line; file lines count from 1
    if how == "header":
        lines[hdr] = lines[hdr].replace("kappa", "kapa")
        where = f":{hdr + 1}"
    elif how == "not a number":
        cells = lines[row].split(",")
        cells[2] = "abc"
        lines[row] = ",".join(cells)
        where = f":{row + 1}"
    elif how == "period":
        cells = lines[row].split(",")
        cells[0] = repr(float(cells[0]) + 0.0004)
        lines[row] = ",".join(cells)
        where = f":{row + 1}"
    else:  # q not the IGM of (x, y)
        cells = lines[row].split(",")
        cells[7] = repr(float(cells[7]) + 0.05)
        lines[row] = ",".join(cells)
        where = f":{row + 1}"
    p = tmp / f"bad-{how.replace(' ', '-')}.csv"
    p.write_text("\n".join(lines) + "\n")
    return p, where


@pytest.mark.parametrize("how", ["header", "not a number", "period", "igm"])
def test_bad_trajectory_rejected_naming_the_line(crossing: Path, tmp_path: Path, how: str) -> None:
    traj, where = _corrupt(crossing, tmp_path, how)
    cfg = write_toml(tmp_path / "c.toml", base_config("fmu", "free"))
    log = tmp_path / "never.csv"
    run = run_bench(cfg, traj, log)
    assert run.returncode == 2, run.stderr
    assert f"{traj}{where}" in run.stderr, run.stderr
    assert not log.exists()


def test_command_line_is_checked(tmp_path: Path) -> None:
    p = subprocess.run([str(BENCH), "--config", "x.toml"], capture_output=True, text=True, timeout=10)
    assert p.returncode == 2 and "required" in p.stderr
    p = subprocess.run([str(BENCH), "--frobnicate"], capture_output=True, text=True, timeout=10)
    assert p.returncode == 2 and "--frobnicate" in p.stderr


def test_free_running_waits_for_a_slow_log_writer(tmp_path: Path) -> None:
    """Free running has no deadline: when the log ring is full the loop waits for the writer
    instead of stopping with fault 109 (log overflow). The log is a FIFO read slowly by the test
    (a slow disk), the ring is the smallest allowed (1024 records), the run ~10 000 cycles: it
    completes with every row logged and nothing dropped."""
    import os
    import threading
    from .bench_trajectory import write_crossing

    traj = write_crossing(tmp_path / "long.csv", duration=10.0)
    cfg = base_config("fmu", "free")
    cfg["run"]["log_capacity"] = 1024
    path = write_toml(tmp_path / "slow.toml", cfg)
    fifo, copy = tmp_path / "log.fifo", tmp_path / "log.csv"
    os.mkfifo(fifo)

    def slow_reader() -> None:  # ~3 MB/s, well below the loop's ~40 000 rows/s
        with open(fifo, "rb") as src, open(copy, "wb") as dst:
            while chunk := src.read(16384):
                dst.write(chunk)
                time.sleep(0.005)

    reader = threading.Thread(target=slow_reader, daemon=True)
    reader.start()
    p = subprocess.run([str(BENCH), "--config", str(path), "--trajectory", str(traj), "--log", str(fifo)],
                       capture_output=True, text=True, timeout=RUN_TIMEOUT)
    if reader.is_alive() and not copy.exists():  # the bench never opened the log: unblock the reader
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
    reader.join(timeout=60)
    run = Run(p.returncode, p.stderr, copy)
    assert p.returncode == 0, p.stderr
    log = check_log_complete(run)
    assert log["t"][-1] >= 10.0 and np.all(log["fault_code"] == 0)
    trailer = run.trailer()
    assert "log_dropped 0" in trailer and any(ln.startswith("result completed") for ln in trailer), trailer
