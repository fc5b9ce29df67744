"""Running fivebar-bench and the virtual drives from the tests: configs, ports, logs."""
from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import time
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from co_sim.log import COLUMNS, read_csv

REPO = Path(__file__).resolve().parents[3]
BENCH = REPO / "build" / "bin" / "fivebar-bench"
FMU = REPO / "build" / "fmu" / "FiveBar.fmu"
BENCH_DIR = REPO / "controller" / "bench"
PY = sys.executable
RUN_TIMEOUT = 60.0  # s, any single bench run (the longest takes ~2 s)


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(int(v))
    if isinstance(v, float):
        return repr(float(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML for {v!r}")


def write_toml(path: Path, sections: dict[str, dict[str, Any]]) -> Path:
    """A TOML file from {section: {key: value}}; dict values become sub-tables, lists of dicts
    arrays of tables."""
    lines: list[str] = []

    def is_tables(v: Any) -> bool:
        return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)

    def emit(name: str, table: dict[str, Any], header: str = "[{}]") -> None:
        lines.append(header.format(name))
        subs = {k: v for k, v in table.items() if isinstance(v, dict)}
        arrays = {k: v for k, v in table.items() if is_tables(v)}
        for k, v in table.items():
            if not isinstance(v, dict) and not is_tables(v):
                key = k if k.replace("_", "").isalnum() else json.dumps(k)
                lines.append(f"{key} = {toml_value(v)}")
        for k, v in subs.items():
            emit(f"{name}.{k}", v)
        for k, v in arrays.items():  # [[name.k]] array of tables
            for item in v:
                emit(f"{name}.{k}", item, "[[{}]]")

    for name, table in sections.items():
        emit(name, table)
    path.write_text("\n".join(lines) + "\n")
    return path


def base_config(backend: str = "fmu", timing: str = "free") -> dict[str, dict[str, Any]]:
    """The shipped sil.toml / cia402.toml settings as dicts, to vary in tests."""
    cfg: dict[str, dict[str, Any]] = {
        "run": {"backend": backend, "timing": timing, "period": "1 ms", "stats_interval": "1 s",
                "settle": "0.2 s", "ramp_down": "20 ms"},
        "start": {"position_tolerance": "0.5 deg"},
        "controller": {"variant": "multimodel", "wn": "60 rad/s", "zeta": 1.0, "kappa_on": 0.25,
                       "kappa_off": 0.2, "blend": True, "tau_max": "1.5 N.m"},
    }
    if backend == "fmu":
        cfg["fmu"] = {"path": str(FMU), "delay_steps": 1, "encoder_counts": 131072,
                      "velocity": "difference", "parameters": {"encoder.countsPerRev": 0}}
    else:
        cfg["cia402"] = {"transport": "udp", "udp_port": 0, "udp_peer_port": 0, "node_ids": [1, 2],
                         "counts_per_rev": 131072, "gear_ratio": 1.0, "max_torque": "1.5 N.m",
                         # generous waits: the Python drives stall on a loaded machine
                         "heartbeat_period": "20 ms", "heartbeat_timeout": "300 ms",
                         "sdo_timeout": "500 ms", "boot_timeout": "10 s", "enable_timeout": "2 s",
                         "tpdo_timeout": "200 ms", "tpdo_max_missed": 3,
                         # the drives' heartbeat consumer: 3 x 10 ms on a bench; here the
                         # loaded machine stalls both sides for tens of ms
                         "drive_heartbeat_timeout": "500 ms"}
    return cfg


def free_udp_ports(n: int = 2) -> list[int]:
    """n free UDP ports on 127.0.0.1 (bound then released)."""
    socks, ports = [], []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
        ports.append(s.getsockname()[1])
    for s in socks:
        s.close()
    return ports


@dataclass
class Run:
    returncode: int
    stderr: str
    log_path: Path

    def log(self) -> dict[str, np.ndarray]:
        return read_csv(self.log_path)

    def trailer(self) -> list[str]:
        return [ln[2:] for ln in self.log_path.read_text().splitlines() if ln.startswith("# ")]

    def data_lines(self) -> list[str]:
        return [ln for ln in self.log_path.read_text().splitlines()[1:] if not ln.startswith("#")]


def run_bench(config: Path, trajectory: Path, log: Path, timeout: float = RUN_TIMEOUT) -> Run:
    p = subprocess.run([str(BENCH), "--config", str(config), "--trajectory", str(trajectory),
                        "--log", str(log)], capture_output=True, text=True, timeout=timeout)
    return Run(p.returncode, p.stderr, log)


def assert_config_refused(cfg: dict[str, dict[str, Any]], words: list[str], trajectory: Path,
                          tmp: Path) -> None:
    """The bench refuses cfg at load (exit 2), naming the file and each of words, and writes no log."""
    path = write_toml(tmp / "bad.toml", cfg)
    run = run_bench(path, trajectory, tmp / "never.csv")
    assert run.returncode == 2, run.stderr
    assert str(path) in run.stderr
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    assert not (tmp / "never.csv").exists()


def start_row(trajectory: Path) -> np.ndarray:
    for ln in trajectory.read_text().splitlines():
        if ln and not ln.startswith("#") and not ln.startswith("t,"):
            return np.array([float(v) for v in ln.split(",")])
    raise ValueError(f"{trajectory}: no data row")


class Drives:
    """The virtual drives process (python -m controller.bench.virtual_drives)."""

    def __init__(self, tmp: Path, port: int, peer_port: int, q0: tuple[float, float],
                 assembly_mode: int, extra: list[str] | None = None) -> None:
        self.events_path = tmp / f"drive-events-{port}.jsonl"
        cmd = [PY, "-m", "controller.bench.virtual_drives", "--port", str(port), "--peer-port",
               str(peer_port), "--fmu", str(FMU), "--q0", repr(float(q0[0])), repr(float(q0[1])),
               "--assembly-mode", str(assembly_mode), "--events", str(self.events_path),
               "--max-time", "120"] + (extra or [])
        self.proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env={**os.environ, "PYTHONPATH": str(REPO)})
        ready, _, _ = select.select([self.proc.stdout], [], [], 60.0)
        line = self.proc.stdout.readline() if ready else ""
        if line.strip() != "ready":
            self.proc.kill()
            raise RuntimeError(f"virtual drives did not start: {line!r} {self.proc.stderr.read()}")

    def stop(self) -> list[dict[str, Any]]:
        """Terminate the process; its events (the last one: 'exit' with final states/torques)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if self.proc.returncode != 0:
            raise RuntimeError(f"virtual drives exited {self.proc.returncode}: {self.proc.stderr.read()}")
        return [json.loads(ln) for ln in self.events_path.read_text().splitlines()]


@contextmanager
def drives_for(tmp: Path, cfg: dict[str, dict[str, Any]], trajectory: Path,
               extra: list[str] | None = None, q_offset: tuple[float, float] = (0.0, 0.0)
               ) -> Iterator[Drives]:
    """Virtual drives at the trajectory's start pose (plus q_offset), ports written into cfg."""
    mport, dport = free_udp_ports(2)
    cfg["cia402"]["udp_port"], cfg["cia402"]["udp_peer_port"] = mport, dport
    r = start_row(trajectory)
    q0 = (r[7] + q_offset[0], r[8] + q_offset[1])
    d = Drives(tmp, dport, mport, q0, 1 if r[13] > 0 else -1, extra)
    try:
        yield d
    finally:
        if d.proc.poll() is None:
            d.proc.kill()
            d.proc.wait()


