"""The bench's passive-joint sensor ([estimator] passive_sensor = true, [passive_sensor]
counts_per_rev): the fmu backend reads the plant's phi[1] through its own encoder before every
control step; the cia402 backend reads it from one drive's auxiliary encoder input (0x60E4:1,
additional position actual value, in that drive's TPDO3), against the virtual drives which
serve the plant's phi[1]; either way the log's mode_sensor is the plant's true assembly mode;
a crossing that falls back (the drive limit lowered) is caught with the sensor alone; bad keys
are named; the extra TPDO counts in the bus budget."""
from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from co_sim import trajectory_file

from .harness import (BENCH, assert_config_refused, base_config, drives_for, free_udp_ports,
                      run_bench, run_on_drives, start_row, write_toml)

FAULT_FAILED_CROSSING = 12
COUNTS = 1 << 17  # a 17-bit passive encoder


def assert_reads_the_true_mode(sensor: np.ndarray, kappa: np.ndarray, log: dict, n: int) -> None:
    """The run crosses; the sensor is read at every step, and where the two branches are a few
    counts apart (|kappa| well above the encoder's resolution) it is the plant's mode (sign of
    its true kappa; at the singularity itself either is right); the controller takes it
    (confidence 1) with the estimator off."""
    assert np.sign(kappa[0]) != np.sign(kappa[-1]), "the run crosses"
    assert np.all(np.abs(sensor) == 1)
    clear = np.abs(kappa) > 1e-3
    assert np.count_nonzero(~clear) < 5
    np.testing.assert_array_equal(sensor[clear], np.sign(kappa[clear]))
    np.testing.assert_array_equal(log["mode_est"][:n][clear], sensor[clear])
    assert np.all(log["mode_conf"][:n] == 1.0)


def sensor_config(counts: int = COUNTS, **estimator: Any) -> dict:
    cfg = base_config("fmu", "free")
    cfg["estimator"] = {"passive_sensor": True, **estimator}
    cfg["passive_sensor"] = {"counts_per_rev": counts}
    return cfg


def controller_rows(log: dict[str, np.ndarray], trajectory: Path, settle: float = 0.2) -> int:
    """Rows the controller stepped (the stop ramp after them does not run the law)."""
    t_last = float(trajectory_file.read(trajectory).col("t")[-1])
    return int(np.count_nonzero(log["t"] < t_last + settle + 0.5e-3))


def test_mode_sensor_is_the_plants_true_mode(robust: Path, tmp_path: Path) -> None:
    run = run_bench(write_toml(tmp_path / "sil.toml", sensor_config()), robust, tmp_path / "bench.csv")
    assert run.returncode == 0, run.stderr
    log = run.log()
    n = controller_rows(log, robust)
    sensor, kappa = log["mode_sensor"][:n], log["kappa"][:n]  # kappa: the plant's (fmu backend)
    assert_reads_the_true_mode(sensor, kappa, log, n)


def test_without_the_sensor_mode_sensor_is_zero(robust: Path, tmp_path: Path) -> None:
    cfg = base_config("fmu", "free")
    run = run_bench(write_toml(tmp_path / "sil.toml", cfg), robust, tmp_path / "bench.csv")
    assert run.returncode == 0, run.stderr
    assert np.all(run.log()["mode_sensor"] == 0)


def test_coarse_passive_encoder_misreads_near_the_singularity(robust: Path, tmp_path: Path) -> None:
    """The quantization is the sensor's own: with 64 counts per revolution (0.1 rad) the mode
    read near kappa = 0 is wrong somewhere, where the 17-bit one is right (test above)."""
    run = run_bench(write_toml(tmp_path / "sil.toml", sensor_config(counts=64)), robust,
                    tmp_path / "bench.csv")
    log = run.log()
    n = controller_rows(log, robust) if run.returncode == 0 else len(log["t"])
    kappa, sensor = log["kappa"][:n], log["mode_sensor"][:n]
    clear = np.abs(kappa) > 1e-3
    assert np.any(sensor[clear] != np.sign(kappa[clear])), "64 counts read as well as 2^17"


def failed_crossing_config(**estimator: Any) -> dict:
    """The drive limit lowered (test_bench_estimator.py's fault-12 case): the robot falls back."""
    cfg = sensor_config(**estimator)
    cfg["controller"]["tau_max"] = "0.03 N.m"
    cfg["controller"]["following_error_max"] = 0.3
    return cfg


