"""One parameter file, every consumer: the robot's reference set in fivebar_params/fivebar.toml
must reach the plant FMUs' start values, the controller FMU's model parameters, the C
libraries' compiled defaults and the planner's trajectory metadata unchanged (ARCHITECTURE.md:
"typed once"). A value typed twice anywhere drifts; this catches it."""
from __future__ import annotations

import json
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest

import fivebar_params

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build"

# Params attribute -> FMU variable name (plant); the controller FMU prefixes "plantModel."
# (its model of the plant; not "model.", a Modelica keyword).
FMU_NAMES = {
    "d": "geometry.d", "l1": "geometry.l1", "l2": "geometry.l2",
    "I1": "inertia.I1", "m1": "inertia.m1", "s1": "inertia.s1", "m2": "inertia.m2",
    "s2": "inertia.s2", "I2": "inertia.I2", "mp": "payload.mp",
    "fv": "friction.fv", "fc": "friction.fc", "v_smooth": "friction.vSmooth",
    "g": "gravity.g", "tilt": "gravity.tilt",
}


def fmu_starts(fmu: Path) -> dict[str, float]:
    if not fmu.exists():
        pytest.fail(f"{fmu} is missing: run `make build` first")
    with zipfile.ZipFile(fmu) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    starts: dict[str, float] = {}
    for v in root.iter():
        name = v.get("name")
        if name is None:
            continue
        # FMI 2: <ScalarVariable name><Real start/></ScalarVariable>; FMI 3: <Float64 name start/>
        start = v.get("start")
        if start is None:
            for child in v:
                if child.get("start") is not None:
                    start = child.get("start")
        if start is not None:
            try:
                starts[name] = float(start)
            except ValueError:
                pass
    return starts


REFERENCE = fivebar_params.load()


@pytest.mark.parametrize("fmu", ["FiveBar.fmu", "FiveBar-fmi3.fmu"])
def test_plant_fmu_starts_are_the_parameter_file(fmu: str):
    starts = fmu_starts(BUILD / "fmu" / fmu)
    for attr, name in FMU_NAMES.items():
        assert starts[name] == getattr(REFERENCE, attr), f"{fmu}: {name}"
    assert starts["drive.tauMax"] == REFERENCE.tau_max


def test_controller_fmu_model_starts_are_the_parameter_file():
    starts = fmu_starts(BUILD / "fmu" / "FiveBarController.fmu")
    for attr, name in FMU_NAMES.items():
        assert starts["plantModel." + name] == getattr(REFERENCE, attr), f"plantModel.{name}"
    assert (starts["plantModel.workingMode[1]"], starts["plantModel.workingMode[2]"]) \
        == REFERENCE.working_mode


def test_compiled_c_defaults_are_the_parameter_file():
    from controller import binding

    fn = binding.lib().fb_params_default
    fn.restype = binding.FbParams
    assert binding.params_from_c(fn()) == REFERENCE


@pytest.mark.parametrize("variant", ["naive", "criterion", "robust"])
def test_planned_trajectories_record_the_parameter_file(variant: str):
    path = BUILD / "trajectories" / f"{variant}.csv"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `make trajectories-default` first")
    meta = {}
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        key, _, value = line[1:].partition(":")
        meta[key.strip()] = value.strip()
    recorded = json.loads(meta["robot_params"])
    for attr in FMU_NAMES:
        assert recorded[attr] == getattr(REFERENCE, attr), f"{variant}.csv: {attr}"
    assert tuple(json.loads(meta["working_mode"])) == REFERENCE.working_mode
