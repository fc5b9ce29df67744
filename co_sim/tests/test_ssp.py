"""The SSP of plant + controller: valid for fmpy, and its run is the co-simulation's."""
from __future__ import annotations

import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from co_sim import scenario as sc
from co_sim.controller_fmu import fmu_parameters
from co_sim.master import CONTROLLER_FMU, controller_settings, plant_params, simulate
from co_sim.model_error import controller_params
from co_sim.ssp import NS, build_ssp, run_omsimulator, run_ssp

# the plant's torque of the last step -> the controller's input for it (no feedthrough)
ACTED_LINKS = [("plant", f"tauActed[{i}]", "controller", f"tauApplied[{i}]") for i in (1, 2)]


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
    links = [(k.startElement, k.startConnector, k.endElement, k.endConnector)
             for k in ssd.system.connections]
    assert len(links) == 8 and all(k in links for k in ACTED_LINKS)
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


def _applied_torque_case(traj: Path, tmp: Path, delay_steps: int) -> tuple[sc.Scenario, dict]:
    """The co-simulation with the estimator on and fed the plant's applied torque
    (applied_torque = true), and the SSP parameters that set the controller FMU the same way
    (co_sim's own mapping, controller_fmu.fmu_parameters)."""
    s = sc.parse({"trajectory": {"file": str(traj)}, "controller": {"variant": "multimodel"},
                  "sensor": {"encoder_counts": 0, "velocity": "plant", "delay_steps": delay_steps},
                  "estimator": {"enabled": True, "applied_torque": True}},
                 str(tmp / f"applied-torque-{delay_steps}.toml"))
    params = plant_params(s)
    start = fmu_parameters(controller_params(params, s.model_error), controller_settings(s, params), traj)
    ssp_params = {f"controller.{k}": v for k, v in start.items()
                  if k.startswith("mode") or k in ("passiveSensor", "failedCrossingReaction")}
    assert ssp_params["controller.modeAppliedTorque"] is True
    return s, ssp_params


MODE_OUTPUTS = (("controller.tau[1]", "tau1"), ("controller.tau[2]", "tau2"),
                ("controller.modeEstimate", "mode_est"), ("controller.modeConfidence", "mode_conf"),
                ("controller.faultCode", "fault_code"))


def test_ssp_run_with_applied_torque_equals_cosimulation(line_traj: Path, tmp_path: Path) -> None:
    """controller.modeAppliedTorque = true in the SSP (plant.tauActed -> controller.tauApplied):
    ssp-run (Jacobi, one period of delay) gives the master's outputs with applied_torque =
    true and delay_steps = 1 (binding), estimator outputs included; the estimator decides on
    the way, so a wrong torque input would show (it does: feeding it kappa instead)."""
    s, ssp_params = _applied_torque_case(line_traj, tmp_path, delay_steps=1)
    ssp = build_ssp(tmp_path / "applied.ssp", line_traj, ssp_params)
    r, L = run_ssp(ssp), simulate(s).log
    assert set(L["mode_est"]) == {-1.0, 0.0, 1.0} and L["mode_conf"].max() > 0.9
    for ssp_name, col in MODE_OUTPUTS:
        np.testing.assert_allclose(r[ssp_name], L[col], rtol=0, atol=1e-9, err_msg=ssp_name)
    wrong = run_ssp(_rewired(ssp, tmp_path / "wrong.ssp",
                             'startConnector="tauActed[1]"', 'startConnector="kappa"'))
    assert not np.allclose(wrong["controller.modeConfidence"], L["mode_conf"], rtol=0, atol=1e-9)


def _rewired(ssp: Path, out: Path, old: str, new: str) -> Path:
    """A copy of the SSP with the text old of its .ssd replaced by new."""
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                text = data.decode()
                assert old in text, old
                data = text.replace(old, new).encode()
            dst.writestr(item, data)
    return out


