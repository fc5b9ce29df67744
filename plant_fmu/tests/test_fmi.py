"""FMI behaviour of FiveBar.fmu (2.0) and FiveBar-fmi3.fmu (3.0): packaging, model
description, master loops, FMU state, reset, logging and bad input."""
from __future__ import annotations

import math
import re
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import fivebar_params
from plant_fmu.tests.conftest import FMU2, FMU3, FREE_CROSSING, make_plant, run

CONTRACT = {  # name: (causality, unit)
    "tau[1]": ("input", "N.m"), "tau[2]": ("input", "N.m"),
    "q[1]": ("output", "rad"), "q[2]": ("output", "rad"),
    "qd[1]": ("output", "rad/s"), "qd[2]": ("output", "rad/s"),
    "phi[1]": ("output", "rad"), "phi[2]": ("output", "rad"),
    "ee.x": ("output", "m"), "ee.y": ("output", "m"), "kappa": ("output", "1"),
    "constraint.residual": ("output", "m"), "energy.kinetic": ("output", "J"),
    "q0[1]": ("parameter", "rad"), "q0[2]": ("parameter", "rad"),
    "qd0[1]": ("parameter", "rad/s"), "qd0[2]": ("parameter", "rad/s"),
    "assemblyMode0": ("parameter", None),
    "friction.fv": ("parameter", "N.m.s/rad"), "friction.fc": ("parameter", "N.m"),
}
OUT = ["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "phi[1]", "phi[2]", "kappa", "lambda[1]"]


@pytest.mark.parametrize("path", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_model_description_valid_and_complete(path):
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == "FiveBar"
    assert md.variableNamingConvention == "structured"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    by_name = {v.name: v for v in md.modelVariables}
    for name, (caus, unit) in CONTRACT.items():
        assert name in by_name, name
        assert by_name[name].causality == caus, name
        assert by_name[name].unit == unit, name
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert {u.variable.name for u in md.outputs} == outputs
    assert outputs <= {u.variable.name for u in md.initialUnknowns}
    # every variable but time documented
    assert all(v.description for v in md.modelVariables if v.name != "time")


def test_start_values_come_from_the_parameter_file():
    par = fivebar_params.load()
    md = read_model_description(str(FMU2))
    start = {v.name: v.start for v in md.modelVariables}
    pairs = {"geometry.d": par.d, "geometry.l1": par.l1, "geometry.l2": par.l2,
             "inertia.I1": par.I1, "inertia.m2": par.m2, "inertia.s2": par.s2,
             "inertia.I2": par.I2, "payload.mp": par.mp, "friction.fv": par.fv,
             "friction.fc": par.fc, "friction.vSmooth": par.v_smooth, "drive.tauMax": par.tau_max,
             "gravity.g": par.g, "gravity.tilt": par.tilt}
    for name, value in pairs.items():
        assert float(start[name]) == value, name


def declared_functions(path) -> set[str]:  # noqa: ANN001
    """Every function the FMI standard's header declares for this FMU's version."""
    v = "fmi2" if path == FMU2 else "fmi3"
    header = (Path(fmpy.__file__).parent / "c-code" / f"{v}Functions.h").read_text()
    return set(re.findall(rf"FMI{v[-1]}_Export\s+{v}\w+TYPE\s+({v}\w+);", header))


@pytest.mark.parametrize("path,platform", [(FMU2, "linux64"), (FMU3, "x86_64-linux")],
                         ids=["fmi2", "fmi3"])
def test_binary_exports_only_fmi_and_needs_only_libc_libm(path, platform, tmp_path):
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        z.extractall(tmp_path)
    assert f"binaries/{platform}/FiveBar.so" in names
    assert "sources/fivebar_model.c" in names and "sources/fivebar_mechanics.c" in names
    so = tmp_path / "binaries" / platform / "FiveBar.so"
    dyn = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    needed = set(re.findall(r"\(NEEDED\).*\[(.+)\]", dyn))
    assert needed <= {"libc.so.6", "libm.so.6"}, needed
    syms = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True,
                          check=True).stdout.split("\n")
    exported = {line.split()[-1] for line in syms if line.strip()}
    declared = declared_functions(path)
    assert exported == declared, exported ^ declared


@pytest.mark.parametrize("path", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_sources_in_the_fmu_build_alone(path, tmp_path):
    """sources/ holds everything needed to rebuild the binary (with SUNDIALS IDA and ARKODE);
    --no-undefined: a missing library is a link error, not a broken .so."""
    with zipfile.ZipFile(path) as z:
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    libs = [subprocess.run(["gcc", f"-print-file-name={lib}"], capture_output=True, text=True,
                           check=True).stdout.strip()
            for lib in ("libsundials_ida.a", "libsundials_arkode.a")]
    so = tmp_path / "rebuilt.so"
    subprocess.run(["gcc", "-std=c11", "-O1", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared",
                    "-fvisibility=hidden", f"-I{src}", *map(str, sorted(src.glob("*.c"))), "-o", str(so),
                    *libs, "-lm", "-Wl,--exclude-libs,ALL", "-Wl,--no-undefined"], check=True)
    syms = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True,
                          check=True).stdout.split()
    assert {s for s in syms if s.startswith("fmi")} == declared_functions(path)


@pytest.mark.parametrize("version", [2, 3])
def test_simulate_fmu_equals_low_level_loop(plant_factory, version):
    """fmpy's simulate_fmu and a hand-written FMU2Slave / FMU3Slave loop give the same trajectory."""
    res = simulate_fmu(str(FMU2 if version == 2 else FMU3), stop_time=0.5, output_interval=1e-3,
                       start_values=FREE_CROSSING, output=OUT)
    p = plant_factory(version)
    p.init(FREE_CROSSING)
    ts, out = run(p, 0.5, 1e-3, OUT)
    assert np.allclose(res["time"], ts, atol=1e-12)
    for k, name in enumerate(OUT):
        np.testing.assert_allclose(res[name], out[:, k], rtol=0, atol=1e-12, err_msg=name)


def test_fmi2_and_fmi3_give_the_same_trajectory(plant_factory):
    a, b = plant_factory(2), plant_factory(3)
    a.init(FREE_CROSSING)
    b.init(FREE_CROSSING)
    _, oa = run(a, 0.5, 1e-3, OUT)
    _, ob = run(b, 0.5, 1e-3, OUT)
    assert np.array_equal(oa, ob)


def test_variable_communication_step(plant_factory):
    """Uneven steps land on the same trajectory as even ones (within solver tolerance)."""
    a, b = plant_factory(2), plant_factory(2)
    a.init(FREE_CROSSING)
    b.init(FREE_CROSSING)
    run(a, 0.3, 1e-3, OUT)
    t = 0.0
    for h in [1e-4, 2.9e-3, 0.047, 0.1, 0.15]:
        b.step(t, h)
        t += h
    assert t == pytest.approx(0.3, abs=1e-12)
    assert np.max(np.abs(a.get_many(OUT[:4]) - b.get_many(OUT[:4]))) < 1e-6


@pytest.mark.parametrize("version", [2, 3])
def test_state_get_set_replay(plant_factory, version):
    """Save at t1, run to t2, restore, run again: the replay is bit-identical to any other
    replay from the same state, and equals the uninterrupted run within 1e-7 rad (IDA
    restarts from the saved y, y' -- documented in plant_fmu/README.md)."""
    p = plant_factory(version)
    p.init({**FREE_CROSSING, "solver.rtol": 1e-9})
    h, t1 = 1e-3, 0.2
    n1 = int(t1 / h)
    for k in range(n1):
        p.step(k * h, h)
    fmu = p.fmu
    state = fmu.getFMUstate() if version == 2 else fmu.getFMUState()
    setter = fmu.setFMUstate if version == 2 else fmu.setFMUState

    def continue_run() -> np.ndarray:
        rows = []
        for k in range(n1, n1 + 300):
            p.set({"tau[1]": 0.01 * math.sin(k * h * 20)})
            p.step(k * h, h)
            rows.append(p.get_many(OUT))
        return np.array(rows)

    first = continue_run()
    setter(state)
    assert p.get("time") == pytest.approx(t1)
    replay1 = continue_run()
    setter(state)
    replay2 = continue_run()
    assert np.array_equal(replay1, replay2)
    assert np.max(np.abs(first[:, :4] - replay1[:, :4])) < 1e-7
    # serialize, deserialize into another, freshly initialized instance: same replay
    if version == 2:
        blob = fmu.serializeFMUstate(state)
    else:
        blob = fmu.serializeFMUState(state)
    q = plant_factory(version)
    q.init()
    st2 = q.fmu.deSerializeFMUstate(blob) if version == 2 else q.fmu.deserializeFMUState(blob)
    (q.fmu.setFMUstate if version == 2 else q.fmu.setFMUState)(st2)
    p_backup = p
    p = q
    replay3 = continue_run()
    p = p_backup
    assert np.array_equal(replay1, replay3)
    (fmu.freeFMUstate if version == 2 else fmu.freeFMUState)(state)


def test_corrupt_serialized_state_is_rejected(plant_factory):
    p = plant_factory(2)
    p.init()
    blob = bytearray(p.fmu.serializeFMUstate(p.fmu.getFMUstate()))
    with pytest.raises(Exception):
        p.fmu.deSerializeFMUstate(bytes(blob[:-8]))
    blob[0] ^= 0xFF
    with pytest.raises(Exception):
        p.fmu.deSerializeFMUstate(bytes(blob))
    assert "not a serialized state" in p.messages()
    p.step(0.0, 1e-3)  # still usable


@pytest.mark.parametrize("version", [2, 3])
def test_reset_gives_a_fresh_instance(plant_factory, version):
    p = plant_factory(version)
    p.init({**FREE_CROSSING, "payload.mp": 0.3})
    run(p, 0.1, 1e-3, OUT)
    p.fmu.reset()
    assert p.get("payload.mp") == fivebar_params.load().mp
    p.init(FREE_CROSSING)
    _, a = run(p, 0.1, 1e-3, OUT)
    fresh = plant_factory(version)
    fresh.init(FREE_CROSSING)
    _, b = run(fresh, 0.1, 1e-3, OUT)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("version", [2, 3])
def test_reals_in_one_call_equal_value_by_value(plant_factory, version):
    """A get of many Reals in one call (the model's get_reals, what the bench's 9 outputs use)
    gives the same bits as one call per value, parameters and time mixed in; an unknown value
    reference among them is still named."""
    p = plant_factory(version)
    p.init({"tau[1]": 0.3, "tau[2]": -0.2, "encoder.countsPerRev": 4096})
    for k in range(3):
        p.step(k * 1e-3, 1e-3)
    names = [n for n, t in p.types.items() if t == "Real"]
    assert "time" in names and "q[1]" in names and "geometry.l1" in names
    for subset in ([n for n in names if n != "time"], names, names[::-1]):
        one_call = p.get_many(subset)
        each = np.array([p.get(n) for n in subset])
        assert one_call.tobytes() == each.tobytes()
    with pytest.raises(Exception):
        p.fmu.getReal([p.vr["q[1]"], 9999]) if version == 2 else p.fmu.getFloat64([p.vr["q[1]"], 9999])
    assert "unknown value reference 9999" in p.messages()


def test_outputs_available_in_initialization_mode(plant_factory):
    p = plant_factory(2)
    p.set({"q0[1]": 1.9, "q0[2]": 1.25})
    p.fmu.setupExperiment()
    p.fmu.enterInitializationMode()
    assert p.get("qTrue[1]") == 1.9
    assert p.get("constraint.residual") < 1e-15
    assert p.get("kappa") > 0


def test_torque_set_during_initialization_is_used(plant_factory):
    """Outputs read in initialization mode must not freeze the initial accelerations."""
    a = plant_factory(2)
    a.fmu.setupExperiment()
    a.fmu.enterInitializationMode()
    a.get("lambda[1]")  # computes the initial state with tau = 0
    a.set({"tau[1]": 0.3, "tau[2]": -0.2})
    lam_a = a.get("lambda[1]")
    a.fmu.exitInitializationMode()
    b = plant_factory(2)
    b.set({"tau[1]": 0.3, "tau[2]": -0.2})
    b.init()
    assert lam_a == b.get("lambda[1]")
    _, oa = run(a, 0.05, 1e-3, OUT)
    _, ob = run(b, 0.05, 1e-3, OUT)
    assert np.array_equal(oa, ob)


def test_logging_categories(plant_factory):
    p = plant_factory(2, logging_on=True)
    p.init()
    p.step(0.0, 1e-3)
    cats = {c for _, c, _ in p.log}
    assert "logEvents" in cats and "initialized at t = 0" in p.messages()
    assert "logCalls" in cats and "fmi2DoStep" in p.messages()
    quiet = plant_factory(2, logging_on=True)
    quiet.fmu.setDebugLogging(True, ["logEvents"])
    quiet.fmu.setDebugLogging(False, ["logCalls"])
    n = len(quiet.log)
    quiet.init()
    assert not any(c == "logCalls" for _, c, _ in quiet.log[n:])
    assert any(c == "logEvents" for _, c, _ in quiet.log[n:])
    with pytest.raises(Exception):
        quiet.fmu.setDebugLogging(True, ["noSuchCategory"])
    assert 'unknown log category "noSuchCategory"' in quiet.messages()


# ---- bad input: an FMI error status, a message naming the variable and value, no crash ----

def _fails(p, fn, *args, expect: str) -> None:  # noqa: ANN001
    n = len(p.log)
    with pytest.raises(Exception):
        fn(*args)
    new = "\n".join(m for _, _, m in p.log[n:])
    assert expect in new, f"expected {expect!r} in log, got {new!r}"
    assert any(s >= 3 for s, _, _ in p.log[n:]), "the message must have error status"


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_torque_rejected(plant_factory, version, bad):
    p = plant_factory(version)
    p.init()
    p.set({"tau[1]": 0.1})
    _fails(p, p.set, {"tau[1]": bad}, expect=f"tau[1] = {bad}".replace("nan", "nan"))
    assert p.get("tau[1]") == 0.1, "previous value kept"
    p.step(0.0, 1e-3)
    assert math.isfinite(p.get("q[1]"))


@pytest.mark.parametrize("version", [2, 3])
def test_negative_length_rejected(plant_factory, version):
    p = plant_factory(version)
    _fails(p, p.set, {"geometry.l1": -0.09}, expect="geometry.l1 = -0.09")
    _fails(p, p.set, {"inertia.m2": -1.0}, expect="inertia.m2 = -1")
    _fails(p, p.set, {"solver.rtol": 0.0}, expect="solver.rtol = 0")
    p.init()  # defaults kept: the instance still initializes
    p.step(0.0, 1e-3)


@pytest.mark.parametrize("version", [2, 3])
def test_unreachable_q0(plant_factory, version):
    p = plant_factory(version)
    p.set({"q0[1]": math.pi, "q0[2]": 0.0})  # elbows 0.298 m apart > 2 l2
    if version == 2:
        p.fmu.setupExperiment()
        p.fmu.enterInitializationMode()
    else:
        p.fmu.enterInitializationMode()
    _fails(p, p.fmu.exitInitializationMode, expect="q0[1] = 3.14159, q0[2] = 0")
    assert "does not exist" in p.messages()
    # still usable: fix the pose and initialize
    p.set({"q0[1]": 1.8472594687358428, "q0[2]": 1.2943331848539505})
    p.fmu.exitInitializationMode()
    p.step(0.0, 1e-3)


@pytest.mark.parametrize("version", [2, 3])
def test_invalid_assembly_mode(plant_factory, version):
    p = plant_factory(version)
    for bad in (0, 2, -3):
        _fails(p, p.set, {"assemblyMode0": bad}, expect=f"assemblyMode0 = {bad}")
    assert p.get("assemblyMode0") == 1
    p.set({"assemblyMode0": -1})
    p.init()
    assert p.get("kappa") < 0


@pytest.mark.parametrize("version", [2, 3])
def test_wrong_call_sequence(plant_factory, version):
    p = plant_factory(version)
    name = f"fmi{version}DoStep"
    _fails(p, p.step, 0.0, 1e-3, expect=f"{name}: not allowed in state instantiated")
    _fails(p, p.fmu.exitInitializationMode, expect="not allowed in state instantiated")
    p.init()
    _fails(p, p.set, {"q[1]": 1.0}, expect="q[1]")
    _fails(p, p.set, {"payload.mp": 0.5}, expect="payload.mp")  # fixed parameter after init
    p.fmu.terminate()
    _fails(p, p.step, 0.0, 1e-3, expect="not allowed in state terminated")
    assert math.isfinite(p.get("kappa"))


@pytest.mark.parametrize("version", [2, 3])
def test_zero_negative_and_wrong_time_steps(plant_factory, version):
    p = plant_factory(version)
    p.init()
    _fails(p, p.step, 0.0, 0.0, expect="communicationStepSize = 0")
    _fails(p, p.step, 0.0, -1e-3, expect="communicationStepSize = -0.001")
    _fails(p, p.step, 0.0, float("nan"), expect="communicationStepSize = nan")
    _fails(p, p.step, 0.5, 1e-3, expect="currentCommunicationPoint = 0.5")
    p.step(0.0, 1e-3)  # still usable
    assert p.get("time") == pytest.approx(1e-3)


def test_wrong_guid_and_unknown_value_reference(fmu_dirs):
    from fmpy.fmi2 import FMU2Slave
    p = make_plant(fmu_dirs[2], 2)
    try:
        with pytest.raises(Exception):
            p.fmu.getReal([9999])
        assert "unknown value reference 9999" in p.messages()
        with pytest.raises(Exception):
            p.fmu.getInteger([p.vr["kappa"]])
        assert "kappa" in p.messages()
    finally:
        p.free()
    md = read_model_description(str(fmu_dirs[2]))
    bad = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(fmu_dirs[2]),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    with pytest.raises(Exception):
        bad.instantiate()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("tolerance, expect", [(1e-11, 1e-11), (1e-4, None), (None, None)])
def test_experiment_tolerance_tightens_never_loosens(plant_factory, version, tolerance, expect):
    """The importer's experiment tolerance tightens solver.rtol (logged), never loosens it:
    a tool's default 1e-4 must not cost the plant its accuracy; None = not defined."""
    p = plant_factory(version, logging_on=True)
    default = p.get("solver.rtol")
    if version == 2:
        p.fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
        p.fmu.enterInitializationMode()
    else:
        p.fmu.enterInitializationMode(tolerance=tolerance, startTime=0.0)
    p.fmu.exitInitializationMode()
    used = p.get("solver.rtol")
    assert used == (expect if expect is not None else default)
    tightened = [m for _, _, m in p.log if "tightens solver.rtol" in m]
    assert bool(tightened) == (expect is not None), p.messages()
    p.step(0.0, 1e-3)  # and it integrates at that tolerance
    assert np.isfinite(p.get("kappa"))
