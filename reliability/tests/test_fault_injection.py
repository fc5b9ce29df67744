"""Fault injection in closed loop: the bench runtime (software in the loop, free running) on a
crossing, with one fault injected mid-trajectory. Each fault must end in a defined state: the
exit status of a fault, zero torque from the fault's row on, the fault code latched, the log
complete (one row per cycle up to the fault, the trailer naming the fault).

Plant faults come from reliability/fault_fmu/fault_shim.c, packed with the real plant into a
copy of FiveBar.fmu (FIVEBAR_FAULT chooses the fault); the killed drive is the virtual CiA 402
drives process killed with SIGKILL while the robot moves.
"""
from __future__ import annotations

import os
import signal
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from controller.bench.tests.bench_trajectory import write_crossing
from controller.bench.tests.harness import (BENCH, FMU, Run, base_config, check_log_complete, crossed,
                                            drives_for, write_toml)

ROOT = Path(__file__).resolve().parents[2]
SHIM = ROOT / "build" / "reliability" / "fault_fmu" / "FiveBar.so"
T_FAULT = 0.3  # s: the middle of the 0.6 s crossing (kappa = 0 there)

# fault -> (FIVEBAR_FAULT, extra plant parameters, expected fault code, words in the message)
FAULTS = {
    "solver failure (huge torque)": ("torque@0.3:1e12", {"drive.tauMax": 1e300}, 108, ["fmi2DoStep", "failed"]),
    "encoder NaN": ("nan@0.3", {}, 105, ["q[1]", "nan"]),
    # a 0.2 rad slip in one period reads as 200 rad/s with difference velocity: velocity limit
    "encoder slip (controller fault)": ("jump@0.3:0.2", {}, 4, ["controller", "velocity"]),
    "lost sample": ("lose@0.3", {}, 108, ["fmi2GetReal failed"]),
}
# A frozen measurement (finite values that stop changing): the controller's stale check (fault 11)
STALE = ("stale@0.3", {}, 11, ["controller", "stale measurement", "readings in a row"])


@pytest.fixture(scope="module")
def crossing(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_crossing(tmp_path_factory.mktemp("traj") / "crossing.csv")


@pytest.fixture(scope="module")
def fault_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """FiveBar.fmu with the shim as its binary and the real plant beside it."""
    for p in (SHIM, FMU, BENCH):
        if not p.exists():
            pytest.fail(f"{p} is missing: run `make build`")
    out = tmp_path_factory.mktemp("fmu") / "FiveBar-fault.fmu"
    so = "binaries/linux64/FiveBar.so"
    with zipfile.ZipFile(FMU) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == so:
                dst.writestr("binaries/linux64/FiveBar_real.so", data)
                dst.writestr(so, SHIM.read_bytes())
            else:
                dst.writestr(item, data)
    return out


def run_with_fault(tmp: Path, traj: Path, fmu: Path, spec: str, params: dict) -> Run:
    cfg = base_config("fmu", "free")
    cfg["fmu"]["path"] = str(fmu)
    cfg["fmu"]["parameters"].update(params)
    path = write_toml(tmp / "fault.toml", cfg)
    log = tmp / "fault.csv"
    p = subprocess.run([str(BENCH), "--config", str(path), "--trajectory", str(traj), "--log", str(log)],
                       capture_output=True, text=True, timeout=120, env={**os.environ, "FIVEBAR_FAULT": spec})
    return Run(p.returncode, p.stderr, log)


def check_defined_stop(run: Run, code: int | None, t_fault: float) -> dict[str, np.ndarray]:
    """Exit 1, log complete, fault latched from its first row, zero torque from there on."""
    assert run.returncode == 1, f"exit {run.returncode}: {run.stderr}"
    log = check_log_complete(run)
    fc = log["fault_code"]
    assert np.any(fc != 0), "no fault in the log"
    first = int(np.argmax(fc != 0))
    if code is not None:
        assert fc[first] == code, (fc[first], run.stderr)
    assert np.all(fc[first:] == fc[first]), "fault code not latched"
    assert log["t"][first] >= t_fault - 1e-9, "fault before the injection"
    assert np.all(log["tau1"][first:] == 0.0) and np.all(log["tau2"][first:] == 0.0), \
        "torque not zero from the fault on"
    assert log["t"][-1] < 0.6 + 0.2, "the run went on after the fault"
    result = [ln for ln in run.trailer() if ln.startswith("result ")]
    assert result and result[0].startswith(f"result fault fault_code={int(fc[first])} "), result
    return log


def test_shim_without_fault_is_transparent(tmp_path: Path, crossing: Path, fault_fmu: Path) -> None:
    """Baseline: the shim itself changes nothing (the run completes and crosses)."""
    run = run_with_fault(tmp_path, crossing, fault_fmu, "", {})
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log) and np.all(log["fault_code"] == 0)


