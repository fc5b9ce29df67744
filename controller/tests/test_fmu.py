"""The FiveBarController FMU (build/fmu/FiveBarController.fmu): a valid FMI 2.0 CS model
description, the same torques as the binding in closed loop with the plant FMU, and
clear errors for bad parameters or a bad trajectory."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from controller import binding as b
from conftest import quintic_rows
from plant import Plant, closed_loop, fmi2_slave

FMU = b.REPO / "build" / "fmu" / "FiveBarController.fmu"


@pytest.fixture(scope="module")
def md():
    if not FMU.exists():
        pytest.fail(f"{FMU} missing: run `make build`")
    return read_model_description(str(FMU))


class ControllerFmu:
    """The controller FMU with trajectory.csv replaced in an extracted copy."""

    def __init__(self, md, rows: np.ndarray | None, start: dict[str, float] | None = None):
        self.dir = extract(str(FMU))
        if rows is not None:
            lines = [",".join(b.TRAJ_COLUMNS)] + [",".join(repr(float(v)) for v in r) for r in rows]
            (Path(self.dir) / "resources" / "trajectory.csv").write_text("\n".join(lines) + "\n")
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu = fmi2_slave(md, self.dir, "ctrl", self.messages)
        for name, v in (start or {}).items():
            if self.types[name] == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(v)])
            elif self.types[name] == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(v)])
            else:
                self.fmu.setReal([self.vr[name]], [float(v)])
        self.fmu.enterInitializationMode()

    def start(self) -> None:
        self.fmu.exitInitializationMode()

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def test_model_description_is_valid(md):
    problems = validate_fmu(str(FMU))
    assert problems == [], problems
    names = {v.name: v for v in md.modelVariables}
    for n in ("q[1]", "q[2]", "qd[1]", "qd[2]"):
        assert names[n].causality == "input"
    for n in ("tau[1]", "tau[2]", "tauDemand[1]", "activeModel", "faultCode", "blendWeight"):
        assert names[n].causality == "output"
    for n in ("variant", "kp[1]", "kd[2]", "kappaOn", "kappaOff", "blend", "plantModel.inertia.I1"):
        assert names[n].causality == "parameter"


def test_fmu_matches_binding_in_closed_loop(md, params):
    rows = quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.2)
    traj = b.Trajectory.from_array(rows, params)
    cfg = b.Config.default(params).with_changes(variant="multimodel")
    ref = closed_loop(params, cfg, traj, delay=0)
    c = ControllerFmu(md, rows, {"variant": 2})
    c.start()
    plant = Plant(params, rows[0, 7:9], rows[0, 9:11], 1)
    vin = [c.vr[n] for n in ("q[1]", "q[2]", "qd[1]", "qd[2]")]
    vout = [c.vr["tau[1]"], c.vr["tau[2]"]]
    taus = []
    try:
        y = plant.outputs()
        for k in range(len(rows)):
            c.fmu.setReal(vin, [y["q[1]"], y["q[2]"], y["qd[1]"], y["qd[2]"]])
            tau = c.fmu.getReal(vout)
            taus.append(tau)
            assert c.fmu.getInteger([c.vr["faultCode"]]) == [0]
            c.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
            if k < len(rows) - 1:
                y = plant.step(1e-3, tau)
        steps = c.fmu.getInteger([c.vr["steps"]])[0]
    finally:
        plant.close()
        c.close()
    taus = np.array(taus)
    assert steps == len(rows)  # one control step per communication point
    # same library, same numbers; the FMU's clock advances as t + h (the run above uses
    # k h), so last-bit differences appear and the plant carries them: compare to 1e-9
    assert np.array_equal(taus[:10], np.column_stack([ref["tau1"], ref["tau2"]])[:10])
    assert np.allclose(taus[:, 0], ref["tau1"], rtol=0, atol=1e-9)
    assert np.allclose(taus[:, 1], ref["tau2"], rtol=0, atol=1e-9)


def test_fmu_errors_are_clear(md, params):
    c = ControllerFmu(md, None, {"kp[1]": -10.0})
    with pytest.raises(FMICallException):
        c.start()
    assert any("kp[1] = -10: must be a finite number > 0" in m for m in c.messages), c.messages
    c.close()
    rows = quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.05)
    rows[5, 8] += 0.01  # q2 no longer the IGM of (x, y)
    c = ControllerFmu(md, rows)
    with pytest.raises(FMICallException):
        c.start()
    assert any("trajectory.csv:7: column 9 (q2)" in m for m in c.messages), c.messages
    c.close()
    # a fault is an output, latched, with zero torque
    rows = quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.05)
    c = ControllerFmu(md, rows)
    c.start()
    try:
        c.fmu.setReal([c.vr["q[1]"], c.vr["q[2]"]], [rows[0, 7] + 0.5, rows[0, 8]])
        assert c.fmu.getInteger([c.vr["faultCode"]]) == [5]
        assert c.fmu.getReal([c.vr["tau[1]"], c.vr["tau[2]"]]) == [0.0, 0.0]
        # NaN measurements never reach the law: the FMI layer rejects them
        with pytest.raises(FMICallException):
            c.fmu.setReal([c.vr["q[1]"]], [float("nan")])
        assert any("q[1]" in m for m in c.messages), c.messages
    finally:
        c.close()


def test_fmu_stale_check_parameters(md, params):
    """staleSteps (default 20) / staleQdRefMin: a frozen q while the reference moves trips
    faultCode 11 after staleSteps repeats; staleSteps = 0 turns the check off."""
    start = {v.name: v.start for v in md.modelVariables}
    assert int(start["staleSteps"]) == 20 and float(start["staleQdRefMin"]) == 0.05
    rows = quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.3)
    k0 = 100
    for steps in (20, 0):
        c = ControllerFmu(md, rows, {"staleSteps": steps})
        c.start()
        vin = [c.vr[n] for n in ("q[1]", "q[2]", "qd[1]", "qd[2]")]
        faults = []
        try:
            for k in range(k0 + 30):
                q = rows[min(k, k0), 7:9]  # frozen from row k0 on, difference velocity 0
                qd = rows[k, 9:11] if k < k0 else (0.0, 0.0)
                c.fmu.setReal(vin, [q[0], q[1], qd[0], qd[1]])
                faults.append(c.fmu.getInteger([c.vr["faultCode"]])[0])
                c.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        finally:
            c.close()
        if steps:
            assert faults.index(11) == k0 + 20 and set(faults[:k0 + 20]) == {0}, faults
        else:
            assert set(faults) == {0}, faults