def run_on_drives(tmp: Path, cfg: dict[str, dict[str, Any]], trajectory: Path,
                  extra: list[str] | None = None, name: str = "hil", settle: float = 0.0,
                  q_offset: tuple[float, float] = (0.0, 0.0)) -> tuple[Run, list[dict[str, Any]]]:
    """One bench run (config and log tmp/NAME.toml, tmp/NAME.csv) against fresh virtual drives,
    which are stopped settle seconds after it (time for their own watchdogs to act); the run
    and the drives' events."""
    with drives_for(tmp, cfg, trajectory, extra, q_offset) as d:
        run = run_bench(write_toml(tmp / f"{name}.toml", cfg), trajectory, tmp / f"{name}.csv")
        if settle > 0:
            time.sleep(settle)
        events = d.stop()
    return run, events


def check_log_complete(run: Run, period: float = 1e-3, allow_skips: bool = False
                       ) -> dict[str, np.ndarray]:
    """Contract columns, one row per cycle, the trailer written at close. Rows are one period
    apart; with real drives (allow_skips) an overrun skips whole periods of trajectory time,
    and the gaps must add up to the trailer's 'skipped' count."""
    header = run.log_path.read_text().splitlines()[0].split(",")
    assert tuple(header[:len(COLUMNS)]) == COLUMNS and header[len(COLUMNS):] == ["mode_est", "mode_conf",
                                                                                 "mode_sensor"], header
    log = run.log()
    t = log["t"]
    assert len(t) > 0, "empty log"
    tr = run.trailer()
    assert any(ln.startswith("result ") for ln in tr), f"no result line in the trailer: {tr}"
    stats = [ln for ln in tr if ln.startswith("stats cycles")]
    assert stats, f"no stats in the trailer: {tr}"
    steps = np.diff(t) / period
    assert np.allclose(steps, np.round(steps), atol=1e-6) and np.all(np.round(steps) >= 1), \
        "rows are not whole periods apart"
    skipped = int(stats[0].split("skipped ")[1].split()[0])
    gaps = int(np.round(steps).sum()) - len(steps)
    if allow_skips:
        assert gaps <= skipped, f"{gaps} periods missing from the log, {skipped} skipped"
    else:
        assert gaps == 0, f"{gaps} periods missing from the log"
    return log


def crossed(log: dict[str, np.ndarray]) -> bool:
    k = log["kappa"]
    return bool(np.sign(k[0]) != np.sign(k[-1]) and np.all(np.isfinite(k)))


def tracking_error_mm(log: dict[str, np.ndarray]) -> np.ndarray:
    return np.hypot(log["x"] - log["x_ref"], log["y"] - log["y_ref"]) * 1e3