def test_bad_fault_spec_is_refused(tmp_path: Path, crossing: Path, fault_fmu: Path) -> None:
    run = run_with_fault(tmp_path, crossing, fault_fmu, "meltdown@1", {})
    assert run.returncode == 3 and "FIVEBAR_FAULT" in run.stderr, run.stderr


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_plant_fault_ends_in_a_defined_state(tmp_path: Path, crossing: Path, fault_fmu: Path,
                                             name: str) -> None:
    spec, params, code, words = FAULTS[name]
    run = run_with_fault(tmp_path, crossing, fault_fmu, spec, params)
    log = check_defined_stop(run, code, T_FAULT)
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    # everything before the injection is a normal run: no fault, torques within the limit
    before = log["t"] < T_FAULT - 1e-9
    assert np.all(log["fault_code"][before] == 0)
    assert np.all(np.abs(log["tau1"][before]) <= 1.5) and np.all(np.abs(log["tau2"][before]) <= 1.5)


def test_stale_measurement_is_detected(tmp_path: Path, crossing: Path, fault_fmu: Path) -> None:
    """Encoders frozen at t = 0.3 s (the crossing, where the joints are momentarily at rest):
    the controller's stale check (default on) trips once the reference moves again."""
    spec, params, code, words = STALE
    run = run_with_fault(tmp_path, crossing, fault_fmu, spec, params)
    log = check_defined_stop(run, code, T_FAULT)
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    first = int(np.argmax(log["fault_code"] != 0))
    assert log["t"][first] < T_FAULT + 0.1, f"detected late, at t = {log['t'][first]}"


def test_killed_virtual_drive_ends_in_a_defined_state(tmp_path: Path, crossing: Path) -> None:
    """SIGKILL the virtual drives while the robot moves: heartbeat / TPDO loss, zero torque."""
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(tpdo_timeout="10 ms", heartbeat_period="10 ms", heartbeat_timeout="30 ms")
    cfg["run"]["stats_interval"] = "10 ms"  # progress lines "t=... s" on stderr: when to kill
    log = tmp_path / "killed.csv"
    lines: list[str] = []
    with drives_for(tmp_path, cfg, crossing) as d:
        path = write_toml(tmp_path / "hil.toml", cfg)
        bench = subprocess.Popen([str(BENCH), "--config", str(path), "--trajectory", str(crossing),
                                  "--log", str(log)], stderr=subprocess.PIPE, text=True)
        t_kill = None
        for line in bench.stderr:  # blocks on the bench's own progress, no timing guess
            lines.append(line)
            if "t=" in line and float(line.split("t=")[1].split()[0]) >= 0.2:
                t_kill = float(line.split("t=")[1].split()[0])
                d.proc.send_signal(signal.SIGKILL)
                d.proc.wait()
                break
        assert t_kill is not None, "the run ended before the drives could be killed:\n" + "".join(lines)
        _, err = bench.communicate(timeout=60)
    run = Run(bench.returncode, "".join(lines) + err, log)
    log_ = check_defined_stop(run, None, 0.0)
    first = int(np.argmax(log_["fault_code"] != 0))
    assert log_["fault_code"][first] in (103, 104), (log_["fault_code"][first], run.stderr)
    assert t_kill - 0.05 <= log_["t"][first] < 0.6, (t_kill, log_["t"][first])
