"""The FiveBarController FMU for FMI 3.0 (build/fmu/FiveBarController-fmi3.fmu), built from the
same model source and variable table as the FMI 2.0 one: valid, the same variables, the
same torques as the FMI 2.0 FMU and the binding for the same measurements, the same answers
to bad input, and the String parameter trajectory.file."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from controller import binding as b
from conftest import CONTROLLER_FMUS, quintic_rows
from plant import fmi2_slave

FMUS = CONTROLLER_FMUS
INPUTS = ("q[1]", "q[2]", "qd[1]", "qd[2]")
REALS = ("tau[1]", "tau[2]", "tauDemand[1]", "tauDemand[2]", "blendWeight", "qRef[1]", "qRef[2]",
         "qdRef[1]", "qdRef[2]", "kappa", "error[1]", "error[2]")
INTS = ("faultCode", "activeModel", "steps")
A = ((-0.02, 0.13), (0.03, 0.115))  # the default trajectory's motion (default_trajectory.py)
B = ((0.03, 0.115), (-0.02, 0.12))  # another one


@pytest.fixture(scope="module")
def unzipped(controller_fmus_unzipped):
    return controller_fmus_unzipped


def write_csv(path: Path, rows: np.ndarray) -> Path:
    lines = ["# test trajectory", ",".join(b.TRAJ_COLUMNS)]
    lines += [",".join(repr(float(v)) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def read_csv(path: Path) -> np.ndarray:
    """The rows of a trajectory CSV ('#' lines and the header skipped)."""
    lines = [ln for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    assert lines[0] == ",".join(b.TRAJ_COLUMNS)
    return np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])


class Ctrl:
    """One controller FMU instance (FMI 2 or 3) behind the same small interface, left in
    initialization mode; its log is collected in messages."""

    def __init__(self, version: int, unzipdir: Path, start: dict[str, float] | None = None,
                 trajectory: str | None = None):
        self.version = version
        md = read_model_description(str(unzipdir))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.messages: list[str] = []
        kw = dict(guid=md.guid, unzipDirectory=str(unzipdir),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ctrl")
        if version == 3:
            self.fmu = FMU3Slave(**kw)
            self.fmu.instantiate(logMessage=self._log3)
        else:
            self.fmu = fmi2_slave(md, unzipdir, "ctrl", self.messages)
        for name, v in (start or {}).items():
            t = self.types[name]
            if t in ("Integer", "Int32"):
                (self.fmu.setInt32 if version == 3 else self.fmu.setInteger)([self.vr[name]], [int(v)])
            elif t == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(v)])
            else:
                self.set_reals([name], [v])
        if trajectory is not None:
            self.set_file(trajectory)
        if version == 3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.enterInitializationMode()

    def _log3(self, env, status, category, message) -> None:
        self.messages.append(message.decode(errors="replace"))

    def set_file(self, value: str) -> None:
        self.fmu.setString([self.vr["trajectory.file"]], [value])

    def get_file(self) -> str:
        v = self.fmu.getString([self.vr["trajectory.file"]])[0]
        return v.decode() if isinstance(v, bytes) else v

    def set_reals(self, names, values) -> None:
        vrs, vals = [self.vr[n] for n in names], [float(x) for x in values]
        (self.fmu.setFloat64 if self.version == 3 else self.fmu.setReal)(vrs, vals)

    def reals(self, names) -> list[float]:
        vrs = [self.vr[n] for n in names]
        return list((self.fmu.getFloat64 if self.version == 3 else self.fmu.getReal)(vrs))

    def ints(self, names) -> list[int]:
        vrs = [self.vr[n] for n in names]
        return list((self.fmu.getInt32 if self.version == 3 else self.fmu.getInteger)(vrs))

    def step(self, t: float, h: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()


def test_fmi3_fmu_is_valid_with_the_same_variables(unzipped):
    problems = validate_fmu(str(FMUS[3]))
    assert problems == [], problems
    md2, md3 = (read_model_description(str(FMUS[v])) for v in (2, 3))
    assert md3.fmiVersion == "3.0" and md3.coSimulation.modelIdentifier == "FiveBarController"
    assert md3.instantiationToken == md2.guid
    types = {"Real": "Float64", "Integer": "Int32"}

    def table(md, rename):
        return [(v.name, v.valueReference, rename.get(v.type, v.type), v.causality, v.variability,
                 None if v.start is None else str(v.start)) for v in md.modelVariables]
    assert table(md3, {}) == table(md2, types)
    assert (unzipped[3] / "resources" / "trajectory.csv").read_bytes() == \
        (unzipped[2] / "resources" / "trajectory.csv").read_bytes()


@pytest.mark.parametrize("variant", ["full", "simplified", "multimodel"])
def test_fmi3_same_torques_as_fmi2_and_binding(unzipped, params, tmp_path, variant):
    """Measurements = the trajectory's q, qd plus a deterministic off-reference wobble (so
    that the feedback and the measured-state models matter); every output bit-identical
    between FMI 2 and FMI 3, torques equal to the binding's to 1e-12."""
    rows = quintic_rows(params, *B, 0.3)
    f = write_csv(tmp_path / "b.csv", rows)
    code = {"full": 0, "simplified": 1, "multimodel": 2}[variant]
    ctrls = {v: Ctrl(v, unzipped[v], {"variant": code, "kp[2]": 2000.0}, str(f)) for v in (2, 3)}
    cfg = b.Config.default(params).with_changes(variant=variant)
    cfg = cfg.with_changes(kp=(cfg.kp[0], 2000.0))
    ref = b.Controller(cfg, b.Trajectory.load(f, params))
    h, t = 1e-3, 0.0
    got: dict[int, list] = {2: [], 3: []}
    taus_binding = []
    try:
        for c in ctrls.values():
            c.fmu.exitInitializationMode()
        for k in range(len(rows) + 20):  # past the end too (the last pose held)
            r = rows[min(k, len(rows) - 1)]
            meas = (r[7] + 2e-3 * np.sin(0.05 * k), r[8] - 1e-3 * np.cos(0.07 * k),
                    r[9] + 0.02 * np.sin(0.03 * k), r[10] + 0.01)
            for v, c in ctrls.items():
                c.set_reals(INPUTS, meas)
                got[v].append(c.reals(REALS) + c.ints(INTS))
                c.step(t, h)
            o = ref.step(t, meas[:2], meas[2:])
            assert o.fault == 0, o.fault_message
            taus_binding.append([*o.tau, *o.tau_demand])
            t += h  # the FMU's clock: t + h at each doStep
    finally:
        for c in ctrls.values():
            c.close()
    g2, g3 = np.array(got[2]), np.array(got[3])
    assert g2.shape == (len(rows) + 20, len(REALS) + len(INTS))
    assert np.array_equal(g2, g3)  # the same model behind both layers: the same bits
    assert set(g3[:, len(REALS)]) == {0}  # no fault
    assert np.array_equal(g3[:, -1], np.arange(1, len(rows) + 21))  # one step per point
    assert np.allclose(g3[:, :4], np.array(taus_binding), rtol=0, atol=1e-12)
    assert np.max(np.abs(g3[:, 2:4])) > 1e-3  # torques that are not all zero


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_measurement_is_an_error_status(unzipped, version, bad):
    """As in FMI 2: a NaN/inf measurement is refused by the FMI layer with an error status and
    a message naming the input; the controller keeps its last inputs and a finite torque."""
    c = Ctrl(version, unzipped[version])
    c.fmu.exitInitializationMode()
    try:
        row = read_csv(unzipped[version] / "resources" / "trajectory.csv")[0]
        c.set_reals(INPUTS, (row[7], row[8], 0.0, 0.0))
        assert c.ints(["faultCode"]) == [0]
        c.step(0.0, 1e-3)
        with pytest.raises(FMICallException):
            c.set_reals(["q[1]"], [bad])
        assert any("q[1]" in m for m in c.messages), c.messages
        assert all(np.isfinite(c.reals(["tau[1]", "tau[2]"])))
    finally:
        c.close()