def _tau_applied_wired(ssp: Path, out: Path) -> Path:
    """The SSP with the plant's tauApplied in place of its tauActed (connectors, connections)."""
    return _rewired(ssp, out, '"tauActed[', '"tauApplied[')


# ---- what OMSimulator needs, checked without it ---------------------------------------

OMS_NS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"


def _ssd_text(ssp: Path) -> str:
    return zipfile.ZipFile(ssp).read("SystemStructure.ssd").decode()


def test_ssp_carries_omsimulators_master_annotation(ssp: Path) -> None:
    """OMSimulator 2.1.3 refuses a root system without an oms: fixed-step master and matches
    the prefixes ssc: / oms: literally: the annotation is there, under those prefixes."""
    text = _ssd_text(ssp)
    root = etree.fromstring(text.encode())
    system = root.find("ssd:System", NS)
    ann = system.findall("ssd:Annotations/ssc:Annotation", NS)
    assert [a.get("type") for a in ann] == ["org.openmodelica"]
    master = ann[0].find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster",
                         {"oms": OMS_NS})
    assert master is not None and master.get("description") == "oms-ma"
    assert float(master.get("stepSize")) == 1e-3  # the controller's period
    assert system[-1].tag == f"{{{NS['ssd']}}}Annotations"  # last child, as the schema wants
    for literal in ("<ssd:Annotations>", '<ssc:Annotation type="org.openmodelica">',
                    "<oms:Annotations>", "<oms:SimulationInformation>", "<oms:FixedStepMaster "):
        assert literal in text, literal


def _loop(ssp: Path, honour_dependencies: bool, initialization: bool = False) -> list[str]:
    """An algebraic loop a dependency-aware master finds in the SSP (component.connector
    names along it), or []: connections plus each FMU's output-on-input dependencies
    (undeclared = on every input, as FMI says), of the Outputs (step mode) or of the
    InitialUnknowns (initialization mode, where OMSimulator also looks for loops)."""
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp))
    edges: dict[str, set[str]] = {}
    for k in ssd.system.connections:
        edges.setdefault(f"{k.startElement}.{k.startConnector}", set()).add(
            f"{k.endElement}.{k.endConnector}")
    with tempfile.TemporaryDirectory() as work:
        zipfile.ZipFile(ssp).extractall(work)
        for c in ssd.system.elements:
            md = read_model_description(str(Path(work) / c.source))
            inputs = [v.name for v in md.modelVariables if v.causality == "input"]
            outs = {v.name for v in md.modelVariables if v.causality == "output"}
            unknowns = md.initialUnknowns if initialization else md.outputs
            for u in (u for u in unknowns if u.variable.name in outs):
                deps = (inputs if u.dependencies is None or not honour_dependencies
                        else [d.name for d in u.dependencies])
                for d in deps:
                    edges.setdefault(f"{c.name}.{d}", set()).add(f"{c.name}.{u.variable.name}")
    state: dict[str, int] = {}  # 1 on the path, 2 done

    def visit(n: str, path: list[str]) -> list[str]:
        state[n] = 1
        for m in sorted(edges.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m] if m in path else [n, m]
            if not state.get(m):
                found = visit(m, path + [m])
                if found:
                    return found
        state[n] = 2
        return []

    for n in sorted(edges):
        if not state.get(n):
            found = visit(n, [n])
            if found:
                return found
    return []


def test_a_dependency_aware_master_sees_no_algebraic_loop(ssp: Path) -> None:
    assert _loop(ssp, honour_dependencies=True) == []
    assert _loop(ssp, honour_dependencies=True, initialization=True) == []
    # without the declared dependencies (every output on every input) the loop is there
    loop = _loop(ssp, honour_dependencies=False)
    assert "plant.tau[1]" in loop or "plant.tau[2]" in loop, loop


def test_wiring_tau_applied_instead_of_tau_acted_closes_a_loop(ssp: Path, tmp_path: Path) -> None:
    """The plant's tauApplied is the clamp of its current tau (declared): connected to the
    controller's tauApplied it closes tau -> tauApplied -> controller -> tau at one point."""
    wired = _tau_applied_wired(ssp, tmp_path / "tau-applied.ssp")
    loop = _loop(wired, honour_dependencies=True)
    assert any(n.startswith("plant.tauApplied[") for n in loop), loop


