"""Shared helpers for the plant FMU tests: FMU paths, a low-level FMI 2/3 runner with
captured log messages, and the reference scenarios (free and torque-driven crossings)."""
from __future__ import annotations

import ctypes
import shutil
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
FMU2 = BUILD / "fmu" / "FiveBar.fmu"
FMU3 = BUILD / "fmu" / "FiveBar-fmi3.fmu"

# free coasting through kappa = 0: default pose (C = (0, 0.12) m, kappa = 0.69) with a
# velocity along the uncontrollable direction (found by simulation; kappa changes sign)
FREE_CROSSING = {"qd0[1]": 1.0, "qd0[2]": -1.0, "friction.fv": 0.0, "friction.fc": 0.0}


def require_fmus() -> None:
    for f in (FMU2, FMU3):
        if not f.exists():
            pytest.fail(f"{f} is missing: run `make build` first")


@pytest.fixture(scope="session")
def fmu_dirs() -> Iterator[dict[int, Path]]:
    """The two FMUs, extracted once per session."""
    require_fmus()
    tmp = Path(tempfile.mkdtemp(prefix="fivebar-fmu-"))
    dirs = {2: Path(extract(str(FMU2), str(tmp / "fmi2"))),
            3: Path(extract(str(FMU3), str(tmp / "fmi3")))}
    yield dirs
    shutil.rmtree(tmp, ignore_errors=True)


@dataclass
class Plant:
    """A FiveBar instance driven by the low-level fmpy API (FMI 2 or 3), with its log."""

    version: int
    fmu: FMU2Slave | FMU3Slave
    vr: dict[str, int]
    types: dict[str, str]
    log: list[tuple[int, str, str]] = field(default_factory=list)
    _keep: list = field(default_factory=list)

    def set(self, values: dict[str, float | int | bool]) -> None:
        for name, v in values.items():
            t = self.types[name]
            if t == "Real":
                if self.version == 2:
                    self.fmu.setReal([self.vr[name]], [float(v)])
                else:
                    self.fmu.setFloat64([self.vr[name]], [float(v)])
            elif t == "Integer":
                if self.version == 2:
                    self.fmu.setInteger([self.vr[name]], [int(v)])
                else:
                    self.fmu.setInt32([self.vr[name]], [int(v)])
            else:
                self.fmu.setBoolean([self.vr[name]], [bool(v)])

    def get(self, name: str) -> float:
        t, vr = self.types[name], [self.vr[name]]
        if t == "Real":
            return (self.fmu.getReal(vr) if self.version == 2 else self.fmu.getFloat64(vr))[0]
        if t == "Integer":
            return (self.fmu.getInteger(vr) if self.version == 2 else self.fmu.getInt32(vr))[0]
        return self.fmu.getBoolean(vr)[0]

    def get_many(self, names: list[str]) -> np.ndarray:
        vrs = [self.vr[n] for n in names]
        return np.array(self.fmu.getReal(vrs) if self.version == 2 else self.fmu.getFloat64(vrs))

    def init(self, params: dict[str, float | int] | None = None, t0: float = 0.0) -> None:
        self.set(params or {})
        if self.version == 2:
            self.fmu.setupExperiment(startTime=t0)
            self.fmu.enterInitializationMode()
            self.fmu.exitInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=t0)
            self.fmu.exitInitializationMode()

    def step(self, t: float, h: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def messages(self) -> str:
        return "\n".join(m for _, _, m in self.log)

    def free(self) -> None:
        try:
            self.fmu.freeInstance()
        except Exception:  # noqa: BLE001 - already freed
            pass


def make_plant(fmu_dir: Path, version: int, name: str = "plant", logging_on: bool = False) -> Plant:
    """Instantiate one FiveBar from an extracted FMU, capturing its log messages."""
    md = read_model_description(str(fmu_dir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: {"Float64": "Real", "Int32": "Integer"}.get(v.type, v.type)
             for v in md.modelVariables}
    cls = FMU2Slave if version == 2 else FMU3Slave
    fmu = cls(guid=md.guid, unzipDirectory=str(fmu_dir),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    plant = Plant(version, fmu, vr, types)
    fmu.fmi_call_logger = None
    if version == 2:
        def logger(env, inst, status, cat, msg):  # noqa: ANN001
            plant.log.append((status, cat.decode(), msg.decode()))
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(ctypes.cdll.LoadLibrary(None).calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(ctypes.cdll.LoadLibrary(None).free)
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(cb))
        plant._keep.append(cb)
        fmu.instantiate(callbacks=cb, loggingOn=logging_on)
    else:
        def log3(env, status, cat, msg):  # noqa: ANN001
            plant.log.append((status, cat.decode(), msg.decode()))
        fmu.instantiate(loggingOn=logging_on, logMessage=log3)
    return plant


PlantFactory = Callable[..., Plant]


@pytest.fixture
def plant_factory(fmu_dirs: dict[int, Path]) -> Iterator[PlantFactory]:
    """make(version=2, **kw) -> Plant; all instances freed at the end of the test."""
    made: list[Plant] = []

    def make(version: int = 2, **kw) -> Plant:  # noqa: ANN003
        p = make_plant(fmu_dirs[version], version, **kw)
        made.append(p)
        return p

    yield make
    for p in made:
        p.free()


def run(plant: Plant, stop: float, h: float, outputs: list[str],
        tau: Callable[[float], tuple[float, float]] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Master loop: zero-order-hold torques tau(t_k) over [t_k, t_k + h]; returns t, outputs."""
    n = int(round(stop / h))
    ts = np.arange(n + 1) * h
    out = np.empty((n + 1, len(outputs)))
    out[0] = plant.get_many(outputs)
    for k in range(n):
        if tau is not None:
            plant.set(dict(zip(("tau[1]", "tau[2]"), tau(ts[k]))))
        plant.step(ts[k], ts[k + 1] - ts[k])  # the time grid of fmpy.simulate_fmu
        out[k + 1] = plant.get_many(outputs)
    return ts, out


# The smallest variable table the generator tests start from (one input, one output).
MINIMAL_TABLE = """
[model]
modelIdentifier = "Demo"
description = "demo"
[[variable]]
name = "u"
causality = "input"
unit = "N.m"
start = 0.0
description = "a torque"
[[variable]]
name = "y"
causality = "output"
unit = "rad"
"""
