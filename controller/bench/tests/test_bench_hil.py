"""fivebar-bench with the cia402 backend against the virtual drives (canopen LocalNode
on the UDP loopback bus, 127.0.0.1 only): crossing, agreement with the fmu backend,
and the drive faults, each ending at zero torque with the drives disabled, the fault
code latched and the log complete. The master runs free (lockstep with the drives'
answers) so the runs are deterministic on a loaded machine."""
from __future__ import annotations

import platform
from pathlib import Path

import numpy as np
import pytest

from .harness import (base_config, check_log_complete, crossed, drives_for, run_bench,
                      run_on_drives, start_row, write_toml)

COUNT = 2 * np.pi / 131072  # one encoder count (rad)


def _disabled_at_end(events: list[dict]) -> None:
    end = events[-1]
    assert end["event"] == "exit", end
    assert all(s != "Operation Enabled" for s in end["states"]), end
    assert end["torque"] == [0.0, 0.0], end


def _hil(tmp: Path, traj: Path, cfg: dict, extra: list[str] | None = None,
         q_offset: tuple[float, float] = (0.0, 0.0)):
    return run_on_drives(tmp, cfg, traj, extra, q_offset=q_offset)


def test_hil_crosses_and_agrees_with_fmu_backend(crossing: Path, tmp_path: Path) -> None:
    run, events = _hil(tmp_path, crossing, base_config("cia402", "free"))
    assert run.returncode == 0, run.stderr
    hil = check_log_complete(run)
    assert crossed(hil), "assembly mode did not change through the drives"
    assert hil["tau1"][-1] == 0.0 and hil["tau2"][-1] == 0.0
    _disabled_at_end(events)
    enabled = [e for e in events if e["event"] == "state" and e["new"] == "Operation Enabled"]
    assert len(enabled) == 2, "each drive enabled once"

    # the same scenario through the fmu backend: the one-period bus delay is modelled there
    # (delay_steps = 1), encoders quantize alike, velocity as the drives report it (the plant's)
    sil_cfg = base_config("fmu", "free")
    sil_cfg["fmu"]["velocity"] = "plant"
    sil = run_bench(write_toml(tmp_path / "sil.toml", sil_cfg), crossing, tmp_path / "sil.csv")
    assert sil.returncode == 0, sil.stderr
    s = sil.log()
    assert len(s["t"]) == len(hil["t"])
    # what remains is the bus's quantization: torque in per-mille of the rated torque
    # (1.5 mN.m) and velocity in counts/s; it moves the joints by at most a count or two
    for c in ("q1", "q2"):
        assert np.max(np.abs(s[c] - hil[c])) <= 2.5 * COUNT, c
    peak = max(np.abs(s["tau1"]).max(), np.abs(s["tau2"]).max())
    for c in ("tau1", "tau2"):
        assert np.max(np.abs(s[c] - hil[c])) <= 0.05 * peak, c
    assert np.sign(s["kappa"][-1]) == np.sign(hil["kappa"][-1])


def test_hil_gear_offset_and_rated_torque_scaling(crossing: Path, tmp_path: Path) -> None:
    """Drives behind a 2.5:1 gearbox, encoder zero 0.3 / -0.2 rad off the joint zero, 800 mN.m
    rated motors, 4096-count encoders: the config's scaling gives the same crossing."""
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(gear_ratio=2.5, position_offset=["0.3 rad", "-0.2 rad"], counts_per_rev=4096)
    run, events = _hil(tmp_path, crossing, cfg, ["--gear", "2.5", "--offsets", "0.3", "-0.2",
                                                 "--counts", "4096", "--rated-torque-mNm", "800"])
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    count = 2 * np.pi / (4096 * 2.5)
    r = start_row(crossing)
    assert abs(log["q1"][0] - r[7]) <= 0.5 * count + 1e-12
    assert abs(log["q2"][0] - r[8]) <= 0.5 * count + 1e-12
    _disabled_at_end(events)


def test_hil_planner_robust_trajectory_crosses(robust: Path, tmp_path: Path) -> None:
    run, events = _hil(tmp_path, robust, base_config("cia402", "free"))
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    assert log["saturated"].sum() == 0
    _disabled_at_end(events)


