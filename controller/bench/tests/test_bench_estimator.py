"""The bench's assembly-mode estimate ([estimator]) is the library's: the fmu backend's log
replayed through the binding's estimator gives the same mode_est / mode_conf row by row; and a
crossing that falls back (the drive limit lowered) trips fault 12 on the bench."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fivebar_params
from co_sim import trajectory_file
from controller.binding import ModeEstimator

from .harness import (assert_config_refused, base_config, check_log_complete, crossed,
                      free_udp_ports, run_bench, run_on_drives, write_toml)

FAULT_FAILED_CROSSING = 12


def run_with_estimator(tmp: Path, trajectory: Path, fmu_delay: int = 1, **estimator: Any):
    cfg = base_config("fmu", "free")
    cfg["fmu"]["delay_steps"] = fmu_delay
    cfg["estimator"] = {"enabled": True, **estimator}
    return cfg, run_bench(write_toml(tmp / "sil.toml", cfg), trajectory, tmp / "bench.csv")


def replay(log: dict[str, np.ndarray], n: int, lag: int = 1, torque: Any = float,
           **settings: Any) -> tuple[np.ndarray, np.ndarray]:
    """The binding's estimator fed the bench's measured q and the torque command of lag rows
    before (0 before the first), through torque (what the drive makes of a command)."""
    est = ModeEstimator(int(np.sign(log["kappa_ref"][0])), fivebar_params.load(), **settings)
    mode, conf = np.zeros(n, dtype=int), np.zeros(n)
    for i in range(n):
        j = i - lag
        tau = (torque(log["tau1"][j]), torque(log["tau2"][j])) if j >= 0 else (0.0, 0.0)
        o = est.update(float(log["t"][i]), (float(log["q1"][i]), float(log["q2"][i])), tau)
        mode[i], conf[i] = o.mode, o.confidence
    return mode, conf


def controller_rows(log: dict[str, np.ndarray], trajectory: Path, settle: float = 0.2) -> int:
    """Rows the controller stepped (the stop ramp after them does not run the law)."""
    t_last = float(trajectory_file.read(trajectory).col("t")[-1])
    return int(np.count_nonzero(log["t"] < t_last + settle + 0.5e-3))


def test_bench_estimate_equals_library(robust: Path, tmp_path: Path) -> None:
    _, run = run_with_estimator(tmp_path, robust)
    assert run.returncode == 0, run.stderr
    log = run.log()
    n = controller_rows(log, robust)
    assert 0 < n < len(log["t"])
    mode, conf = replay(log, n)
    assert np.array_equal(log["mode_est"][:n], mode)
    assert np.max(np.abs(log["mode_conf"][:n] - conf)) < 1e-12
    # the crossing is seen: the estimate ends decided in the other mode, with confidence
    assert mode[-1] == -mode[0] != 0 and conf[-1] > 0.5
    # the comparison can fail: another window gives another estimate
    mode10, conf10 = replay(log, n, window=10)
    assert not (np.array_equal(mode10, mode) and np.allclose(conf10, conf, atol=1e-12))


def differs(mode: np.ndarray, conf: np.ndarray, mode2: np.ndarray, conf2: np.ndarray) -> bool:
    """Two estimates are not the same row by row (a wrong torque moves the confidence by ~1e-6
    here: far above the 1e-12 of the same computation)."""
    return not np.array_equal(mode, mode2) or float(np.max(np.abs(conf - conf2))) > 1e-9


def test_bench_applied_torque_is_the_torque_that_acted(robust: Path, tmp_path: Path) -> None:
    """[estimator] applied_torque = true: the estimator takes the plant's tauActed, read with q.
    The plant's drive limit lowered to 0.2 N.m ([fmu] parameters drive.tauMax; the controller
    allows 1.5 N.m, the commands peak near 0.56 N.m, the robot still crosses) and [fmu]
    delay_steps = 2: the torque that acted over (t_{k-1}, t_k] is the command of row k - 3
    clipped at 0.2 N.m. The library fed that gives the bench's estimate row by row; fed the
    unclipped commands, the command of row k - 2, or the bench without the setting, it does not."""
    def run(tmp: Path, **estimator: Any):
        cfg = base_config("fmu", "free")
        cfg["fmu"]["delay_steps"] = 2
        cfg["fmu"]["parameters"]["drive.tauMax"] = 0.2
        cfg["estimator"] = {"enabled": True, **estimator}
        tmp.mkdir(exist_ok=True)
        r = run_bench(write_toml(tmp / "sil.toml", cfg), robust, tmp / "bench.csv")
        assert r.returncode == 0, r.stderr
        return r.log()

    log = run(tmp_path / "on", applied_torque=True)
    n = controller_rows(log, robust)

    def clip(tau: float) -> float:  # what the plant takes
        return float(np.clip(tau, -0.2, 0.2))

    mode, conf = replay(log, n, lag=3, torque=clip, applied_torque=1)
    assert np.array_equal(log["mode_est"][:n], mode)
    assert np.max(np.abs(log["mode_conf"][:n] - conf)) < 1e-12
    assert mode[-1] == -mode[0] != 0 and conf[-1] > 0.5  # the crossing is seen
    assert differs(mode, conf, *replay(log, n, lag=3, applied_torque=1))  # the saturation counts
    assert differs(mode, conf, *replay(log, n, lag=2, torque=clip, applied_torque=1))  # the alignment
    off = run(tmp_path / "off")  # the command history
    assert differs(mode, conf, off["mode_est"][:n], off["mode_conf"][:n])


def per_mille(tau: float, rated_Nm: float = 1.5) -> float:
    """A command through the bus and back as the torque actual value 0x6077 (polarity +1, no
    gear): per-mille of the rated torque, rounded half away from zero as the master does."""
    x = float(tau) * 1e3 / rated_Nm
    p = float(np.sign(x) * np.floor(abs(x) + 0.5))
    return p * rated_Nm * 1e-3


def test_hil_applied_torque_from_0x6077_crosses(robust: Path, tmp_path: Path) -> None:
    """cia402, pdo_layout = "full": the estimator takes the drives' 0x6077 (the virtual drives
    report the torque the plant took over the last cycle). The crossing succeeds, the estimate
    ends in the new mode, and it is the library's fed the command of two rows before (one cycle
    on the bus, one acting) in per-mille: fed the previous row's, it is not."""
    cfg = base_config("cia402", "free")
    cfg["cia402"]["pdo_layout"] = "full"
    cfg["estimator"] = {"enabled": True, "applied_torque": True}
    run, _ = run_on_drives(tmp_path, cfg, robust)
    assert run.returncode == 0, run.stderr
    log = check_log_complete(run)
    assert crossed(log)
    assert not np.any(log["fault_code"])
    n = controller_rows(log, robust)
    mode, conf = replay(log, n, lag=2, torque=per_mille, applied_torque=1)
    assert mode[-1] == -mode[0] != 0 and conf[-1] > 0.5
    assert np.array_equal(log["mode_est"][:n], mode)
    assert np.max(np.abs(log["mode_conf"][:n] - conf)) < 1e-12
    assert differs(mode, conf, *replay(log, n, lag=1, torque=per_mille, applied_torque=1))


