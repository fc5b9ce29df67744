"""Fail-safe behaviour of fivebar-bench with the cia402 backend against the virtual drives:
the drives' own reaction when the master dies (kill -9, with and without their heartbeat
consumer), every stop signal, SIGPIPE from a log FIFO whose reader left, a SIGSEGV in the
test build, the CAN controller going error-passive or bus-off, and the log rules (NAME.partial until the end; a run that fails before its first
cycle never replaces the previous log)."""
from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ..virtual_drives.drives import Injection
from .harness import (BENCH, REPO, RUN_TIMEOUT, Run, base_config, check_log_complete, drives_for,
                      run_bench, run_on_drives, write_toml)

CRASHTEST = REPO / "build" / "bin" / "fivebar-bench-crashtest"


def _realtime_cfg() -> dict:
    """Real-time cycle at 250 Hz (the Python drives are too slow for 1 kHz on this machine)."""
    cfg = base_config("cia402", "realtime")
    cfg["run"]["period"] = "4 ms"
    cfg["cia402"].update(tpdo_window=0.9, tpdo_max_missed=10)
    return cfg


def _start(binary: Path, config: Path, traj: Path, log: Path, env: dict | None = None
           ) -> subprocess.Popen:
    return subprocess.Popen([str(binary), "--config", str(config), "--trajectory", str(traj),
                             "--log", str(log)], stderr=subprocess.PIPE, text=True,
                            env={**os.environ, **(env or {})})


def _wait_rows(p: subprocess.Popen, partial: Path, rows: int) -> None:
    deadline = time.monotonic() + RUN_TIMEOUT
    while time.monotonic() < deadline and p.poll() is None:
        if partial.exists() and partial.read_text().count("\n") > rows:
            return
        time.sleep(0.005)
    raise AssertionError(f"the run ended or stalled before {rows} rows: {p.poll()}")


def _enabled_torque(events: list[dict]) -> list[float]:
    return events[-1]["torque"]


def _kill_9_mid_crossing(tmp_path: Path, cfg: dict, crossing: Path, log: Path,
                         timeout: float) -> tuple[float, list[dict]]:
    """Run the bench on the virtual drives, kill -9 it mid-crossing (torque on), give the
    drives timeout + 0.4 s to react; returns the kill instant and the drives' events."""
    with drives_for(tmp_path, cfg, crossing) as d:
        p = _start(BENCH, write_toml(log.with_suffix(".toml"), cfg), crossing, log)
        _wait_rows(p, log.with_name(log.name + ".partial"), 60)  # ~0.24 s: mid-crossing
        t_kill = time.monotonic()
        p.kill()
        p.wait(timeout=10)
        time.sleep(timeout + 0.4)
        events = d.stop()
    assert p.returncode == -signal.SIGKILL
    return t_kill, events


@pytest.mark.parametrize("consumer", [True, False], ids=["heartbeat-consumer", "no-consumer"])
def test_kill_9_mid_crossing(crossing: Path, tmp_path: Path, consumer: bool) -> None:
    """SIGKILL cannot be handled: with 0x1016 configured the drives quick-stop on their own
    within the consumer timeout; left out, they keep the last torque (a real drive does)."""
    cfg = _realtime_cfg()
    timeout = 0.1
    cfg["cia402"].update(master_heartbeat_period="20 ms",
                         drive_heartbeat_timeout=f"{timeout * 1e3:.0f} ms" if consumer else "0 ms")
    log = tmp_path / "k.csv"
    t_kill, events = _kill_9_mid_crossing(tmp_path, cfg, crossing, log, timeout)
    assert not log.exists() and log.with_name("k.csv.partial").exists(), "killed: only the .partial"
    assert "# result" not in log.with_name("k.csv.partial").read_text()
    lost = [e for e in events if e["event"] == "master-lost"]
    end = events[-1]
    if consumer:
        assert sorted(e["node"] for e in lost) == [1, 2], lost
        for e in lost:
            after_hb = e["t_reaction"] - e["t_last_master_heartbeat"]
            after_kill = e["t_reaction"] - t_kill
            # never early; late by at most the watchdog's scheduling on this loaded machine
            assert timeout <= after_hb <= timeout + 0.1, (after_hb, e)
            assert after_kill <= timeout + 0.1, (after_kill, e)
            assert e["torque_before"] != 0.0 and e["torque_after"] == 0.0, e
            print(f"node {e['node']}: quick stop {after_kill * 1e3:.1f} ms after kill -9, "
                  f"{after_hb * 1e3:.1f} ms after the last master heartbeat (timeout {timeout * 1e3:.0f} ms)")
        assert all(s != "Operation Enabled" for s in end["states"]), end
        assert end["torque"] == [0.0, 0.0], end
    else:
        assert lost == [], lost
        assert end["states"] == ["Operation Enabled"] * 2, end
        assert all(tq != 0.0 for tq in end["torque"]), f"the last torque is kept: {end}"


