"""1 kHz through the bus model on its own clock (virtual_drives/udp_bus.py, bus_clock).

What this proves: the real C master and the python-canopen drives exchange every frame of a
1 kHz crossing (SYNC, TPDOs, RPDOs, heartbeats) over the loopback bus, and the bus, which
costs each frame its worst-case bit time at the given bit rate and queues frames behind each
other, judges every cycle's TPDO window in bus time. With the shipped layout at 1 Mbit/s
every TPDO ends inside the window; with a bus too slow for that layout (500 kbit/s, the
config planned 1 Mbit/s) the first judged cycle misses, the master sees it through its
normal TPDO path (cia402_collect: the frame never arrives) and stops safely. The window is
judged from the first SYNC after both drives report Operation Enabled: that SYNC is still in
the master's enable sequence (it learns of the enable from the TPDO that answers it), so
with tpdo_max_missed = 1 the master stops there, before its first control cycle, where the
real-time master on such a bus would stop at its first control cycle.

What it does not prove: the master's wall-clock timing (it runs in lockstep, free timing:
the real-time path is tested at 250 Hz in test_bench_hil.py); drives answering a SYNC at
once (zero compute time, real drives take microseconds); bit errors, arbitration against
third-party traffic, or the drives' heartbeats at their real rate per bus second (they run
on the wall clock, which passes slower than bus time here).
"""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from .harness import (BENCH, base_config, check_log_complete, crossed, free_udp_ports,
                      run_on_drives, write_toml)

WINDOW = 0.7  # tpdo_window, as the shipped cia402.toml


def validator_window_us(tmp: Path, cfg: dict) -> float:
    """The validator's worst case from SYNC to the last TPDO (bench_bus.c), as `fivebar-bench
    --check` prints it before it opens the bus (no drives here: the boot then times out)."""
    dry = {k: dict(v) for k, v in cfg.items()}
    dry["cia402"].update(zip(("udp_port", "udp_peer_port"), free_udp_ports(2)), boot_timeout="10 ms")
    p = subprocess.run([str(BENCH), "--check", "--config", str(write_toml(tmp / "dry.toml", dry))],
                       capture_output=True, text=True, timeout=30)
    m = re.search(r"SYNC to last TPDO (\d+) us worst case", p.stdout)
    assert m, (p.stdout, p.stderr)
    return float(m[1])


def _run(tmp: Path, traj: Path, bit_rate: int, cfg: dict, window: float = WINDOW) -> tuple:
    cfg["cia402"].update(bit_rate=1000000, tpdo_window=window)
    extra = ["--bit-rate", str(bit_rate), "--bus-clock", "--tpdo-window", str(window)]
    run, events = run_on_drives(tmp, cfg, traj, extra, "bus")
    return run, events[-1]


# the shipped layout (625 us of 700 us), and the full layout near the limit (665 us of 700 us)
@pytest.mark.parametrize("layout", ["compact", "full"])
def test_1khz_layout_fits_the_window_in_bus_time(crossing: Path, tmp_path: Path, layout: str) -> None:
    cfg = base_config("cia402", "free")
    cfg["cia402"]["pdo_layout"] = layout
    run, end = _run(tmp_path, crossing, 1000000, cfg)
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    assert end["event"] == "exit" and end["bus_late_count"] == 0, end.get("bus_late")
    w = np.array(end["bus_windows_us"])
    assert len(w) >= len(log["t"]), (len(w), len(log["t"]))  # every loop cycle was judged
    # the validator's bound holds what the bus measured (the full layout reaches it: both
    # heartbeats in one cycle; bus time is a float sum over the run, 665.0000000000267 us for
    # 665 bit times), and it is below the window
    bound = validator_window_us(tmp_path, cfg)
    assert w.max() <= bound * (1 + 1e-9) and bound <= WINDOW * 1000.0, (w.max(), bound)
    stats = [ln for ln in run.trailer() if ln.startswith("stats cycles")][0]
    assert re.search(r"\bstale 0\b", stats), stats


def test_1khz_bus_too_slow_misses_on_the_first_cycle_and_stops(crossing: Path, tmp_path: Path) -> None:
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(tpdo_timeout="20 ms", tpdo_max_missed=1)
    run, end = _run(tmp_path, crossing, 500000, cfg)
    assert run.returncode == 1, run.stderr
    assert "missing or late" in run.stderr, run.stderr
    late = end["bus_late"]
    assert late and late[0]["cycle"] == end["bus_first_judged_cycle"], (late, end)
    assert late[0]["end_us"] > late[0]["window_us"]
    assert end["bus_windows_us"] == [] or max(end["bus_windows_us"]) <= WINDOW * 1000.0
    assert any(ln.startswith("result fault fault_code=103") for ln in run.trailer()), run.trailer()
    assert "1 consecutive cycles" in run.stderr, run.stderr  # the first miss stops it
    assert all(s != "Operation Enabled" for s in end["states"]) and end["torque"] == [0.0, 0.0], end