# ---- OMSimulator itself, when one is built (OMSIMULATOR=/path/to/bin/OMSimulator) ---------

@pytest.mark.skipif(not os.environ.get("OMSIMULATOR"),
                    reason="OMSIMULATOR (path of a built OMSimulator 2.1.3 executable) not set")
def test_omsimulator_runs_the_ssp_as_shipped(ssp: Path, line_traj: Path, tmp_path: Path) -> None:
    """OMSimulator's master orders plant -> controller -> plant at each point (zero delay):
    its run is the co-simulation's with delay_steps = 0; ssp-run's Jacobi scheme (one
    period of delay) differs on the way and meets it at rest."""
    oms, log = run_omsimulator(Path(os.environ["OMSIMULATOR"]), ssp, tmp_path)
    assert "Alg. loop" not in log and "0 errors" in log, log  # the dependencies are read
    jacobi = run_ssp(ssp)
    s = sc.parse({"trajectory": {"file": str(line_traj)}, "controller": {"variant": "multimodel"},
                  "sensor": {"encoder_counts": 0, "velocity": "plant", "delay_steps": 0}},
                 str(tmp_path / "zero-delay.toml"))
    L = simulate(s).log
    assert len(oms["time"]) == len(jacobi["time"]) == len(L["t"])
    np.testing.assert_allclose(oms["time"], L["t"], rtol=0, atol=1e-9)
    for name, col in (("plant.kappa", "kappa"), ("plant.q[1]", "q1"), ("controller.tau[1]", "tau1"),
                      ("controller.tau[2]", "tau2")):  # OMSimulator's CSV: 12 digits
        np.testing.assert_allclose(oms[name], L[col], rtol=0, atol=1e-9, err_msg=name)
    k_oms, k_jac = oms["plant.kappa"], jacobi["plant.kappa"]
    assert np.max(np.abs(k_oms - k_jac)) > 1e-4  # the delay shows on the way
    assert abs(k_oms[-1] - k_jac[-1]) < 1e-6     # and vanishes at rest


@pytest.mark.skipif(not os.environ.get("OMSIMULATOR"),
                    reason="OMSIMULATOR (path of a built OMSimulator 2.1.3 executable) not set")
def test_omsimulator_feeds_the_torque_that_acted(line_traj: Path, tmp_path: Path) -> None:
    """modeAppliedTorque = true: with plant.tauActed -> controller.tauApplied OMSimulator finds
    no loop and its run is the co-simulation's with delay_steps = 0 and applied_torque = true
    (the controller at t reads the torque of [t - h, t]); wired from the plant's tauApplied
    (feedthrough), it reports the loop, solves it and the controller reads the command of the
    same point instead: other outputs."""
    s, ssp_params = _applied_torque_case(line_traj, tmp_path, delay_steps=0)
    ssp = build_ssp(tmp_path / "applied.ssp", line_traj, ssp_params)
    exe = Path(os.environ["OMSIMULATOR"])
    oms, log = run_omsimulator(exe, ssp, tmp_path / "acted")
    assert "Alg. loop" not in log and "0 errors" in log, log
    L = simulate(s).log
    assert len(oms["time"]) == len(L["t"]) and set(L["mode_est"]) == {-1.0, 0.0, 1.0}
    for name, col in MODE_OUTPUTS:
        np.testing.assert_allclose(oms[name], L[col], rtol=0, atol=1e-9, err_msg=name)
    looped, log = run_omsimulator(exe, _tau_applied_wired(ssp, tmp_path / "applied-loop.ssp"),
                                  tmp_path / "applied")
    assert "Alg. loop" in log, log
    assert not np.allclose(looped["controller.modeConfidence"], L["mode_conf"], rtol=0, atol=1e-9)