def test_kill_9_rpdo_deadline_monitor_stops_the_drives(crossing: Path, tmp_path: Path) -> None:
    """No heartbeat consumer, but RPDO1 deadline monitoring (rpdo_timeout = 100 ms: the master
    writes 0x1400:5, CiA 301's RPDO event timer): after kill -9 the drives stop on the missing
    RPDOs alone (EMCY 0x8250, then 0x6007 = quick stop). test_kill_9_mid_crossing[no-consumer]
    is the same run without the monitor: the torque is kept."""
    cfg = _realtime_cfg()
    timeout = 0.1
    cfg["cia402"].update(master_heartbeat_period="20 ms", drive_heartbeat_timeout="0 ms",
                         abort_connection_option=3, rpdo_timeout=f"{timeout * 1e3:.0f} ms")
    log = tmp_path / "r.csv"
    t_kill, events = _kill_9_mid_crossing(tmp_path, cfg, crossing, log, timeout)
    assert [e for e in events if e["event"] == "master-lost"] == []  # no consumer configured
    stops = [e for e in events if e["event"] == "rpdo-timeout"]
    assert sorted(e["node"] for e in stops) == [1, 2], stops
    for e in stops:
        assert timeout <= e["t_reaction"] - e["t_last_rpdo"] <= timeout + 0.1, e
        assert e["t_reaction"] - t_kill <= timeout + 0.1, e
        assert e["torque_before"] != 0.0 and e["torque_after"] == 0.0, e
        print(f"node {e['node']}: RPDO timeout stop {(e['t_reaction'] - t_kill) * 1e3:.1f} ms "
              f"after kill -9 (timeout {timeout * 1e3:.0f} ms)")
    end = events[-1]
    assert all(s != "Operation Enabled" for s in end["states"]) and end["torque"] == [0.0, 0.0], end


def _disabled(events: list[dict]) -> None:
    end = events[-1]
    assert end["event"] == "exit" and end["torque"] == [0.0, 0.0], end
    assert all(s != "Operation Enabled" for s in end["states"]), end


@pytest.mark.parametrize("sig", [signal.SIGHUP, signal.SIGQUIT], ids=["SIGHUP", "SIGQUIT"])
def test_stop_signals_disable_the_drives(crossing: Path, tmp_path: Path, sig: int) -> None:
    cfg = _realtime_cfg()
    log = tmp_path / "s.csv"
    with drives_for(tmp_path, cfg, crossing) as d:
        p = _start(BENCH, write_toml(tmp_path / "s.toml", cfg), crossing, log)
        _wait_rows(p, log.with_name("s.csv.partial"), 50)
        p.send_signal(sig)
        _, err = p.communicate(timeout=RUN_TIMEOUT)
        events = d.stop()
    run = Run(p.returncode, err, log)
    name = signal.Signals(sig).name
    assert run.returncode == 1 and name in err, err
    data = check_log_complete(run, 4e-3, allow_skips=True)
    assert data["fault_code"][-1] == 107 and data["tau1"][-1] == 0.0 and data["tau2"][-1] == 0.0
    _disabled(events)


