"""The fmpy master on a planner-independent trajectory: outputs, sensors in the loop,
FMI 2.0 vs FMI 3.0 plant, binding vs FMU controller."""
from __future__ import annotations

import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

from co_sim import fmu as fmu_mod
from co_sim import log as lg
from co_sim import scenario as sc
from co_sim.__main__ import main
from co_sim.master import CONTROLLER_FMUS, CoSimError, simulate


def line_scenario(d: Path, traj: Path, **sections: dict) -> sc.Scenario:
    raw = {"name": "line", "trajectory": {"file": str(traj)},
           "controller": {"variant": "multimodel"},
           "sensor": {"encoder_counts": 131072, "delay_steps": 1}, "simulation": {"settle_time": 0.05}}
    for k, v in sections.items():
        raw.setdefault(k, {}).update(v)
    return sc.parse(raw, str(d / "line.toml"))


def test_run_cli_writes_contract_outputs(tmp_path: Path, line_traj: Path, plant_fmu2: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text(f'name = "cli"\n[trajectory]\nfile = "{line_traj}"\n[controller]\nvariant = "multimodel"\n'
                 '[sensor]\nencoder_counts = 0\nvelocity = "plant"\n')
    out = tmp_path / "out"
    assert main(["run", str(p), "--out", str(out), "--gif"]) == 0     # the GIF on request
    header = (out / "result.csv").read_text().splitlines()[0].split(",")
    assert tuple(header[: len(lg.COLUMNS)]) == lg.COLUMNS
    s = json.loads((out / "summary.json").read_text())
    assert set(lg.SUMMARY_KEYS) <= set(s)
    assert s["trajectory"] == "line" and s["controller"] == "multimodel (binding)"
    assert s["sim_time_s"] == pytest.approx(0.35 + 0.2)
    assert s["max_constraint_residual_m"] < 1e-8
    for f in ("joint_tracking.png", "cartesian_tracking.png", "torques.png", "kappa.png", "crossing.gif"):
        assert (out / f).stat().st_size > 1000


def test_sensor_and_actuator_models_in_the_loop(tmp_path: Path, line_traj: Path, plant_fmu2: Path) -> None:
    counts = 4096
    s = line_scenario(tmp_path, line_traj, sensor={"encoder_counts": counts, "delay_steps": 2},
                      actuator={"tau_max": 0.05}, controller={"variant": "simplified"})
    L = simulate(s).log
    res = 2 * math.pi / counts
    np.testing.assert_allclose(L["q1_meas"] / res, np.round(L["q1_meas"] / res), atol=1e-6)
    assert np.max(np.abs(L["q1_meas"] - L["q1"])) <= res / 2 + 1e-12
    np.testing.assert_array_equal(L["tau1"], np.clip(L["tau1_demand"], -0.05, 0.05))
    np.testing.assert_array_equal(L["tau1_applied"][2:], L["tau1"][:-2])   # two samples of delay
    assert np.all(L["tau1_applied"][:2] == 0.0)
    assert np.array_equal(L["saturated"] != 0,
                          (np.abs(L["tau1_demand"]) > 0.05) | (np.abs(L["tau2_demand"]) > 0.05))
    assert L["saturated"].any()


def test_fmi2_and_fmi3_plants_agree(tmp_path: Path, line_traj: Path, plant_fmu2: Path,
                                    plant_fmu3: Path) -> None:
    s = line_scenario(tmp_path, line_traj)
    a = simulate(s.with_changes("plant", fmi_version=2))
    b = simulate(s.with_changes("plant", fmi_version=3))
    assert a.summary["fmi_version"] == 2 and b.summary["fmi_version"] == 3
    for c in lg.COLUMNS:
        np.testing.assert_allclose(b.log[c], a.log[c], rtol=0, atol=1e-9, err_msg=c)


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_binding_and_fmu_controller_agree(tmp_path: Path, line_traj: Path, plant_fmu2: Path,
                                          plant_fmu3: Path, fmi_version: int) -> None:
    """The FMU controller (FMI 2 with the FMI 2 plant, FMI 3 with the FMI 3 plant, given the
    trajectory by its trajectory.file parameter) = the binding controller to 1e-9."""
    fmu = CONTROLLER_FMUS[fmi_version]
    if not fmu.exists():
        pytest.fail(f"{fmu} is missing: run `make build`")
    for variant in ("multimodel", "full"):
        s = line_scenario(tmp_path, line_traj, controller={"variant": variant},
                          model_error={"inertia": 0.2, "payload": -0.15, "friction": 0.3},
                          plant={"fmi_version": fmi_version})
        a = simulate(s, implementation="binding")
        b = simulate(s, implementation="fmu")
        assert b.summary["implementation"] == "fmu" and b.summary["fmi_version"] == fmi_version
        assert b.summary["controller_fmu"] == str(fmu) and a.summary["controller_fmu"] is None
        assert np.max(np.abs(b.log["tau1_demand"])) > 1e-3  # a run that does something
        # nothing copied into the extracted FMU: its resources/trajectory.csv is the shipped one
        with zipfile.ZipFile(fmu) as z:
            shipped = z.read("resources/trajectory.csv")
        dirs = [d for (path, *_), (d, _) in fmu_mod._UNZIPPED.items() if path == str(fmu.resolve())]
        assert dirs and all((Path(d) / "resources" / "trajectory.csv").read_bytes() == shipped
                            for d in dirs)
        for c in lg.COLUMNS + ("q1_meas", "q2_meas"):
            np.testing.assert_allclose(b.log[c], a.log[c], rtol=0, atol=1e-9, err_msg=f"{variant}: {c}")


def test_missing_plant_fmu_is_named(tmp_path: Path, line_traj: Path) -> None:
    with pytest.raises(CoSimError, match="nope.fmu"):
        simulate(line_scenario(tmp_path, line_traj), plant_fmu=tmp_path / "nope.fmu")


@pytest.mark.parametrize("implementation", ["binding", "fmu"])
def test_bad_trajectory_is_named_before_stepping(tmp_path: Path, line_traj: Path, plant_fmu2: Path,
                                                 implementation: str) -> None:
    lines = line_traj.read_text().splitlines()
    row = lines[10].split(",")
    row[7] = repr(float(row[7]) + 0.01)          # q1 no longer the IGM of (x, y)
    lines[10] = ",".join(row)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(CoSimError, match=r"csv:11: column 8 \(q1\)") as e:
        simulate(line_scenario(tmp_path, bad), implementation=implementation)
    assert str(bad) in str(e.value)


def test_plant_failure_is_a_fault_and_stops(tmp_path: Path, line_traj: Path, plant_fmu2: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    """A plant step that fails (IDA gives up) ends the run with fault 101, not a crash."""
    from fmpy.fmi1 import FMICallException

    import co_sim.master as master

    real_step = master.Fmu.step
    calls = {"n": 0}

    def failing_step(self, t, h, values):  # the plant's 100th step fails as IDA would
        calls["n"] += 1
        if self.path.name == "FiveBar.fmu" and calls["n"] == 100:
            raise FMICallException(function="fmi2DoStep", status=3)
        return real_step(self, t, h, values)

    monkeypatch.setattr(master.Fmu, "step", failing_step)
    r = simulate(line_scenario(tmp_path, line_traj))
    assert len(r.log["t"]) == 100 and r.log["fault_code"][-1] == master.FAULT_PLANT
    assert not r.summary["success"] and r.summary["first_fault_code"] == master.FAULT_PLANT
    assert "fmi2DoStep" in r.summary["plant_error"]


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_reused_fmu_library_gives_the_fresh_instance_results(tmp_path: Path, line_traj: Path,
                                                             plant_fmu2: Path, plant_fmu3: Path,
                                                             fmi_version: int) -> None:
    """A run whose plant and controller FMUs come from the process's loaded libraries (the
    Monte Carlo workers' case) gives bit for bit the run of freshly loaded ones, also after a
    run with other model errors on the same libraries."""
    s = line_scenario(tmp_path, line_traj, plant={"fmi_version": fmi_version},
                      model_error={"inertia": 0.2, "payload": -0.15, "friction": 0.3})
    other = s.with_model_error(sc.ModelError(inertia=-0.3, payload=0.2, friction=-0.2))
    fmu_mod._IDLE_SLAVES.clear()  # this process loads the libraries anew
    fresh = simulate(s, implementation="fmu")
    idle = [sl for v in fmu_mod._IDLE_SLAVES.values() for sl in v]
    assert len(idle) == 2  # the plant's and the controller's, kept loaded
    simulate(other, implementation="fmu")
    reused = simulate(s, implementation="fmu")
    assert sorted(map(id, idle)) == sorted(id(sl) for v in fmu_mod._IDLE_SLAVES.values() for sl in v)
    for c in lg.COLUMNS + ("q1_meas", "q2_meas"):
        np.testing.assert_array_equal(reused.log[c], fresh.log[c], err_msg=c)
    assert not np.array_equal(simulate(other, implementation="fmu").log["tau1"], fresh.log["tau1"])
