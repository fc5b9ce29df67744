"""The controller FMU's String parameter trajectory.file: another trajectory changes the
reference, a missing or malformed file is an error naming the path (and the line), a NULL
or invalid string is rejected by the FMI layer, and the default resources/trajectory.csv
still works."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

from controller import binding as b
from conftest import quintic_rows
from plant import fmi2_slave

FMU = b.REPO / "build" / "fmu" / "FiveBarController.fmu"
A = ((-0.02, 0.13), (0.03, 0.115))  # the motion of the default trajectory (default_trajectory.py)
B = ((0.03, 0.115), (-0.02, 0.12))  # another one, starting elsewhere


@pytest.fixture(scope="module")
def md():
    if not FMU.exists():
        pytest.fail(f"{FMU} missing: run `make build`")
    return read_model_description(str(FMU))


@pytest.fixture(scope="module")
def unzipped():
    d = extract(str(FMU))
    yield Path(d)
    shutil.rmtree(d, ignore_errors=True)


def read_csv(path: Path) -> np.ndarray:
    """The rows of a trajectory CSV ('#' lines and the header skipped)."""
    lines = [ln for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    assert lines[0] == ",".join(b.TRAJ_COLUMNS)
    return np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])


def write_csv(path: Path, rows: np.ndarray) -> Path:
    lines = ["# test trajectory", ",".join(b.TRAJ_COLUMNS)]
    lines += [",".join(repr(float(v)) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


class Ctrl:
    """One controller instance in initialization mode (log collected in messages)."""

    def __init__(self, md, unzipped: Path):
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu = fmi2_slave(md, unzipped, "ctrl", self.messages)

    def set_file(self, value: str | None) -> None:
        self.fmu.setString([self.vr["trajectory.file"]], [value])

    def get_file(self) -> str:
        return self.fmu.getString([self.vr["trajectory.file"]])[0].decode()

    def refs(self, rows: np.ndarray, n: int) -> np.ndarray:
        """qRef at the first n samples, measuring exactly the trajectory's q, qd."""
        vin = [self.vr[k] for k in ("q[1]", "q[2]", "qd[1]", "qd[2]")]
        vref = [self.vr["qRef[1]"], self.vr["qRef[2]"]]
        out = []
        for k in range(n):
            self.fmu.setReal(vin, list(rows[k, 7:11]))
            out.append(self.fmu.getReal(vref))
            assert self.fmu.getInteger([self.vr["faultCode"]]) == [0], self.messages
            self.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        return np.array(out)

    def close(self) -> None:
        self.fmu.freeInstance()


@pytest.fixture
def ctrl(md, unzipped):
    c = Ctrl(md, unzipped)
    yield c
    c.close()


def test_string_parameter_in_model_description(md):
    v = {x.name: x for x in md.modelVariables}["trajectory.file"]
    assert (v.type, v.causality, v.variability, v.start) == ("String", "parameter", "fixed", "")


def test_default_still_reads_resources_trajectory(ctrl, unzipped, params):
    default = read_csv(unzipped / "resources" / "trajectory.csv")
    assert np.allclose(default[:, 1:3][[0, -1]], A, atol=1e-12)  # the file is what we think
    assert ctrl.get_file() == ""
    ctrl.fmu.enterInitializationMode()
    ctrl.fmu.exitInitializationMode()
    assert np.allclose(ctrl.refs(default, 20), default[:20, 7:9], rtol=0, atol=1e-12)


@pytest.mark.parametrize("form", ["absolute", "relative", "uri"])
def test_trajectory_file_changes_the_reference(ctrl, unzipped, params, tmp_path, monkeypatch,
                                               form):
    rows = quintic_rows(params, *B, 0.1)
    d = tmp_path / "dir with space"
    d.mkdir()
    f = write_csv(d / "b.csv", rows)
    monkeypatch.chdir(tmp_path)
    value = {"absolute": str(f), "relative": "dir with space/b.csv", "uri": f.as_uri()}[form]
    assert "%20" in f.as_uri()  # the URI form exercises percent-decoding
    ctrl.set_file(value)
    assert ctrl.get_file() == value
    ctrl.fmu.enterInitializationMode()
    ctrl.fmu.exitInitializationMode()
    got = ctrl.refs(rows, 30)
    assert np.allclose(got, rows[:30, 7:9], rtol=0, atol=1e-12)
    default = read_csv(unzipped / "resources" / "trajectory.csv")
    assert np.min(np.abs(got - default[:30, 7:9])) > 1e-2  # really another reference