def test_sigpipe_from_a_log_fifo_whose_reader_left(crossing: Path, tmp_path: Path) -> None:
    """SIGPIPE is ignored: the write fails with EPIPE, the run stops (fault 109) with the drives
    disabled; the rows the reader took are every cycle from the start."""
    cfg = _realtime_cfg()
    fifo = tmp_path / "log.fifo"
    os.mkfifo(fifo)
    got: list[str] = []

    def reader() -> None:
        with open(fifo) as f:
            for line in f:
                got.append(line)
                if len(got) > 40:
                    return  # the reader goes away

    with drives_for(tmp_path, cfg, crossing) as d:
        th = threading.Thread(target=reader, daemon=True)
        th.start()
        p = _start(BENCH, write_toml(tmp_path / "p.toml", cfg), crossing, fifo)
        _, err = p.communicate(timeout=RUN_TIMEOUT)
        th.join(timeout=10)
        events = d.stop()
    assert p.returncode == 1, (p.returncode, err)
    assert "fault 109" in err and "Broken pipe" in err, err
    rows = [ln for ln in got[1:] if not ln.startswith("#")]
    t = np.array([float(ln.split(",")[0]) for ln in rows])
    assert len(t) >= 30 and t[0] == 0.0
    steps = np.diff(t) / 4e-3
    assert np.all(np.round(steps) >= 1) and np.allclose(steps, np.round(steps), atol=1e-6)
    _disabled(events)


def test_sigsegv_sends_the_disable_frames(crossing: Path, tmp_path: Path) -> None:
    """The test build raises SIGSEGV at t = 0.2 s: the handler sends disable voltage at zero
    torque, a SYNC and NMT pre-operational before the process dies by the signal."""
    cfg = _realtime_cfg()
    cfg["cia402"]["drive_heartbeat_timeout"] = "0 ms"  # so only the handler can stop the drives
    log = tmp_path / "c.csv"
    with drives_for(tmp_path, cfg, crossing) as d:
        p = _start(CRASHTEST, write_toml(tmp_path / "c.toml", cfg), crossing, log,
                   {"FIVEBAR_BENCH_CRASH_AT": "0.2"})
        _, err = p.communicate(timeout=RUN_TIMEOUT)
        time.sleep(0.2)
        events = d.stop()
    assert p.returncode == -signal.SIGSEGV, (p.returncode, err)
    assert "fatal signal" in err, err
    _disabled(events)
    after = [e for e in events if e["event"] == "nmt" and e["command"] == 0x80]
    assert sorted(e["target"] for e in after) == [1, 2], "NMT pre-operational to each drive"
    partial = log.with_name("c.csv.partial")
    assert not log.exists() and partial.exists()
    t = [float(ln.split(",")[0]) for ln in partial.read_text().splitlines()[1:] if ln and ln[0] != "#"]
    # the writer flushes whenever the ring is empty: the file holds the rows up to the crash
    assert t and 0.15 <= t[-1] < 0.2 + 1e-9, t[-3:]


@pytest.mark.parametrize("state", ["error-passive", "bus-off"])
def test_can_controller_error_states_are_faults_naming_the_state(crossing: Path, tmp_path: Path,
                                                                 state: str) -> None:
    """The bus model reports the master's controller error-passive or bus-off at t = 0.2 s as
    SocketCAN error frames: the master stops at once (fault 108) naming the state, log complete.
    Error-passive still carries frames: the master's disable reaches the drives. Bus-off carries
    none: the drives' heartbeat consumers stop them within their timeout."""
    cfg = _realtime_cfg()
    timeout = 0.1
    cfg["cia402"].update(master_heartbeat_period="20 ms", drive_heartbeat_timeout=f"{timeout * 1e3:.0f} ms")
    run, events = run_on_drives(tmp_path, cfg, crossing, ["--fault", f"{state}@0.2"], "e",
                                settle=timeout + 0.4)
    named = {"error-passive": "controller error-passive (transmit", "bus-off": "controller bus-off"}[state]
    assert run.returncode == 1 and "fault 108" in run.stderr and named in run.stderr, run.stderr
    data = check_log_complete(run, 4e-3, allow_skips=True)
    assert data["fault_code"][-1] == 108 and data["tau1"][-1] == 0.0 and data["tau2"][-1] == 0.0
    injected = next(e for e in events if e["event"] == "inject")
    syncs_after = events[-1]["syncs"] - injected["sync"]
    lost = [e for e in events if e["event"] == "master-lost"]
    if state == "error-passive":
        # seen at once: the cycle it came in, then cia_disable's 5 SYNCs (plus one in flight)
        assert syncs_after <= 7, (syncs_after, injected, events[-1])
        assert lost == [], lost  # the master disabled them itself
    else:
        assert syncs_after == 0, (syncs_after, injected)  # nothing from the master reaches the bus
        assert sorted(e["node"] for e in lost) == [1, 2], lost
        for e in lost:
            after_hb = e["t_reaction"] - e["t_last_master_heartbeat"]
            assert timeout <= after_hb <= timeout + 0.1 and e["torque_after"] == 0.0, e
    _disabled(events)


