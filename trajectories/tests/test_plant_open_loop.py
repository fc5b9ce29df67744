"""The robust plan's ideal torques, open loop, drive the plant FMU (FMI 2.0 CS, nominal
parameters) through the planned crossing.

Tolerance: the FMU holds each torque over a 1 ms step (zero-order hold); sampling the
planned torque at mid-step makes the open-loop path error second order in the step,
so halving the step must cut the error by well over 2 (measured: 3.4 um at 1 ms,
0.79 um at 0.5 ms, 0.24 um at 0.25 ms). 50 um bounds the 1 ms run with an order of margin,
and the horizon is the plan's own 0.35 s: open loop, model errors would grow
without bound, here there are none (same nominal parameters on both sides).
"""
from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .conftest import REPO, require


def run_open_loop(fmu_dir: str, md, traj, h: float) -> dict[str, np.ndarray]:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=fmu_dir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="open_loop")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    q0 = traj.evaluate([0.0])["q"][0]
    s.setReal([vr["q0[1]"], vr["q0[2]"], vr["qd0[1]"], vr["qd0[2]"]], [*q0, 0.0, 0.0])
    s.setInteger([vr["assemblyMode0"]], [int(traj.metadata["assembly_modes"][0])])
    s.exitInitializationMode()
    n = int(round(traj.duration / h))
    tau = traj.evaluate((np.arange(n) + 0.5) * h)["tau"]      # mid-step samples
    out = np.zeros((n, 3))
    outs = [vr["ee.x"], vr["ee.y"], vr["kappa"]]
    for k in range(n):
        s.setReal([vr["tau[1]"], vr["tau[2]"]], list(tau[k]))
        s.doStep(k * h, h)
        out[k] = s.getReal(outs)
    s.terminate()
    s.freeInstance()
    X = traj.cartesian((np.arange(n) + 1) * h)[0]
    return {"err": np.hypot(out[:, 0] - X[:, 0], out[:, 1] - X[:, 1]), "kappa": out[:, 2]}


@pytest.fixture(scope="module")
def plant():
    fmu = require(REPO / "build" / "fmu" / "FiveBar.fmu", "make build")
    md = read_model_description(str(fmu))
    d = extract(str(fmu))
    yield d, md
    shutil.rmtree(d, ignore_errors=True)


def test_robust_torques_open_loop_reproduce_the_crossing(plant, plans):
    d, md = plant
    tr = plans["robust"]
    r1 = run_open_loop(d, md, tr, 1e-3)
    k = r1["kappa"]
    assert k[0] > 0 and k[-1] < 0                       # assembly mode changed as planned
    assert np.sum(np.diff(np.sign(k)) != 0) == 1        # once
    assert np.max(r1["err"]) < 50e-6
    r2 = run_open_loop(d, md, tr, 5e-4)
    assert np.max(r2["err"]) < np.max(r1["err"]) / 2.5  # second order: the error is the hold's