def first_fault_12(run) -> int:
    log = run.log()
    hits = np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)
    assert len(hits), f"no fault 12; faults {set(log['fault_code'].tolist())}: {run.stderr}"
    return int(hits[0])


def test_failed_crossing_detected_with_the_sensor(robust: Path, tmp_path: Path) -> None:
    run = run_bench(write_toml(tmp_path / "s.toml", failed_crossing_config(reaction="stop")), robust,
                    tmp_path / "s.csv")
    assert run.returncode != 0
    log, i = run.log(), first_fault_12(run)
    start = int(np.sign(log["kappa_ref"][0]))
    assert np.sign(log["kappa"][i]) == start == log["mode_sensor"][i], "it did fall back, and was read so"
    assert np.sign(log["kappa_ref"][i]) == -start
    line = next(ln for ln in run.stderr.splitlines() if "fault 12" in ln)
    assert f"t = {log['t'][i]:.4f} s" in line and "confidence 1.000, passive-joint sensor" in line, line
    # the estimator alone catches it too, not before the sensor
    cfg = failed_crossing_config(enabled=True, reaction="stop")
    cfg["estimator"]["passive_sensor"] = False
    del cfg["passive_sensor"]
    est = run_bench(write_toml(tmp_path / "e.toml", cfg), robust, tmp_path / "e.csv")
    j = first_fault_12(est)
    assert est.log()["t"][j] >= log["t"][i]
    assert np.all(est.log()["mode_sensor"] == 0)


def _cfg(backend: str = "fmu", estimator: dict | None = None, passive: dict | None = None) -> dict:
    cfg = base_config(backend, "free")
    if backend == "cia402":  # valid ports: the config is refused before any socket is opened
        cfg["cia402"]["udp_port"], cfg["cia402"]["udp_peer_port"] = free_udp_ports(2)
    if estimator is not None:
        cfg["estimator"] = estimator
    if passive is not None:
        cfg["passive_sensor"] = passive
    return cfg


CIA_SENSOR = {"node": 1, "counts_per_rev": COUNTS}


def _cia(passive: dict | None = None, **cia402: Any) -> dict:
    cfg = _cfg("cia402", estimator={"passive_sensor": True}, passive=passive or dict(CIA_SENSOR))
    cfg["cia402"].update({"tpdo_window": 0.73, **cia402})  # the window the extra TPDO needs at 1 kHz
    return cfg