def test_settable_in_initialization_mode_not_after(ctrl, params, tmp_path):
    f = write_csv(tmp_path / "b.csv", quintic_rows(params, *B, 0.05))
    ctrl.fmu.enterInitializationMode()
    ctrl.set_file(str(f))
    ctrl.fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        ctrl.set_file("other.csv")
    assert any("trajectory.file" in m and "step mode" in m for m in ctrl.messages), ctrl.messages
    assert ctrl.get_file() == str(f)


def test_missing_file_is_an_error_naming_it(ctrl, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ctrl.set_file("no/such/trajectory.csv")
    ctrl.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        ctrl.fmu.exitInitializationMode()
    msg = [m for m in ctrl.messages if "no/such/trajectory.csv" in m]
    assert msg and "cannot open" in msg[0], ctrl.messages
    assert f"resolved against the working directory {tmp_path}" in msg[0], msg[0]


def test_relative_path_names_its_base_when_loaded(ctrl, params, tmp_path, monkeypatch):
    write_csv(tmp_path / "b.csv", quintic_rows(params, *B, 0.05))
    monkeypatch.chdir(tmp_path)
    ctrl.fmu.setDebugLogging(True, ["logEvents"])
    ctrl.set_file("b.csv")
    ctrl.fmu.enterInitializationMode()
    ctrl.fmu.exitInitializationMode()
    assert any(f"trajectory b.csv (a relative path: resolved against the working directory "
               f"{tmp_path})" in m for m in ctrl.messages), ctrl.messages


@pytest.mark.parametrize("damage, where", [
    (lambda lines: lines.__setitem__(7, lines[7].replace(",", ",abc,", 1)), ":8: "),
    (lambda lines: lines.__setitem__(1, lines[1].replace("q2", "qq")), ":2: column 9"),
    (lambda lines: lines.__setitem__(9, lines[9].replace(",", ";")), ":10: "),
])
def test_malformed_file_is_an_error_naming_path_and_line(ctrl, params, tmp_path, damage, where):
    f = write_csv(tmp_path / "bad.csv", quintic_rows(params, *B, 0.05))
    lines = f.read_text().splitlines()
    damage(lines)
    f.write_text("\n".join(lines) + "\n")
    ctrl.set_file(f.as_uri())
    ctrl.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        ctrl.fmu.exitInitializationMode()
    assert any(f"{f}{where}" in m for m in ctrl.messages), ctrl.messages


def test_inconsistent_file_names_line_and_column(ctrl, params, tmp_path):
    rows = quintic_rows(params, *B, 0.05)
    rows[5, 8] += 0.01  # q2 of data row 6 (line 8 with the comment and the header)
    f = write_csv(tmp_path / "inconsistent.csv", rows)
    ctrl.set_file(str(f))
    ctrl.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        ctrl.fmu.exitInitializationMode()
    assert any(f"{f}:8: column 9 (q2)" in m for m in ctrl.messages), ctrl.messages


@pytest.mark.parametrize("value, reason", [
    (None, "NULL"), ("x" * 5000, "too long"), ("bad\x01name.csv", "control character"),
])
def test_null_or_invalid_string_is_rejected(ctrl, value, reason):
    with pytest.raises(FMICallException):
        ctrl.set_file(value)
    assert any("trajectory.file" in m and reason in m for m in ctrl.messages), ctrl.messages
    assert ctrl.get_file() == ""  # previous value kept
    ctrl.fmu.enterInitializationMode()
    ctrl.fmu.exitInitializationMode()  # and the default trajectory still loads


def test_remote_file_uri_is_rejected(ctrl):
    ctrl.set_file("file://otherhost/traj.csv")
    ctrl.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        ctrl.fmu.exitInitializationMode()
    assert any("file://otherhost/traj.csv" in m and "file URI" in m for m in ctrl.messages)


def test_reset_restores_the_default(ctrl, params, tmp_path):
    ctrl.set_file(str(write_csv(tmp_path / "b.csv", quintic_rows(params, *B, 0.05))))
    ctrl.fmu.reset()
    assert ctrl.get_file() == ""
