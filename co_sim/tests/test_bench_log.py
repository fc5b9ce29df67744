"""The bench runtime's log follows co_sim's column contract: `co_sim plot` reads it, and in
software in the loop it matches the co-simulation of the same set-up."""
from __future__ import annotations

import json
import re
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest

from co_sim import log as lg
from co_sim import scenario as sc
from co_sim.__main__ import main
from co_sim.master import simulate
from co_sim.scenario import REPO_ROOT

BENCH = REPO_ROOT / "build" / "bin" / "fivebar-bench"
SIL = REPO_ROOT / "controller" / "bench" / "sil.toml"


@pytest.fixture(scope="module")
def bench_log(tmp_path_factory: pytest.TempPathFactory, planner_trajectories: Path,
              plant_fmu2: Path) -> Path:
    if not BENCH.exists() or not SIL.exists():
        pytest.fail(f"{BENCH} or {SIL} missing: run `make build`")
    d = tmp_path_factory.mktemp("bench")
    text = SIL.read_text()
    text = re.sub(r'(?m)^timing = .*$', 'timing = "free"', text)       # no sleeping in a test
    text = re.sub(r'(?m)^path = .*FiveBar\.fmu.*$', f'path = "{plant_fmu2}"', text)
    cfg = d / "sil.toml"
    cfg.write_text(text)
    log = d / "bench.csv"
    r = subprocess.run([str(BENCH), "--config", str(cfg), "--trajectory",
                        str(planner_trajectories / "robust.csv"), "--log", str(log)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return log


def test_plot_reads_the_bench_log(bench_log: Path, tmp_path: Path) -> None:
    assert main(["plot", str(bench_log), "--out", str(tmp_path), "--controller", "bench"]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert set(lg.SUMMARY_KEYS) <= set(s) and s["crossed"]
    assert (tmp_path / "torques.png").exists() and (tmp_path / "crossing.gif").exists()


def test_bench_sil_matches_cosimulation(bench_log: Path, planner_trajectories: Path,
                                        tmp_path: Path) -> None:
    """Same plant FMU, same law, 17-bit encoders, differenced velocity, one sample of
    delay, exact model: the bench's log and the co-simulation agree sample by sample
    (the bench logs measured angles: compare them with q*_meas)."""
    cfg = tomllib.loads(SIL.read_text())
    s = sc.parse({"trajectory": {"file": str(planner_trajectories / "robust.csv")},
                  "controller": {"variant": cfg["controller"]["variant"], "wn": cfg["controller"]["wn"],
                                 "zeta": cfg["controller"]["zeta"], "kappa_on": cfg["controller"]["kappa_on"],
                                 "kappa_off": cfg["controller"]["kappa_off"]},
                  "sensor": {"encoder_counts": cfg["fmu"]["encoder_counts"],
                             "delay_steps": cfg["fmu"]["delay_steps"], "velocity": cfg["fmu"]["velocity"]}},
                 str(tmp_path / "bench-equivalent.toml"))
    a, b = simulate(s).log, lg.read_csv(bench_log)
    n = len(a["t"]) - 1          # the bench ramps the torque down after the last sample
    assert len(b["t"]) >= n
    for mine, theirs in (("t", "t"), ("q1_meas", "q1"), ("q2_meas", "q2"), ("q1_ref", "q1_ref"),
                         ("tau1_demand", "tau1_demand"), ("tau2_demand", "tau2_demand"),
                         ("tau1", "tau1"), ("tau2", "tau2"), ("model_weight", "model_weight"),
                         ("saturated", "saturated"), ("fault_code", "fault_code")):
        np.testing.assert_allclose(b[theirs][:n], a[mine][:n], rtol=0, atol=1e-9, err_msg=mine)