def test_bench_window_setting_reaches_the_estimator(robust: Path, tmp_path: Path) -> None:
    _, run = run_with_estimator(tmp_path, robust, window=10)
    assert run.returncode == 0, run.stderr
    log = run.log()
    n = controller_rows(log, robust)
    mode, conf = replay(log, n, window=10)
    assert np.array_equal(log["mode_est"][:n], mode)
    assert np.max(np.abs(log["mode_conf"][:n] - conf)) < 1e-12


def test_bench_decision_setting_reaches_the_estimator(robust: Path, tmp_path: Path) -> None:
    """[estimator] decision = "sequential" (with the calibrated fit, as experiment 6; with the
    default fit it decides this crossing where the window does): the library's estimate with that
    decision, row by row; not the window decision's (it decides the crossing earlier)."""
    fit = {"fit_extra": 3}
    _, run = run_with_estimator(tmp_path, robust, decision="sequential", **fit)
    assert run.returncode == 0, run.stderr
    log = run.log()
    n = controller_rows(log, robust)
    mode, conf = replay(log, n, decision="sequential", **fit)
    assert np.array_equal(log["mode_est"][:n], mode)
    assert np.max(np.abs(log["mode_conf"][:n] - conf)) < 1e-12
    window_mode, window_conf = replay(log, n, decision="window", **fit)
    assert differs(mode, conf, window_mode, window_conf)
    decided = lambda m: int(np.flatnonzero((m != 0) & (np.cumsum(m == 0) > 0))[0])  # noqa: E731
    assert decided(mode) < decided(window_mode), "the sequential decision comes first"