FAULTS = {
    # injection, code, words in the message
    "drive fault": (["--fault", "fault@0.25:2"], 102, ["node 2", "Fault", "EMCY 0x2310"]),
    "EMCY while enabled": (["--fault", "emcy@0.25:1"], 106, ["node 1", "EMCY 0x4210"]),
    "lost TPDOs": (["--fault", "tpdo-loss@0.25:1"], 103, ["node 1", "missing or late for 3"]),
    # 300 ms late = more than tpdo_max_missed windows of tpdo_timeout = 50 ms. (A TPDO late by
    # less lands in a later window as a second frame: stale too, test_bench_cycle_tags.py.)
    "late TPDOs": (["--fault", "tpdo-late@0.25:2x6", "--late-delay", "0.3"], 103,
                   ["node 2", "missing or late for 3"]),
    "NaN from a drive": (["--fault", "nan@0.25:1"], 105, ["node 1", "position actual 0x6064"]),
    "heartbeat loss": (["--fault", "heartbeat-loss@0.005:2"], 104, ["node 2", "heartbeat lost"]),
    # 0x6061 is watched during the run (in the statusword TPDO): a drive leaving mode 10
    "mode change": (["--fault", "mode-change@0.25:2"], 110, ["node 2", "0x6061 = 9, not 10"]),
}


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_hil_fault_stops_safely(crossing: Path, tmp_path: Path, name: str) -> None:
    extra, code, words = FAULTS[name]
    cfg = base_config("cia402", "free")
    if name == "drive fault":
        # the statusword TPDO is event-driven with an inhibit time (wall clock): within it, the
        # EMCY is the first sign of the fault (fault 106, also a safe stop); without, Fault is
        # (no inhibit: the bus budget has no bound for the statusword TPDO, run anyway)
        cfg["cia402"].update(status_inhibit="0 ms", bus_check="warn")
    if name == "late TPDOs":
        cfg["cia402"]["tpdo_timeout"] = "50 ms"  # the TPDO window when running free
    if name == "heartbeat loss":  # wall-clock supervision: short, the run takes > 0.15 s
        cfg["cia402"].update(heartbeat_period="10 ms", heartbeat_timeout="60 ms")
    run, events = _hil(tmp_path, crossing, cfg, extra)
    assert run.returncode == 1, run.stderr
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    log = check_log_complete(run)
    first = int(np.argmax(log["fault_code"] != 0))
    assert log["fault_code"][first] == code, log["fault_code"][first]
    assert np.all(log["fault_code"][first:] == code), "fault code not latched"
    assert log["t"][-1] < 0.6, "the fault did not stop the run"
    assert log["tau1"][-1] == 0.0 and log["tau2"][-1] == 0.0, "no zero torque at the fault"
    _disabled_at_end(events)
    assert any(ln.startswith(f"result fault fault_code={code}") for ln in run.trailer())


def test_hil_start_pose_mismatch_never_enables(crossing: Path, tmp_path: Path) -> None:
    run, events = _hil(tmp_path, crossing, base_config("cia402", "free"),
                       q_offset=(0.0, np.radians(3.0)))
    assert run.returncode == 4, run.stderr
    assert "q2" in run.stderr and "not enabled" in run.stderr
    assert not run.log_path.exists(), "no cycle ran: no log"
    moved = [e for e in events if e["event"] == "state" and e["new"] != "Switch On Disabled"]
    assert moved == [], f"a drive left Switch On Disabled: {moved}"
    _disabled_at_end(events)


def test_hil_master_held_up_does_not_blame_the_drives_heartbeats(crossing: Path, tmp_path: Path) -> None:
    """The master stopped (SIGSTOP) for 0.45 s, longer than heartbeat_timeout = 0.3 s, as a
    loaded machine can hold a process up: the drives' heartbeats wait in its queue meanwhile.
    It reads what is queued before it judges them (cia402_collect), so the run completes; it
    used to stop with "heartbeat lost" (fault 104), a flake of the tests on a loaded machine."""
    import signal
    import subprocess
    import time

    from .harness import BENCH, RUN_TIMEOUT, Run
    cfg = base_config("cia402", "free")
    with drives_for(tmp_path, cfg, crossing) as d:
        path = write_toml(tmp_path / "stall.toml", cfg)
        log_path = tmp_path / "stall.csv"
        p = subprocess.Popen([str(BENCH), "--config", str(path), "--trajectory", str(crossing),
                              "--log", str(log_path)], stderr=subprocess.PIPE, text=True)
        partial = log_path.with_name(log_path.name + ".partial")
        deadline = time.monotonic() + RUN_TIMEOUT
        while time.monotonic() < deadline and p.poll() is None:
            if partial.exists() and partial.read_text().count("\n") > 100:
                break
            time.sleep(0.005)
        assert p.poll() is None, "the run ended before the stall"
        p.send_signal(signal.SIGSTOP)
        time.sleep(0.45)
        p.send_signal(signal.SIGCONT)
        _, err = p.communicate(timeout=RUN_TIMEOUT)
        events = d.stop()
    run = Run(p.returncode, err, log_path)
    assert run.returncode == 0, err
    log = check_log_complete(run)
    assert crossed(log)
    _disabled_at_end(events)


