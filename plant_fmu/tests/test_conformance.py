"""The FMI standards' fine print, on the plant FMUs (FiveBar.fmu 2.0, FiveBar-fmi3.fmu 3.0)
and on what the generator makes of any variable table: memory management, ModelStructure
dependencies (declared and true at run time), the GUID as an interface fingerprint,
documentation/, stopTime, eventModeUsed."""
from __future__ import annotations

import ctypes
import math
import re
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy

from plant_fmu.tests.conftest import BUILD, FMU2, FMU3, MINIMAL_TABLE, Plant
from plant_fmu.tools.fmu_docs import fmi_headers_license, fmpy_c_code
from plant_fmu.tools.fmu_modeldesc import interface_token, load_table

ROOT = Path(__file__).resolve().parents[2]
PLANT_TABLE = ROOT / "plant_fmu" / "model" / "variables.toml"
CONTROLLER_TABLE = ROOT / "controller" / "fmu" / "variables.toml"
ALL_FMUS = {"FiveBar.fmu": PLANT_TABLE, "FiveBar-fmi3.fmu": PLANT_TABLE,
            "FiveBarController.fmu": CONTROLLER_TABLE,
            "FiveBarController-fmi3.fmu": CONTROLLER_TABLE}
# SUNDIALS is compiled in from the Debian source package unpacked in the build tree
SUNDIALS_LICENSE = BUILD / "sundials" / "src" / "LICENSE"
# the plant's outputs computed from the current input (all others: from the state)
FEEDTHROUGH = {"tauApplied[1]": "tau[1]", "tauApplied[2]": "tau[2]",
               "saturated[1]": "tau[1]", "saturated[2]": "tau[2]"}


# ---- memory --------------------------------------------------------------------------

def test_fmi2_declares_it_never_uses_the_memory_callbacks():
    md = read_model_description(str(FMU2))
    assert md.coSimulation.canNotUseMemoryManagementFunctions is True


def test_fmi2_runs_with_no_memory_callbacks(fmu_dirs):
    """What canNotUseMemoryManagementFunctions = true allows an importer: NULL allocateMemory
    and freeMemory. The FMU must instantiate, step and free without them."""
    md = read_model_description(str(fmu_dirs[2]))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(fmu_dirs[2]), modelIdentifier="FiveBar",
                    instanceName="nocallbacks")
    log: list[str] = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, st, cat, msg: log.append(msg.decode()))
    addLoggerProxy(ctypes.byref(cb))
    assert not cb.allocateMemory and not cb.freeMemory
    fmu.instantiate(callbacks=cb)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        for k in range(10):
            fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        assert fmu.getReal([md.modelVariables[0].valueReference])[0] == pytest.approx(0.01)
    finally:
        fmu.freeInstance()


# ---- ModelStructure dependencies -------------------------------------------------------

