"""The SSP of plant + controller: valid for fmpy, and its run is the co-simulation's."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from co_sim import scenario as sc
from co_sim.master import CONTROLLER_FMU, simulate
from co_sim.ssp import build_ssp, run_ssp


@pytest.fixture(scope="module")
def ssp(tmp_path_factory: pytest.TempPathFactory, line_traj: Path, plant_fmu2: Path) -> Path:
    if not CONTROLLER_FMU.exists():
        pytest.fail(f"{CONTROLLER_FMU} is missing: run `make build`")
    return build_ssp(tmp_path_factory.mktemp("ssp") / "FiveBarSystem.ssp", line_traj)


def test_fmpy_reads_and_runs_the_ssp(ssp: Path) -> None:
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp))                       # validates against the SSP 1.0 schema
    assert {e.name for e in ssd.system.elements} == {"plant", "controller"}
    assert len(ssd.system.connections) == 6
    r = simulate_ssp(str(ssp), stop_time=0.01, step_size=1e-3)
    assert len(r) == 10 and "plant.q[1]" in r.dtype.names


def test_ssp_run_equals_cosimulation(ssp: Path, line_traj: Path, tmp_path: Path) -> None:
    """Same system through the SSP (controller FMU, Jacobi: one period of delay) and
    through the master (binding, delay_steps = 1, ideal sensors): the same numbers."""
    r = run_ssp(ssp)
    s = sc.parse({"trajectory": {"file": str(line_traj)}, "controller": {"variant": "multimodel"},
                  "sensor": {"encoder_counts": 0, "velocity": "plant", "delay_steps": 1}},
                 str(tmp_path / "ssp-equivalent.toml"))
    L = simulate(s).log
    assert len(r["time"]) == len(L["t"])
    for ssp_name, col in (("plant.q[1]", "q1"), ("plant.q[2]", "q2"), ("plant.qd[1]", "qd1"),
                          ("plant.kappa", "kappa"), ("controller.tau[1]", "tau1"),
                          ("controller.tau[2]", "tau2"), ("controller.tauDemand[1]", "tau1_demand"),
                          ("controller.ee.xRef", "x_ref"), ("controller.kappaRef", "kappa_ref")):
        np.testing.assert_allclose(r[ssp_name], L[col], rtol=0, atol=1e-9, err_msg=ssp_name)
    assert np.sign(r["plant.kappa"][-1]) != np.sign(r["plant.kappa"][0])