BAD = {
    "no table": (_cfg(estimator={"passive_sensor": True}),
                 ["[estimator] passive_sensor = true", "needs a [passive_sensor] table", "counts_per_rev"]),
    "table unused": (_cfg(passive={"counts_per_rev": COUNTS}),
                     ["[passive_sensor] is given", "passive_sensor is not true"]),
    "type": (_cfg(estimator={"passive_sensor": "yes"}), ["[estimator] passive_sensor", "true or false"]),
    "counts missing": (_cfg(estimator={"passive_sensor": True}, passive={}),
                       ["[passive_sensor] counts_per_rev", "missing (required)"]),
    "counts negative": (_cfg(estimator={"passive_sensor": True}, passive={"counts_per_rev": -4}),
                        ["[passive_sensor] counts_per_rev = -4", "out of range"]),
    "counts float": (_cfg(estimator={"passive_sensor": True}, passive={"counts_per_rev": 4096.5}),
                     ["[passive_sensor] counts_per_rev = 4096.5", "must be an integer"]),
    "unknown key": (_cfg(estimator={"passive_sensor": True}, passive={"counts_per_rev": COUNTS, "bits": 17}),
                    ["[passive_sensor] bits", "unknown key"]),
    "node on the fmu backend": (_cfg(estimator={"passive_sensor": True}, passive={"counts_per_rev": COUNTS, "node": 1}),
                                ["[passive_sensor] node", "only with backend = \"cia402\""]),
    # cia402: the drive that reads it, its scaling
    "cia402 no table": (_cfg("cia402", estimator={"passive_sensor": True}),
                        ["[estimator] passive_sensor = true", "needs a [passive_sensor] table with node"]),
    "cia402 node missing": (_cia({"counts_per_rev": COUNTS}), ["[passive_sensor] node", "missing (required)"]),
    "cia402 node not a drive": (_cia({"node": 3, "counts_per_rev": COUNTS}),
                                ["[passive_sensor] node = 3", "not one of [cia402] node_ids (1, 2)"]),
    "cia402 exact reading": (_cia({"node": 1, "counts_per_rev": 0}),
                             ["[passive_sensor] counts_per_rev = 0", "out of range"]),
    "cia402 polarity 0": (_cia({**CIA_SENSOR, "polarity": 0}), ["[passive_sensor] polarity", "0 is not a polarity"]),
    "cia402 offset unit": (_cia({**CIA_SENSOR, "offset": "3 mm"}), ["[passive_sensor] offset = \"3 mm\"",
                                                                   "unit 'mm' is wrong here"]),
    "cia402 subindex": (_cia({**CIA_SENSOR, "subindex": 0}), ["[passive_sensor] subindex = 0", "out of range"]),
    "cia402 measures": (_cia({**CIA_SENSOR, "measures": "relative"}), ["[passive_sensor] measures", "absolute, elbow"]),
    # the extra TPDO3 (4 bytes, 95 bits worst case) in the bus budget at 1 kHz, 1 Mbit/s:
    # 625 + 95 = 720 us from SYNC to the last TPDO, over the default window of 0.7 ms
    "cia402 over budget, default window": (_cia(tpdo_window=0.7),
                                           ["[cia402] pdo_layout: the bus does not fit the cycle", "720 us",
                                            "3 TPDOs on SYNC", "passive encoder 0x60E4:01 in TPDO3 of node 1",
                                            "tpdo_window x period = 700 us",
                                            "it fits with tpdo_window in [0.720, 0.745]"]),
    "cia402 over budget, 500 kbit/s": (_cia(bit_rate=500000), ["the bus does not fit the cycle", "1440 us",
                                                               "passive encoder 0x60E4:01 in TPDO3 of node 1"]),
    "cia402 over budget, full layout": (_cia(pdo_layout="full"), ["the bus does not fit the cycle", "760 us",
                                                                  "no tpdo_window fits this layout"]),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_passive_sensor_config_rejected_naming_it(crossing: Path, tmp_path: Path, name: str) -> None:
    cfg, words = BAD[name]
    assert_config_refused(cfg, words, crossing, tmp_path)


def _hil_sensor_config(polarity: int = -1, offset: float = 0.3, measures: str = "absolute") -> dict:
    cfg = base_config("cia402", "free")
    cfg["cia402"]["tpdo_window"] = 0.73
    cfg["estimator"] = {"passive_sensor": True}
    cfg["passive_sensor"] = {"node": 1, "counts_per_rev": COUNTS, "polarity": polarity,
                             "offset": f"{offset} rad", "measures": measures}
    return cfg


# the drives' side: node 1 reads phi1 with an encoder counting against it, 0.3 rad off
DRIVES_SENSOR = ["--passive-node", "1", "--passive-counts", str(COUNTS), "--passive-polarity", "-1",
                 "--passive-offset", "0.3"]


def plant_truth(events: list[dict], log: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The drives' record of each SYNC (plant kappa, phi1, the counts sent) aligned with the
    log's rows: the run's rows are consecutive SYNCs, found where the joint positions the drives
    sent equal the log's q (offset 0, polarity +1, 2^17 counts)."""
    ev = [e for e in events if e["event"] == "passive"]
    pos = np.array([e["position"] for e in ev])
    q = np.round(np.column_stack([log["q1"], log["q2"]]) * COUNTS / (2 * np.pi)).astype(int)
    n = len(q)
    starts = [s for s in range(len(pos) - n + 1) if np.array_equal(pos[s:s + n], q)]
    assert len(starts) == 1, f"the log's rows match the drives' SYNCs at {starts}"
    rows = ev[starts[0]:starts[0] + n]
    return {k: np.array([e[k] for e in rows]) for k in ("kappa", "phi1", "angle", "counts")}


@pytest.mark.parametrize("measures", ["absolute", "elbow"])
def test_hil_mode_sensor_is_the_plants_true_mode(robust: Path, tmp_path: Path, measures: str) -> None:
    """The cia402 backend: node 1 sends 0x60E4:1 in its TPDO3 each SYNC; the master converts it
    (phi1 = offset + polarity x 2 pi x counts / counts_per_rev, + q1 for an encoder on the
    elbow joint, which reads phi1 - q1) for fbc_set_passive_angle. The
    planner's robust crossing, as the fmu-backend test: on the bench's faster one, two rows at
    |kappa| ~ 0.003..0.006 read +1 on both backends alike (the 17-bit q has no two distinct DGM
    branches there: a limit of the reading at the singularity, not of the bus)."""
    cfg = _hil_sensor_config(measures=measures)
    extra = DRIVES_SENSOR + (["--passive-elbow"] if measures == "elbow" else [])
    run, events = run_on_drives(tmp_path, cfg, robust, extra)
    assert run.returncode == 0, run.stderr
    pdos = [e for e in events if e["event"] == "pdos" and e["node"] == 1]
    assert pdos and "0x381" in pdos[-1]["tpdos"], pdos  # TPDO3 of node 1 ...
    assert all("0x382" not in e["tpdos"] for e in events if e["event"] == "pdos" and e["node"] == 2)
    log = run.log()
    truth = plant_truth(events, log)
    n = controller_rows(log, robust)
    kappa, sensor = truth["kappa"][:n], log["mode_sensor"][:n]
    assert_reads_the_true_mode(sensor, kappa, log, n)
    # the counts are the plant's phi1 (or phi1 - q1) through that encoder (what the master undoes)
    np.testing.assert_array_equal(truth["counts"], np.round(-(truth["angle"] - 0.3) * COUNTS / (2 * np.pi)))
    rel = truth["phi1"] - truth["angle"]  # 0, or the true q1 (within a count of the log's)
    q1 = log["q1"] if measures == "elbow" else np.zeros_like(rel)
    assert np.max(np.abs(rel - q1)) <= 2 * np.pi / COUNTS


def test_hil_wrong_polarity_refused_by_the_start_check(crossing: Path, tmp_path: Path) -> None:
    """The conversion matters: the config says +1 where the encoder counts against phi1. The
    phi1 read is then not the plant's and reads the other assembly mode: the start check
    refuses (exit 4) before any drive is enabled, naming the sensor's reading."""
    cfg = _hil_sensor_config(polarity=1)
    run, events = run_on_drives(tmp_path, cfg, crossing, DRIVES_SENSOR)
    assert run.returncode == 4, run.stderr
    start = int(np.sign(start_row(crossing)[13]))
    for w in (f"the passive-joint sensor reads assembly mode {-start:+d}", f"trajectory starts in {start:+d}",
              "drives not enabled", "polarity"):
        assert w in run.stderr, (w, run.stderr)
    assert not run.log_path.exists()
    assert not any(e["event"] == "state" and e["new"] == "Operation Enabled" for e in events)


def test_dry_run_lists_the_passive_encoder(crossing: Path, tmp_path: Path) -> None:
    cfg = _hil_sensor_config()
    with drives_for(tmp_path, cfg, crossing, DRIVES_SENSOR) as d:
        path = write_toml(tmp_path / "dry.toml", cfg)
        p = subprocess.run([str(BENCH), "--check", "--config", str(path)], capture_output=True,
                           text=True, timeout=60)
        events = d.stop()
    assert p.returncode == 0, p.stderr
    line = next((ln for ln in p.stdout.splitlines() if ln.startswith("passive encoder")), "")
    for w in ("node 1, 0x60E4:01 in TPDO3 (COB-ID 0x381)", f"of {COUNTS}/rev", "polarity -1", "offset 0.3 rad",
              "measures phi1:"):
        assert w in line, (w, p.stdout)
    assert "passive encoder 0x60E4:01 in TPDO3 of node 1: 6 frames per cycle" in p.stdout, p.stdout
    phi1 = float(line.split("phi1 = ")[1].split()[0])
    plant = [e["phi1"] for e in events if e["event"] == "passive"]
    assert plant and abs(phi1 - plant[-1]) <= np.pi / COUNTS + 1e-9, (phi1, plant[-1])
    assert all(e["value"] == 0 for e in events if e["event"] == "controlword")


def test_hil_drive_without_the_encoder_refused_at_start_up(crossing: Path, tmp_path: Path) -> None:
    """The config names node 2, the encoder is on node 1: node 2 refuses the mapping of 0x60E4
    (CiA 301 abort 0x06040041) and the start-up stops there, naming node, object and sensor."""
    cfg = _hil_sensor_config()
    cfg["passive_sensor"]["node"] = 2
    run, events = run_on_drives(tmp_path, cfg, crossing, DRIVES_SENSOR, "r")
    assert run.returncode == 3, run.stderr
    for w in ("node 2: SDO write 0x1A02:01 aborted", "0x06040041", "cannot send the passive encoder",
              "0x60E4:01 in TPDO3", "[passive_sensor] node = 2"):
        assert w in run.stderr, (w, run.stderr)
    assert not run.log_path.exists()
    assert all(e["value"] == 0 for e in events if e["event"] == "controlword")