@pytest.mark.parametrize("path", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_output_dependencies_declared(path):
    md = read_model_description(str(path))
    outputs = [u for u in md.outputs]
    assert outputs and {u.variable.name for u in outputs} == \
        {v.name for v in md.modelVariables if v.causality == "output"}
    for u in outputs:
        assert u.dependencies is not None, f"{u.variable.name}: dependencies not declared"
        got = [d.name for d in u.dependencies]
        want = [FEEDTHROUGH[u.variable.name]] if u.variable.name in FEEDTHROUGH else []
        assert got == want, u.variable.name


def _outputs(plant: Plant) -> dict[str, float]:
    """Every output of the plant, read now."""
    md = read_model_description(str(FMU2 if plant.version == 2 else FMU3))
    return {v.name: plant.get(v.name) for v in md.modelVariables if v.causality == "output"}


@pytest.mark.parametrize("version", [2, 3])
def test_dependencies_hold_without_a_step(plant_factory, version):
    """Set tau, read every output, set another tau at the same communication point, read
    again: an output declared independent is unchanged, a dependent one follows the new tau."""
    plant = plant_factory(version)
    plant.init({"qd0[1]": 1.0, "qd0[2]": -1.0})
    tau_max = plant.get("drive.tauMax")
    t = 0.0
    for _ in range(5):  # leave the initial point: the state outputs come from a step
        plant.set({"tau[1]": 0.1, "tau[2]": -0.1})
        plant.step(t, 1e-3)
        t += 1e-3
    a = (0.2 * tau_max, -0.3 * tau_max)
    b = (-2.0 * tau_max, 0.5 * tau_max)  # axis 1 beyond the limit, axis 2 within
    plant.set({"tau[1]": a[0], "tau[2]": a[1]})
    ya = _outputs(plant)
    plant.set({"tau[1]": b[0], "tau[2]": b[1]})
    yb = _outputs(plant)
    assert len(ya) > 30
    for name in ya:
        if name not in FEEDTHROUGH:
            assert yb[name] == ya[name], f"{name} changed with tau at t = {t}"
    assert (ya["tauApplied[1]"], ya["tauApplied[2]"]) == pytest.approx(a, rel=1e-15)
    assert (yb["tauApplied[1]"], yb["tauApplied[2]"]) == pytest.approx((-tau_max, b[1]), rel=1e-15)
    assert (ya["saturated[1]"], ya["saturated[2]"]) == (False, False)
    assert (yb["saturated[1]"], yb["saturated[2]"]) == (True, False)


INITIAL_TAU = {"lambda[1]", "lambda[2]", *FEEDTHROUGH}  # from tau in initialization mode


@pytest.mark.parametrize("path", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_initial_unknowns_dependencies_declared(path):
    """In initialization mode the outputs depend on the parameters, lambda (the consistent
    accelerations) and the drive outputs also on tau: no input-to-output loop elsewhere."""
    md = read_model_description(str(path))
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    for u in md.initialUnknowns:
        deps = {d.name for d in u.dependencies}
        taus = {d for d in deps if d.startswith("tau[")}
        assert deps - taus == params, u.variable.name
        name = u.variable.name
        want = ({"tau[1]", "tau[2]"} if name.startswith("lambda") else
                {FEEDTHROUGH[name]} if name in FEEDTHROUGH else set())
        assert taus == want, name


@pytest.mark.parametrize("version", [2, 3])
def test_initial_dependencies_hold(plant_factory, version):
    plant = plant_factory(version)
    if version == 2:
        plant.fmu.setupExperiment(startTime=0.0)
        plant.fmu.enterInitializationMode()
    else:
        plant.fmu.enterInitializationMode(startTime=0.0)
    plant.set({"tau[1]": 0.1, "tau[2]": 0.0})
    ya = _outputs(plant)
    plant.set({"tau[1]": -0.2, "tau[2]": 0.3})
    yb = _outputs(plant)
    for name in ya:
        if name not in INITIAL_TAU:
            assert yb[name] == ya[name], f"{name} changed with tau in initialization mode"
    assert yb["lambda[1]"] != ya["lambda[1]"] and yb["tauApplied[2]"] == 0.3


# ---- tauActed: the torque of the last step, state (no feedthrough) -------------------------

ACTED = ("tauActed[1]", "tauActed[2]")
APPLIED = ("tauApplied[1]", "tauApplied[2]")


@pytest.mark.parametrize("path", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_tau_acted_declares_no_dependency(path):
    """What a dependency-aware master (OMSimulator) reads: dependencies="" in the Outputs
    (not undeclared, which means every input) and no input among its InitialUnknown's."""
    md = read_model_description(str(path))
    outputs = {u.variable.name: u for u in md.outputs}
    initial = {u.variable.name: u for u in md.initialUnknowns}
    for name in ACTED:
        assert outputs[name].dependencies == [], name
        assert not [d.name for d in initial[name].dependencies if d.causality == "input"], name


def _torque(k: int, tau_max: float) -> tuple[float, float]:
    """A torque changing at every step, axis 1 beyond the limit on part of the way."""
    return (2.0 * tau_max * math.sin(0.05 * k), 0.3 * tau_max * math.cos(0.11 * k))


@pytest.mark.parametrize("method", [1, 2, 3])
@pytest.mark.parametrize("version", [2, 3])
def test_tau_acted_is_the_previous_steps_tau_applied(plant_factory, version, method):
    """At every step, after the new tau is set: tauActed = the tauApplied read before the
    previous step (the saturated torque that acted over it), 0 before the first step."""
    p = plant_factory(version)
    p.init({"solver.method": method})
    tau_max = p.get("drive.tauMax")
    before = (0.0, 0.0)  # no torque has acted at the start
    saturated = 0
    for k in range(150):
        a = _torque(k, tau_max)
        p.set({"tau[1]": a[0], "tau[2]": a[1]})
        assert tuple(p.get(n) for n in ACTED) == before, f"step {k}"
        before = tuple(p.get(n) for n in APPLIED)
        saturated += abs(a[0]) > tau_max
        p.step(k * 1e-3, 1e-3)
        assert tuple(p.get(n) for n in ACTED) == before, f"after step {k}"
    assert saturated > 20 and before != (0.0, 0.0)


@pytest.mark.parametrize("version", [2, 3])
def test_tau_acted_through_the_fmu_state(plant_factory, version):
    """tauActed is state: a restored (or deserialized, in another instance) state gives the
    value of the saved point back, not the one of the instance's last step."""
    p = plant_factory(version)
    p.init()
    for k in range(20):
        p.set(dict(zip(("tau[1]", "tau[2]"), _torque(k, 1.0))))
        p.step(k * 1e-3, 1e-3)
    saved = tuple(p.get(n) for n in ACTED)
    fmu = p.fmu
    state = fmu.getFMUstate() if version == 2 else fmu.getFMUState()
    p.set({"tau[1]": 0.01, "tau[2]": -0.02})
    p.step(20e-3, 1e-3)
    assert tuple(p.get(n) for n in ACTED) == (0.01, -0.02) != saved
    (fmu.setFMUstate if version == 2 else fmu.setFMUState)(state)
    assert tuple(p.get(n) for n in ACTED) == saved
    blob = fmu.serializeFMUstate(state) if version == 2 else fmu.serializeFMUState(state)
    q = plant_factory(version)
    q.init()
    st = q.fmu.deSerializeFMUstate(blob) if version == 2 else q.fmu.deserializeFMUState(blob)
    (q.fmu.setFMUstate if version == 2 else q.fmu.setFMUState)(st)
    assert tuple(q.get(n) for n in ACTED) == saved and q.get("time") == pytest.approx(20e-3)


# ---- GUID / instantiationToken -----------------------------------------------------------

@pytest.mark.parametrize("name", sorted(ALL_FMUS))
def test_token_is_the_fingerprint_of_the_table(name):
    md = read_model_description(str(BUILD / "fmu" / name))
    token = md.guid if md.fmiVersion == "2.0" else md.instantiationToken
    assert token == interface_token(load_table(ALL_FMUS[name]))
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-5[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}\}",
                        token)


MINIMAL = MINIMAL_TABLE


@pytest.mark.parametrize("change,new_token", [
    (('unit = "rad"', 'unit = "m"'), True),                       # a unit
    (('name = "y"', 'name = "z"'), True),                         # a name
    (('causality = "output"', 'causality = "local"'), True),      # a causality
    (('name = "y"\n', 'name = "y"\ntype = "Integer"\n'), True),   # a type (then no unit)
    (("", '[[variable]]\nname = "w"\ncausality = "output"\n'), True),  # one more variable
    (('description = "a torque"', 'description = "the torque"'), False),  # not interface
    (('start = 0.0', 'start = 1.5'), False),
])
def test_changed_interface_gets_a_new_token(tmp_path, change, new_token):
    def token(text: str) -> str:
        f = tmp_path / "t.toml"
        f.write_text(text)
        return interface_token(load_table(f))
    base = token(MINIMAL)
    old, new = change
    changed = MINIMAL + new if not old else MINIMAL.replace(old, new)
    if 'type = "Integer"' in changed:
        changed = changed.replace('type = "Integer"\ncausality = "output"\nunit = "rad"\n',
                                  'type = "Integer"\ncausality = "output"\n')
    assert changed != MINIMAL
    assert (token(changed) != base) is new_token


def test_a_typed_token_is_refused(tmp_path):
    from plant_fmu.tools.fmu_modeldesc import TableError
    f = tmp_path / "t.toml"
    f.write_text(MINIMAL.replace('description = "demo"', 'description = "demo"\n'
                                 'instantiationToken = "{x}"'))
    with pytest.raises(TableError, match="instantiationToken must not be given"):
        load_table(f)


# ---- documentation/ ------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(ALL_FMUS))
def test_documentation_index_and_licenses(name):
    with zipfile.ZipFile(BUILD / "fmu" / name) as z:
        files = set(z.namelist())
        index = z.read("documentation/index.html").decode()
        fmi_lic = z.read("documentation/licenses/FMI-headers.txt").decode()
        links = re.findall(r'href="([^"]+)"', index)
        assert links and all(f"documentation/{ln}" in files for ln in links), links
        licenses = {f for f in files if f.startswith("documentation/licenses/")}
        assert {f"documentation/{ln}" for ln in links} >= licenses  # every licence listed
        version = "2" if "fmi3" not in name else "3"
        assert fmi_lic == fmi_headers_license(version, fmpy_c_code())
        assert "BSD-2-Clause" in fmi_lic and "Modelica Association" in fmi_lic
        if name.startswith("FiveBar.") or name.startswith("FiveBar-"):  # the plant links SUNDIALS
            sundials = z.read("documentation/licenses/SUNDIALS.txt")
            assert sundials == SUNDIALS_LICENSE.read_bytes()
            assert sundials == z.read("sources/sundials_src/LICENSE")  # the sources' own licence
            assert sundials.startswith(b"BSD 3-Clause License")
        else:
            assert "documentation/licenses/SUNDIALS.txt" not in files


# ---- stopTime --------------------------------------------------------------------------------

@pytest.mark.parametrize("version", [2, 3])
def test_step_past_a_defined_stop_time_is_an_error(plant_factory, version):
    plant = plant_factory(version, logging_on=True)
    if version == 2:
        plant.fmu.setupExperiment(startTime=0.0, stopTime=0.01)
        plant.fmu.enterInitializationMode()
    else:
        plant.fmu.enterInitializationMode(startTime=0.0, stopTime=0.01)
    plant.fmu.exitInitializationMode()
    t = 0.0
    for _ in range(10):  # ten steps of 1 ms reach the stopTime (with the rounding of the sum)
        plant.step(t, 1e-3)
        t += 1e-3
    q = plant.get("qTrue[1]")
    with pytest.raises(FMICallException):
        plant.step(t, 1e-3)
    assert "passes the stopTime 0.01" in plant.messages()
    assert plant.get("qTrue[1]") == q  # the step is not taken


def test_no_stop_time_no_limit(plant_factory):
    plant = plant_factory(2)
    plant.init()  # setupExperiment without a stopTime: the default experiment's 2 s is no limit
    plant.step(0.0, 2.5)
    assert plant.get("time") == pytest.approx(2.5)


# ---- eventModeUsed (FMI 3) -----------------------------------------------------------------

def _fmu3(fmu_dir: Path, event_mode_used: bool, log: list[str]) -> FMU3Slave:
    md = read_model_description(str(fmu_dir))
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=str(fmu_dir),
                    modelIdentifier="FiveBar", instanceName="events")
    fmu.instantiate(loggingOn=True, eventModeUsed=event_mode_used,
                    logMessage=lambda env, st, cat, msg: log.append(msg.decode()))
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    return fmu