@pytest.mark.skipif(platform.machine() != "x86_64", reason="tgkill's syscall number is x86_64's")
def test_virtual_drives_stop_on_sigterm_to_any_thread(crossing: Path, tmp_path: Path) -> None:
    """The kernel may hand a process's SIGTERM to any of its threads. Given to a bus or numpy
    thread, it used to leave the drives' main thread asleep until --max-time: Drives.stop then
    killed them after 30 s and the test failed ("virtual drives exited -9"), a flake of every
    test here on a loaded machine. Sent to each non-main thread in turn (tgkill), it stops
    them at once."""
    import ctypes
    import os
    import signal
    import time

    libc = ctypes.CDLL(None, use_errno=True)
    sys_tgkill = 234  # x86_64
    cfg = base_config("cia402", "free")
    with drives_for(tmp_path, cfg, crossing) as d:
        pid = d.proc.pid
        threads = sorted(int(t) for t in os.listdir(f"/proc/{pid}/task") if int(t) != pid)
        assert threads, "the drives run no thread besides the main one"
        t0 = time.monotonic()
        assert libc.syscall(sys_tgkill, pid, threads[-1], signal.SIGTERM) == 0, ctypes.get_errno()
        d.proc.wait(timeout=10)
        assert time.monotonic() - t0 < 5.0
        events = d.stop()
    assert d.proc.returncode == 0 and events[-1]["event"] == "exit", events[-1:]


def test_hil_bad_config_never_touches_the_bus(crossing: Path, tmp_path: Path) -> None:
    cfg = base_config("cia402", "free")
    cfg["controller"]["tau_max"] = "2 N.m"  # above the drives' max_torque = 1.5 N.m
    run, events = _hil(tmp_path, crossing, cfg)
    assert run.returncode == 2 and "[cia402] max_torque" in run.stderr, run.stderr
    assert [e for e in events if e["event"] == "nmt"] == [], "the master spoke on the bus"
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(node_ids=[1, 1], udp_port=40000, udp_peer_port=40001)
    run = run_bench(write_toml(tmp_path / "ids.toml", cfg), crossing, tmp_path / "ids.csv")
    assert run.returncode == 2 and "[cia402] node_ids" in run.stderr, run.stderr


def test_hil_fault_reset_only_on_request(crossing: Path, tmp_path: Path) -> None:
    """A drive found in Fault before enabling: refused unless fault_reset = true."""
    for reset in (False, True):
        cfg = base_config("cia402", "free")
        cfg["cia402"]["fault_reset"] = reset
        sub = tmp_path / f"reset-{reset}"
        sub.mkdir()
        run, events = _hil(sub, crossing, cfg, ["--fault", "fault@0:1"])
        resets = [e for e in events if e["event"] == "state" and e["why"] == "controlword 0x0080"]
        if reset:
            assert run.returncode == 0, run.stderr
            assert len(resets) == 1
        else:
            assert run.returncode == 1 and "fault_reset = false" in run.stderr, run.stderr
            assert resets == []
            assert [e for e in events if e["event"] == "state" and e["new"] == "Operation Enabled"] == []


def _realtime_cfg() -> dict:
    """Real-time cycle through the bus. The Python drives answer a SYNC in ~0.2-2 ms on this
    machine, too slow for 1 kHz: 250 Hz, TPDO window 90 % of the period."""
    cfg = base_config("cia402", "realtime")
    cfg["run"]["period"] = "4 ms"
    cfg["cia402"].update(tpdo_window=0.9, tpdo_max_missed=10)  # margin for a loaded machine
    return cfg


def test_hil_real_time_cycle_crosses(crossing: Path, tmp_path: Path) -> None:
    run, events = _hil(tmp_path, crossing, _realtime_cfg())
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run, 4e-3, allow_skips=True)
    assert crossed(log)
    assert "latency" in " ".join(run.trailer())
    _disabled_at_end(events)


def test_hil_sigterm_mid_trajectory_disables_drives(crossing: Path, tmp_path: Path) -> None:
    import signal
    import subprocess
    import time

    from .harness import BENCH, RUN_TIMEOUT, Run
    cfg = _realtime_cfg()
    with drives_for(tmp_path, cfg, crossing) as d:
        path = write_toml(tmp_path / "rt.toml", cfg)
        log_path = tmp_path / "sig.csv"
        p = subprocess.Popen([str(BENCH), "--config", str(path), "--trajectory", str(crossing),
                              "--log", str(log_path)], stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + RUN_TIMEOUT
        partial = log_path.with_name(log_path.name + ".partial")
        while time.monotonic() < deadline and p.poll() is None:  # ~0.2 s of trajectory
            if partial.exists() and partial.read_text().count("\n") > 50:
                break
            time.sleep(0.01)
        assert p.poll() is None, "the run ended before the signal"
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=RUN_TIMEOUT)
        events = d.stop()
    run = Run(p.returncode, err, log_path)
    assert run.returncode == 1 and "SIGTERM" in err, err
    log = check_log_complete(run, 4e-3, allow_skips=True)
    assert log["fault_code"][-1] == 107 and log["t"][-1] < 0.6
    assert log["tau1"][-1] == 0.0 and log["tau2"][-1] == 0.0
    _disabled_at_end(events)
    last = [e for e in events if e["event"] == "state"][-2:]
    assert all(e["new"] == "Switch On Disabled" and e["why"] == "controlword 0x0000" for e in last), last
