"""crossingState is an FMI Enumeration in both controller FMUs (issue 11): the type
CrossingState is declared with exactly the C library's fbc_crossing_state (names and values
read from controller/include/fivebar_controller.h), fmpy validates both FMUs and reads the
output in FMI 2 and FMI 3 (simulate_fmu), and FMI 3 gives it through fmi3GetInt64 only
(fmi3GetInt32 of it is refused, as fmi3GetInt64 of an Int32 is)."""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from controller import binding as b
from conftest import CONTROLLER_FMUS
from plant import fmi2_slave

FMUS = CONTROLLER_FMUS
HEADER = b.REPO / "controller" / "include" / "fivebar_controller.h"


def c_crossing_states() -> list[tuple[str, int]]:
    """(item name, value) of fbc_crossing_state, FBC_CROSS_IN_BAND -> "inBand", in C order."""
    body = re.search(r"typedef enum \{(.*?)\} fbc_crossing_state;", HEADER.read_text(), re.S)
    assert body, f"no fbc_crossing_state in {HEADER}"
    items = re.findall(r"FBC_CROSS_(\w+)\s*=\s*(-?\d+)", body.group(1))
    assert len(items) >= 2, body.group(1)

    def camel(c: str) -> str:
        first, *rest = c.lower().split("_")
        return first + "".join(w.capitalize() for w in rest)
    return [(camel(n), int(v)) for n, v in items]


@pytest.fixture(scope="module")
def unzipped(controller_fmus_unzipped):
    return controller_fmus_unzipped


def xml_root(version: int) -> ET.Element:
    with zipfile.ZipFile(FMUS[version]) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


@pytest.mark.parametrize("version", [2, 3])
def test_model_description_declares_the_c_enum(version):
    """Read twice: the raw XML (the element names of the standard) and fmpy's reading."""
    want = c_crossing_states()
    root = xml_root(version)
    if version == 2:
        typ = root.find("TypeDefinitions/SimpleType[@name='CrossingState']")
        items = typ.findall("Enumeration/Item")
        sv = root.find("ModelVariables/ScalarVariable[@name='crossingState']")
        assert sv.get("causality") == "output"
        assert sv.find("Enumeration").get("declaredType") == "CrossingState"
        assert sv.find("Integer") is None
    else:
        typ = root.find("TypeDefinitions/EnumerationType[@name='CrossingState']")
        items = typ.findall("Item")
        var = root.find("ModelVariables/Enumeration[@name='crossingState']")
        assert var.get("causality") == "output" and var.get("declaredType") == "CrossingState"
    assert [(i.get("name"), int(i.get("value"))) for i in items] == want
    assert typ.get("description") and all(i.get("description") for i in items), "documented"
    md = read_model_description(str(FMUS[version]))
    v = next(x for x in md.modelVariables if x.name == "crossingState")
    assert v.type == "Enumeration" and v.declaredType.name == "CrossingState"
    assert [(i.name, int(i.value)) for i in v.declaredType.items] == want
    # modeEstimate stays a signed number (+1, -1, 0), bounded
    m = next(x for x in md.modelVariables if x.name == "modeEstimate")
    assert m.type == ("Integer" if version == 2 else "Int32") and (m.min, m.max) in (("-1", "1"), (-1, 1))


@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_validates_and_simulates_the_enumeration_output(version):
    """simulate_fmu reads crossingState in both versions (FMI 3: through fmi3GetInt64). At the
    default trajectory's start pose with the estimator on, the state is "approaching" with the
    default band and "inBand" when the band covers that pose's |kappa|: the output is the
    estimator's, not a constant."""
    assert validate_fmu(str(FMUS[version])) == []
    items = dict(c_crossing_states())
    with zipfile.ZipFile(FMUS[version]) as z:  # the FMU's own default trajectory
        lines = [ln for ln in z.read("resources/trajectory.csv").decode().splitlines()
                 if ln and not ln.startswith("#")]
    first = dict(zip(lines[0].split(","), map(float, lines[1].split(","))))
    start = {"q[1]": first["q1"], "q[2]": first["q2"], "modeEstimator": True}
    got = {}
    for band in (0.15, 0.99):
        r = simulate_fmu(str(FMUS[version]), stop_time=0.02, output_interval=1e-3,
                         output=["crossingState", "faultCode", "kappa"],
                         start_values={**start, "modeKappaBand": band})
        assert np.all(r["faultCode"] == 0), r["faultCode"]
        got[band] = set(int(x) for x in r["crossingState"][1:])  # [0]: initialization (0)
        k = float(np.max(np.abs(r["kappa"][1:])))
    assert k > 0.15, f"the start pose's |kappa| = {k} is in the default band"
    assert got[0.15] == {items["approaching"]} and got[0.99] == {items["inBand"]}, got


def _instance(version: int, unzipdir: Path):
    md = read_model_description(str(unzipdir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    kw = dict(guid=md.guid, unzipDirectory=str(unzipdir),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="enum")
    messages: list[str] = []
    if version == 3:
        fmu = FMU3Slave(**kw)
        fmu.instantiate(logMessage=lambda env, status, cat, msg: messages.append(msg.decode()))
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu = fmi2_slave(md, unzipdir, "enum", messages)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    return fmu, vr, messages


def test_fmi3_enumeration_through_int64_only(unzipped):
    fmu, vr, messages = _instance(3, unzipped[3])
    try:
        cs, me = vr["crossingState"], vr["modeEstimate"]
        assert list(fmu.getInt64([cs])) == [c_crossing_states()[0][1]]  # approaching (estimator off)
        with pytest.raises(FMICallException):
            fmu.getInt32([cs])
        assert any("crossingState" in m and "Enumeration" in m for m in messages), messages
        with pytest.raises(FMICallException):  # Int64 is the Enumerations' accessor, not Int32's
            fmu.getInt64([me])
        assert any("modeEstimate" in m for m in messages), messages
        with pytest.raises(FMICallException):  # an output is never set
            fmu.setInt64([cs], [2])
        assert list(fmu.getInt32([me]))[0] in (-1, 0, 1)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_fmi2_enumeration_through_get_integer(unzipped):
    fmu, vr, messages = _instance(2, unzipped[2])
    try:
        assert list(fmu.getInteger([vr["crossingState"]])) == [c_crossing_states()[0][1]]
        with pytest.raises(FMICallException):
            fmu.getReal([vr["crossingState"]])
        with pytest.raises(FMICallException):
            fmu.setInteger([vr["crossingState"]], [2])
    finally:
        fmu.terminate()
        fmu.freeInstance()