def test_fmi3_tolerates_event_mode_used_with_a_log_line(fmu_dirs):
    """hasEventMode = false, yet an importer that uses Event Mode (fmusim --event-mode-used
    does) runs: after exitInitializationMode the FMU is in an empty Event Mode."""
    assert read_model_description(str(fmu_dirs[3])).coSimulation.hasEventMode is False
    log: list[str] = []
    fmu = _fmu3(fmu_dirs[3], True, log)
    try:
        assert any("eventModeUsed = true ignored" in m for m in log), log
        with pytest.raises(FMICallException):  # Event Mode first, as FMI 3 has it
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert "call fmi3EnterStepMode first" in log[-1]
        flags = fmu.updateDiscreteStates()
        assert not any(flags[:5]), flags  # nothing to update, no next event
        fmu.enterStepMode()
        q = fmu.getFloat64([1])[0]
        for k in range(3):
            fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        fmu.enterEventMode()
        fmu.updateDiscreteStates()
        fmu.enterStepMode()
        fmu.doStep(currentCommunicationPoint=3e-3, communicationStepSize=1e-3)
        assert fmu.getFloat64([0])[0] == pytest.approx(4e-3) and fmu.getFloat64([1])[0] == q
    finally:
        fmu.freeInstance()


def test_fmi3_without_event_mode_used_has_no_event_mode(fmu_dirs):
    log: list[str] = []
    fmu = _fmu3(fmu_dirs[3], False, log)
    try:
        for call in (fmu.updateDiscreteStates, fmu.enterStepMode, fmu.enterEventMode):
            with pytest.raises(FMICallException):
                call()
            assert "eventModeUsed = false" in log[-1]
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    finally:
        fmu.freeInstance()