def test_failed_crossing_trips_fault_12_on_the_bench(robust: Path, tmp_path: Path) -> None:
    """The drive limit lowered (as co_sim/failed_crossings.py's "falls back" case): the robot
    falls back while the reference goes on; the estimate says so and the bench stops. The
    following-error limit is loosened (0.1 -> 0.3 rad): at 0.1 it stops this run first, at 87 ms,
    before the reference has left the band."""
    cfg = base_config("fmu", "free")
    cfg["controller"]["tau_max"] = "0.03 N.m"
    cfg["controller"]["following_error_max"] = 0.3
    cfg["estimator"] = {"enabled": True, "reaction": "stop"}
    run = run_bench(write_toml(tmp_path / "sil.toml", cfg), robust, tmp_path / "bench.csv")
    assert run.returncode != 0
    log = run.log()
    hits = np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)
    assert len(hits), f"no fault 12; faults {set(log['fault_code'].tolist())}: {run.stderr}"
    i = int(hits[0])
    start = int(np.sign(log["kappa_ref"][0]))
    # the plant's true mode at the fault is the start mode: the crossing did fail
    assert np.sign(log["kappa"][i]) == start
    line = next(ln for ln in run.stderr.splitlines() if "fault 12" in ln)
    assert f"t = {log['t'][i]:.4f} s" in line, line  # the time, the estimate, its confidence
    # never near kappa = 0: the mode is certain, caught once the reference is past 0 by the margin
    assert f"robot in mode {start:+d} (confidence {log['mode_conf'][i - 1]:.3f}, estimated, " \
        "certain" in line, line
    # without the estimator the same run is not stopped for a failed crossing
    cfg["estimator"]["enabled"] = False
    off = run_bench(write_toml(tmp_path / "off.toml", cfg), robust, tmp_path / "off.csv")
    assert not np.any(off.log()["fault_code"] == FAULT_FAILED_CROSSING)


def _estimator(**keys: Any) -> dict:
    cfg = base_config("fmu", "free")
    cfg["estimator"] = keys
    return cfg


BAD_ESTIMATOR = {
    "unknown key": (_estimator(windw=20), ["[estimator] windw", "unknown key", "window"]),
    "applied torque type": (_estimator(applied_torque=1), ["[estimator] applied_torque", "true or false"]),
    "window range": (_estimator(window=3), ["[estimator] window = 3", "out of range [4, 200]"]),
    "window type": (_estimator(window=20.5), ["[estimator] window = 20.5", "must be an integer"]),
    "enabled type": (_estimator(enabled="yes"), ["[estimator] enabled", "true or false"]),
    "band range": (_estimator(kappa_band=1.0), ["[estimator]", "kappa_band = 1", "(0, 1)"]),
    "band zero": (_estimator(kappa_band=0.0), ["[estimator] kappa_band = 0.0", "out of range (0"]),
    "decide": (_estimator(decide_llr=-1.0), ["[estimator] decide_llr = -1.0", "out of range"]),
    "delay": (_estimator(delay_steps=8), ["[estimator] delay_steps = 8", "out of range [0, 7]"]),
    "confirm": (_estimator(confirm=0), ["[estimator] confirm = 0", "out of range [1, 200]"]),
    "fit_extra": (_estimator(fit_extra=4), ["[estimator] fit_extra = 4", "out of range [0, 3]"]),
    "ref margin": (_estimator(ref_margin=2.0), ["[estimator] ref_margin = 2.0", "out of range"]),
    "certain kappa": (_estimator(certain_kappa=0.0), ["[estimator] certain_kappa = 0.0", "out of range (0"]),
    "certain kappa vs band": (_estimator(certain_kappa=0.5), ["mode.certain_kappa = 0.5", "kappa_band"]),
    "certain margin": (_estimator(certain_margin=2.0), ["[estimator] certain_margin = 2.0", "out of range"]),
    "certain horizon": (_estimator(certain_horizon="11 s"), ["[estimator] certain_horizon", "out of range"]),
    "sigma unit": (_estimator(sigma_q="1 mm"), ["[estimator] sigma_q", "unit 'mm' is wrong"]),
    "reaction": (_estimator(reaction="brake"), ["[estimator] reaction = \"brake\"", "stop, hold"]),
    "decision": (_estimator(decision="cusum"), ["[estimator] decision = \"cusum\"", "window, sequential"]),
}


def test_applied_torque_refused_with_the_compact_pdo_layout(crossing: Path, tmp_path: Path) -> None:
    """0x6077 is in the full layout's TPDO2 only: the compact one cannot feed it."""
    cfg = base_config("cia402", "free")
    cfg["cia402"]["udp_port"], cfg["cia402"]["udp_peer_port"] = free_udp_ports(2)
    cfg["estimator"] = {"enabled": True, "applied_torque": True}
    assert_config_refused(cfg, ["[estimator] applied_torque = true", "0x6077", 'pdo_layout = "compact"',
                                'set pdo_layout = "full"'], crossing, tmp_path)
    cfg["cia402"]["pdo_layout"] = "compact"  # said explicitly: the same
    assert_config_refused(cfg, ["[estimator] applied_torque = true", 'set pdo_layout = "full"'],
                          crossing, tmp_path)


@pytest.mark.parametrize("name", sorted(BAD_ESTIMATOR))
def test_bad_estimator_key_rejected_naming_it(crossing: Path, tmp_path: Path, name: str) -> None:
    cfg, words = BAD_ESTIMATOR[name]
    assert_config_refused(cfg, words, crossing, tmp_path)