@pytest.mark.parametrize("version", [2, 3])
def test_fault_is_an_output_with_zero_torque(unzipped, params, tmp_path, version):
    """A measurement far from the reference trips the following-error fault (code 5), a
    velocity beyond its limit code 4: an output, latched, with zero torque."""
    rows = quintic_rows(params, *A, 0.05)
    f = write_csv(tmp_path / "a.csv", rows)
    q0 = tuple(rows[0, 7:9])
    for meas, code in (((q0[0] + 0.5, q0[1], 0.0, 0.0), 5), ((*q0, 0.0, 1e3), 4)):
        c = Ctrl(version, unzipped[version], trajectory=str(f))
        c.fmu.exitInitializationMode()
        try:
            c.set_reals(INPUTS, meas)
            assert c.ints(["faultCode"]) == [code], c.messages
            assert c.reals(["tau[1]", "tau[2]"]) == [0.0, 0.0]
            assert c.ints(["activeModel"]) == [-1]
            c.step(0.0, 1e-3)
            c.set_reals(INPUTS, (rows[1, 7], rows[1, 8], 0.0, 0.0))  # back on the reference
            assert c.ints(["faultCode"]) == [code]  # latched
        finally:
            c.close()


def test_fmi3_trajectory_file(unzipped, params, tmp_path, monkeypatch):
    """trajectory.file in FMI 3: a path or a file: URI changes the reference; empty = the
    FMU's resources/trajectory.csv; a missing file fails exitInitializationMode naming it;
    not settable after initialization."""
    rows = quintic_rows(params, *B, 0.1)
    d = tmp_path / "dir with space"
    d.mkdir()
    f = write_csv(d / "b.csv", rows)
    monkeypatch.chdir(tmp_path)
    vin = list(INPUTS)

    def refs(c: Ctrl, data: np.ndarray, n: int) -> np.ndarray:
        out = []
        for k in range(n):
            c.set_reals(vin, data[k, 7:11])
            out.append(c.reals(["qRef[1]", "qRef[2]"]))
            assert c.ints(["faultCode"]) == [0], c.messages
            c.step(k * 1e-3, 1e-3)
        return np.array(out)

    default = read_csv(unzipped[3] / "resources" / "trajectory.csv")
    assert np.min(np.abs(default[:30, 7:9] - rows[:30, 7:9])) > 1e-2  # really another reference
    for value, data in ((str(f), rows), ("dir with space/b.csv", rows), (f.as_uri(), rows),
                        ("", default)):
        c = Ctrl(3, unzipped[3], trajectory=value)
        try:
            assert c.get_file() == value
            c.fmu.exitInitializationMode()
            assert np.allclose(refs(c, data, 30), data[:30, 7:9], rtol=0, atol=1e-9), value
            with pytest.raises(FMICallException):
                c.set_file("other.csv")
            assert any("trajectory.file" in m and "step mode" in m for m in c.messages), c.messages
        finally:
            c.close()
    c = Ctrl(3, unzipped[3], trajectory="no/such/trajectory.csv")
    try:
        with pytest.raises(FMICallException):
            c.fmu.exitInitializationMode()
        msg = [m for m in c.messages if "no/such/trajectory.csv" in m]
        assert msg and "cannot open" in msg[0] and str(tmp_path) in msg[0], c.messages
    finally:
        c.close()


def test_fmi3_resource_path_without_trailing_separator(unzipped, monkeypatch):
    """FMI 3 says resourcePath ends in a separator; an importer that leaves it off must still
    get the default resources/trajectory.csv (the layer adds the separator)."""
    import os

    default = read_csv(unzipped[3] / "resources" / "trajectory.csv")
    with monkeypatch.context() as m:
        m.setattr(os.path, "sep", "")  # fmpy builds resourcePath as join(dir, "resources") + sep
        c = Ctrl(3, unzipped[3], trajectory="")
    try:
        c.fmu.exitInitializationMode()
        c.set_reals(list(INPUTS), default[0, 7:11])
        assert c.ints(["faultCode"]) == [0], c.messages
        assert np.allclose(c.reals(["qRef[1]", "qRef[2]"]), default[0, 7:9], rtol=0, atol=1e-12)
    finally:
        c.close()
