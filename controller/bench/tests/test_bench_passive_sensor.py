"""The bench's passive-joint sensor ([estimator] passive_sensor = true, [passive_sensor]
counts_per_rev): the fmu backend reads the plant's phi[1] through its own encoder before every
control step; the log's mode_sensor is the plant's true assembly mode; a crossing that falls
back (the drive limit lowered) is caught with the sensor alone; bad keys are named; the cia402
backend, which has no passive encoder channel, refuses it."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from co_sim import trajectory_file

from .harness import base_config, free_udp_ports, run_bench, write_toml

FAULT_FAILED_CROSSING = 12
COUNTS = 1 << 17  # a 17-bit passive encoder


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
    assert np.sign(kappa[0]) != np.sign(kappa[-1]), "the run crosses"
    # read at every step; where the two branches are a few counts apart (|kappa| well above the
    # encoder's resolution) it is the plant's mode; at the singularity itself either is right
    assert np.all(np.abs(sensor) == 1)
    clear = np.abs(kappa) > 1e-3
    assert np.count_nonzero(~clear) < 5
    np.testing.assert_array_equal(sensor[clear], np.sign(kappa[clear]))
    # the controller takes the sensor's mode (confidence 1) with the estimator off
    np.testing.assert_array_equal(log["mode_est"][:n][clear], sensor[clear])
    assert np.all(log["mode_conf"][:n] == 1.0)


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
    "unknown key": (_cfg(estimator={"passive_sensor": True}, passive={"counts_per_rev": COUNTS, "node": 1}),
                    ["[passive_sensor] node", "unknown key"]),
    "cia402 backend": (_cfg("cia402", estimator={"passive_sensor": True}, passive={"counts_per_rev": COUNTS}),
                       ["[estimator] passive_sensor = true", "the cia402 backend does not read a "
                        "passive-joint encoder", "backend = \"fmu\""]),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_passive_sensor_config_rejected_naming_it(crossing: Path, tmp_path: Path, name: str) -> None:
    cfg, words = BAD[name]
    path = write_toml(tmp_path / "bad.toml", cfg)
    run = run_bench(path, crossing, tmp_path / "never.csv")
    assert run.returncode == 2, run.stderr
    assert str(path) in run.stderr
    for w in words:
        assert w in run.stderr, (w, run.stderr)
    assert not (tmp_path / "never.csv").exists()
