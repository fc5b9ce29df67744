"""The controller FMU's ModelStructure: every output declares its dependency on the seven
inputs q[1..2], qd[1..2], passiveAngle, tauApplied[1..2] (FMI 2 and 3), and that is true at
run time for the motion inputs (the sensors are off by default): at one communication point, with no doStep,
the outputs follow the inputs last set and equal those of an instance that saw only those
inputs."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

from controller import binding as b
from plant import fmi2_slave

FMU2 = b.REPO / "build" / "fmu" / "FiveBarController.fmu"
FMU3 = b.REPO / "build" / "fmu" / "FiveBarController-fmi3.fmu"
INPUTS = ["q[1]", "q[2]", "qd[1]", "qd[2]", "passiveAngle", "tauApplied[1]", "tauApplied[2]"]
MOTION = INPUTS[:4]  # the passive-joint sensor and the applied torque are off by default
COUNTERS = {"steps"}  # counts control steps: one more per new set of inputs, by design


@pytest.mark.parametrize("path", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_every_output_declares_the_seven_inputs(path):
    md = read_model_description(str(path))
    outs = md.outputs
    assert {u.variable.name for u in outs} == \
        {v.name for v in md.modelVariables if v.causality == "output"}
    for u in outs:
        assert u.dependencies is not None, u.variable.name
        assert [d.name for d in u.dependencies] == INPUTS, u.variable.name
    # in initialization mode the outputs are constant: the first control step comes after it
    assert {u.variable.name for u in md.initialUnknowns} >= {u.variable.name for u in outs}
    for u in md.initialUnknowns:
        assert u.dependencies == [], u.variable.name


def test_outputs_are_constant_in_initialization_mode(unzipped):
    md = read_model_description(str(unzipped))
    messages: list[str] = []
    fmu = fmi2_slave(md, unzipped, "init", messages)
    try:
        fmu.enterInitializationMode()
        vr = {v.name: v.valueReference for v in md.modelVariables}
        outs = [v.valueReference for v in md.modelVariables
                if v.causality == "output" and v.type == "Real"]
        fmu.setReal([vr[n] for n in MOTION], [1.9, 1.4, 0.1, -0.1])
        a = fmu.getReal(outs)
        fmu.setReal([vr[n] for n in MOTION], [1.8, 1.3, -0.2, 0.3])
        assert fmu.getReal(outs) == a and not any(a), messages
    finally:
        fmu.freeInstance()


class Ctrl:
    """A controller instance in step mode at t = 0 (default trajectory)."""

    def __init__(self, unzipped: Path, md):
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu = fmi2_slave(md, unzipped, "ctrl", self.messages)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def set_inputs(self, x: list[float]) -> None:
        self.fmu.setReal([self.vr[n] for n in MOTION], x)

    def outputs(self) -> dict[str, float]:
        get = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
               "Enumeration": self.fmu.getInteger, "Boolean": self.fmu.getBoolean}  # FMI 2
        return {v.name: get[v.type]([v.valueReference])[0]
                for v in self.md.modelVariables if v.causality == "output"}


def start_pose(csv: Path) -> list[float]:
    """q1, q2, qd1, qd2 of the trajectory's first sample."""
    lines = [ln for ln in csv.read_text().splitlines() if ln and not ln.startswith("#")]
    head, first = lines[0].split(","), [float(v) for v in lines[1].split(",")]
    return [first[head.index(c)] for c in ("q1", "q2", "qd1", "qd2")]


@pytest.fixture(scope="module")
def unzipped():
    if not FMU2.exists():
        pytest.fail(f"{FMU2} missing: run `make build`")
    d = extract(str(FMU2))
    yield Path(d)
    shutil.rmtree(d, ignore_errors=True)


def test_outputs_follow_the_inputs_without_a_step(unzipped):
    md = read_model_description(str(unzipped))
    x, y = Ctrl(unzipped, md), Ctrl(unzipped, md)
    try:
        q0 = start_pose(unzipped / "resources" / "trajectory.csv")
        a = [q0[0] + 0.004, q0[1] - 0.003, 0.05, -0.02]
        bb = [q0[0] - 0.002, q0[1] + 0.005, -0.03, 0.04]
        x.set_inputs(a)
        ya = x.outputs()
        x.set_inputs(bb)  # same communication point, no doStep
        yb = x.outputs()
        y.set_inputs(bb)  # another instance that only ever saw bb
        only_b = y.outputs()
        assert x.messages == [] and y.messages == [], (x.messages, y.messages)
        assert ya["faultCode"] == yb["faultCode"] == 0
        for n in ("tau[1]", "tau[2]", "error[1]", "error[2]", "ee.x", "kappa"):
            assert ya[n] != yb[n], f"{n} did not follow the inputs"
        for n, v in yb.items():
            if n not in COUNTERS:
                assert v == only_b[n], f"{n}: {v} after a then b, {only_b[n]} after b only"
        assert yb["error[1]"] == pytest.approx(yb["qRef[1]"] - bb[0], abs=1e-15)
    finally:
        x.fmu.freeInstance()
        y.fmu.freeInstance()