def test_controller_state_injection_takes_no_node() -> None:
    """The virtual drives' --fault for the master's controller: a node or a cycle count would be
    silently meaningless, so it is refused naming the argument."""
    assert Injection.parse("bus-off@0.3", (1, 2)).kind == "bus-off"
    for text in ("bus-off@0.3:2", "error-passive@0.1x3"):
        with pytest.raises(ValueError, match=f"--fault '{text}'.*no node, no cycle count"):
            Injection.parse(text, (1, 2))


@pytest.mark.parametrize("what", ["fmu path", "fmu parameter"])
def test_failure_before_the_first_cycle_keeps_the_previous_log(crossing: Path, tmp_path: Path,
                                                               what: str) -> None:
    log = tmp_path / "run.csv"
    log.write_text("the previous run's log\n")
    cfg = base_config("fmu", "free")
    if what == "fmu path":
        cfg["fmu"]["path"] = str(tmp_path / "missing.fmu")
    else:
        cfg["fmu"]["parameters"]["no.such.parameter"] = 1.0
    run = run_bench(write_toml(tmp_path / "f.toml", cfg), crossing, log)
    assert run.returncode == 3, run.stderr
    assert "no cycle ran, no log written" in run.stderr and "cycles" not in run.stderr, run.stderr
    assert log.read_text() == "the previous run's log\n"
    assert not log.with_name("run.csv.partial").exists()


def _bus_run(tmp: Path, traj: Path, cfg: dict, bit_rate: float) -> tuple[Run, list[dict]]:
    return run_on_drives(tmp, cfg, traj, ["--bit-rate", str(bit_rate)], "bus")


def test_bus_model_default_layout_fits(crossing: Path, tmp_path: Path) -> None:
    """250 Hz on a 500 kbit/s bus model: the default layout crosses, and the measured
    SYNC-to-last-TPDO time includes the frames' bit time. (tpdo_window 0.85: the RPDOs and the
    master heartbeat need 510 us after the window at 500 kbit/s; the worst case of 1250 us
    leaves 2.15 ms of the 3.4 ms window to the Python drives, which need 0.3-2 ms per SYNC on
    this loaded machine.)"""
    cfg = _realtime_cfg()
    cfg["cia402"].update(bit_rate=500000, tpdo_window=0.85)
    run, events = _bus_run(tmp_path, crossing, cfg, 500000)
    assert run.returncode == 0, run.stderr
    check_log_complete(run, 4e-3, allow_skips=True)
    stats = next(ln for ln in run.trailer() if ln.startswith("stats "))
    p50 = float(stats.split("sync_to_tpdo us(p50/p99/max): ")[1].split("/")[0])
    # SYNC (55 bits) and two 8-byte TPDOs (135 bits each) take 650 us at 500 kbit/s
    assert p50 >= 650.0, stats
    _disabled(events)


def test_bus_model_over_budget_layout_stops_on_the_first_miss(crossing: Path, tmp_path: Path) -> None:
    """Two TPDOs per drive on a 125 kbit/s bus at 250 Hz: SYNC to the last TPDO takes 4.3 ms, more
    than the 3.6 ms window. Run anyway (bus_check = "warn"): the first cycle misses, safe stop."""
    cfg = _realtime_cfg()
    cfg["cia402"].update(bit_rate=125000, pdo_layout="full", bus_check="warn", tpdo_max_missed=1)
    run, events = _bus_run(tmp_path, crossing, cfg, 125000)
    assert "bus over budget" in run.stderr, run.stderr
    assert run.returncode == 1 and "missing or late for 1" in run.stderr, run.stderr
    log = check_log_complete(run, 4e-3, allow_skips=True)
    assert log["fault_code"][0] == 103 and len(log["t"]) == 1, log["fault_code"][:5]
    assert log["tau1"][0] == 0.0 and log["tau2"][0] == 0.0
    _disabled(events)
