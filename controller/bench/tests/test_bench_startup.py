"""Start-up the way a real drive needs it, against the virtual drives (which ship default PDOs,
an identity and a vendor-unit profile): every refusal happens before any enable and names the
node, the object and the value; the dry run never sends an enabling controlword; each unit
profile, configured as its manual says, gives the fmu backend's joint trajectory."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from .harness import (BENCH, base_config, check_log_complete, crossed, drives_for, run_bench,
                      run_on_drives, write_toml)


def _never_enabled(events: list[dict]) -> None:
    cws = {e["value"] for e in events if e["event"] == "controlword"}
    assert cws <= {0x0000}, f"controlwords sent: {sorted(hex(c) for c in cws)}"
    moved = [e for e in events if e["event"] == "state" and e["new"] not in ("Switch On Disabled",)]
    assert moved == [], moved


def _refused(tmp: Path, traj: Path, cfg: dict, extra: list[str], words: list[str]) -> None:
    run, events = run_on_drives(tmp, cfg, traj, extra, "r")
    assert run.returncode == 3, run.stderr
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    assert not run.log_path.exists()
    _never_enabled(events)


REFUSALS = {
    "identity mismatch": ({"vendor_id": [0x9A, 0x9A]}, [],
                          ["node 1: identity mismatch: vendor id 0x1018:01 = 0x00000000",
                           "expects 0x0000009A"]),
    "product code mismatch": ({"product_code": [0x402, 0x403]}, [],
                              ["node 2: identity mismatch: product code 0x1018:02 = 0x00000402",
                               "expects 0x00000403"]),
    "default PDO cannot be disabled": ({}, ["--locked-pdo", "0x1802"],
                                       ["node 1: SDO write 0x1802:01 aborted", "TPDO3 cannot be disabled"]),
    "SDO abort on a vendor write": ({"sdo": [{"node": 2, "index": 0x3000, "sub": 0, "type": "u32",
                                              "value": 5}]}, [],
                                    ["node 2: SDO write 0x3000:00 aborted", "0x06020000",
                                     "[[cia402.sdo]] value 5"]),
    "unit profile mismatch": ({"counts_per_rev": 1 << 20}, ["--profile", "rpm"],
                              ["node 1: unit mismatch: SI unit velocity 0x60A9 = 0xFDB44700",
                               "means 0x00B50300"]),
}


@pytest.mark.parametrize("name", sorted(REFUSALS))
def test_refused_before_any_enable(crossing: Path, tmp_path: Path, name: str) -> None:
    keys, extra, words = REFUSALS[name]
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(keys)
    _refused(tmp_path, crossing, cfg, extra, words)


def test_over_budget_layout_refused_before_the_bus(crossing: Path, tmp_path: Path) -> None:
    """At 1 kHz on 1 Mbit/s: two TPDOs per drive take up to 665 us from SYNC to the last one,
    more than a window of half the period; the compact layout with a statusword inhibit below
    the window counts 4 on-change TPDOs per drive in it (1135 us); at 500 kbit/s it takes
    1250 us."""
    for keys, words in (({"pdo_layout": "full", "tpdo_window": 0.5},
                         ["665 us", "more than tpdo_window x period = 500 us",
                          "it fits with tpdo_window in [0.665, "]),
                        ({"status_inhibit": "0.2 ms"}, ["1135 us", "8 on change"]),
                        ({"bit_rate": 500000}, ["1250 us"])):
        cfg = base_config("cia402", "free")
        cfg["cia402"].update(keys, udp_port=40000, udp_peer_port=40001)
        run = run_bench(write_toml(tmp_path / "b.toml", cfg), crossing, tmp_path / "b.csv")
        assert run.returncode == 2, run.stderr
        assert "[cia402] pdo_layout: the bus does not fit the cycle" in run.stderr, run.stderr
        for w in words:
            assert w in run.stderr, (w, run.stderr)


def test_dry_run_never_enables(crossing: Path, tmp_path: Path) -> None:
    cfg = base_config("cia402", "free")
    with drives_for(tmp_path, cfg, crossing, ["--profile", "rpm"]) as d:
        cfg["cia402"].update(counts_per_rev=1 << 20, velocity_unit="0.001 rpm",
                             vendor_id=[0x22D2, 0x22D2], product_code=[0x4C01, 0x4C01],
                             # a configured homing run enables the drives: --check skips it
                             homing_method=[37, 37], home_position=[1.0, 2.0],
                             rpdo_timeout="10 ms")
        path = write_toml(tmp_path / "dry.toml", cfg)
        p = subprocess.run([str(BENCH), "--check", "--config", str(path)], capture_output=True,
                           text=True, timeout=60)
        events = d.stop()
    assert p.returncode == 0, p.stderr
    out = p.stdout
    for w in ("vendor id 0x1018:1", "0x000022D2", "SI unit velocity 0x60A9", "0xFDB44700",
              "encoder 0x608F inc/rev", "1048576/1", "rated torque (N.m, motor)", "0.8",
              "joint angle (rad)", "load", "SYNC to last TPDO", "not run by --check",
              "RPDO deadline monitoring 0x1400:5 = 10 ms"):
        assert w in out, (w, out)
    assert "no drive was enabled" in p.stderr
    _never_enabled(events)
    assert any(e["event"] == "controlword" for e in events), "the dry run sent no RPDO at all"
    assert [e for e in events if e["event"] == "homing"] == []


# profile -> (the config a lab writes from the manual, the virtual drives' options, counts/joint rev)
PROFILE_CONFIGS = {
    "rpm": ({"counts_per_rev": 1 << 20, "velocity_unit": "0.001 rpm", "vendor_id": [0x22D2, 0x22D2],
             "max_torque": "1.5 N.m"}, ["--profile", "rpm"], 1 << 20),
    "explicit-rated": ({"counts_per_rev": 16384, "velocity_unit": "counts/s", "rated_torque": "0.25 N.m",
                        "polarity": [1, -1], "position_offset": ["0 rad", "0 rad"]},
                       ["--profile", "explicit-rated", "--polarity", "1", "-1"], 16384),
}


@pytest.mark.parametrize("name", sorted(PROFILE_CONFIGS))
def test_unit_profile_gives_the_fmu_trajectory(crossing: Path, tmp_path: Path, name: str) -> None:
    keys, extra, counts = PROFILE_CONFIGS[name]
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(keys)
    run, _ = run_on_drives(tmp_path, cfg, crossing, extra, "p")
    assert run.returncode == 0, run.stderr
    hil = check_log_complete(run)
    assert crossed(hil)
    sil_cfg = base_config("fmu", "free")
    sil_cfg["fmu"].update(velocity="plant", encoder_counts=counts)
    sil = run_bench(write_toml(tmp_path / "s.toml", sil_cfg), crossing, tmp_path / "s.csv")
    assert sil.returncode == 0, sil.stderr
    s = sil.log()
    assert len(s["t"]) == len(hil["t"])
    count = 2 * np.pi / counts
    for c in ("q1", "q2"):  # to the encoder resolution (velocity/torque quantization on the bus)
        err = np.max(np.abs(s[c] - hil[c]))
        assert err <= 2.5 * count, (c, err / count)


# no CAP_SYS_NICE / CAP_IPC_LOCK for the bench: what a normal user has (setpriv, util-linux)
NO_RT = ["setpriv", "--bounding-set", "-sys_nice,-ipc_lock", "--inh-caps=-sys_nice,-ipc_lock"]


def _rt_denied() -> bool:
    import shutil
    if not shutil.which("setpriv"):
        return False
    probe = "import os; os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))"
    return subprocess.run(NO_RT + ["python3", "-c", probe], capture_output=True, timeout=30).returncode != 0


@pytest.mark.skipif(not _rt_denied(), reason="cannot take SCHED_FIFO away here (no setpriv)")
def test_real_time_required_on_a_real_bus(crossing: Path, tmp_path: Path) -> None:
    """cia402 on SocketCAN without the rights for SCHED_FIFO/mlockall: refused (exit 3) unless
    --allow-no-rt, which goes on to open the bus (no AF_CAN here: that fails next, naming it)."""
    from .harness import BENCH_DIR
    cfg = tmp_path / "elmo.toml"  # the example without its CPU pinning (this machine may have 1 CPU)
    cfg.write_text((BENCH_DIR / "cia402_elmo.toml").read_text().replace("cpu = 1 ", "# cpu = 1 "))
    base = NO_RT + [str(BENCH), "--config", str(cfg), "--trajectory", str(crossing), "--log",
                    str(tmp_path / "rt.csv")]
    p = subprocess.run(base, capture_output=True, text=True, timeout=60)
    assert p.returncode == 3 and "real time is required" in p.stderr and "--allow-no-rt" in p.stderr, p.stderr
    p = subprocess.run(base + ["--allow-no-rt"], capture_output=True, text=True, timeout=60)
    assert "real time is required" not in p.stderr and "warning: running without real-time" in p.stderr, p.stderr
    assert p.returncode == 3 and "socketcan can0" in p.stderr, p.stderr
    assert not (tmp_path / "rt.csv").exists()


def test_homing_run_defines_the_position(crossing: Path, tmp_path: Path) -> None:
    """Drives whose encoder zero the config does not know (0.3 / -0.2 rad off): without homing
    the start check refuses; a homing run (mode 6, method 37: home = here, 0x607C from
    home_position = the trajectory's start) before the start check lets the crossing run."""
    from .harness import start_row
    r = start_row(crossing)
    extra = ["--offsets", "0.3", "-0.2"]
    cfg = base_config("cia402", "free")
    run, _ = run_on_drives(tmp_path, cfg, crossing, extra, "n")
    assert run.returncode == 4 and "start pose mismatch" in run.stderr, run.stderr
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(homing_method=[37, 37], home_position=[float(r[7]), float(r[8])])
    run, events = run_on_drives(tmp_path, cfg, crossing, extra, "h")
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    homing = [e for e in events if e["event"] == "homing"]
    assert sorted(e["node"] for e in homing) == [1, 2] and all(e["ok"] for e in homing), homing
    modes = [e["value"] for e in events if e["event"] == "sdo" and e["object"] == "0x6060"]
    assert modes[-1] == 10 and 6 in modes, modes


def test_homing_error_refuses(crossing: Path, tmp_path: Path) -> None:
    """A homing method the drive reports as failed (statusword bit 13): exit 3, named."""
    from .harness import start_row
    r = start_row(crossing)
    cfg = base_config("cia402", "free")
    cfg["cia402"].update(homing_method=[37, 1], home_position=[float(r[7]), float(r[8])])
    run, _ = run_on_drives(tmp_path, cfg, crossing, None, "e")
    assert run.returncode == 3, run.stderr
    assert "node 2: homing method 1 failed" in run.stderr and "homing error" in run.stderr, run.stderr
    assert not run.log_path.exists()
