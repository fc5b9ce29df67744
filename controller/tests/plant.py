"""A minimal fmpy driver of the plant FMU (build/fmu/FiveBar.fmu) for the controller's tests.

Kept here (not co_sim's master) so that these tests check the controller
against the plant with nothing else in between.
"""
from __future__ import annotations

import ctypes as C

import shutil
from typing import Sequence

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy import fmi2
from fmpy.fmi2 import FMU2Slave
from fmpy.logging import addLoggerProxy

from controller import binding
from fivebar_params import Params

PLANT_FMU = binding.REPO / "build" / "fmu" / "FiveBar.fmu"
OUTPUTS = ("q[1]", "q[2]", "qd[1]", "qd[2]", "phi[1]", "phi[2]", "phid[1]", "phid[2]", "ee.x",
           "ee.y", "ee.vx", "ee.vy", "kappa", "constraint.residual")
PARAMS = {"d": "geometry.d", "l1": "geometry.l1", "l2": "geometry.l2", "I1": "inertia.I1",
          "m1": "inertia.m1", "s1": "inertia.s1", "m2": "inertia.m2", "s2": "inertia.s2",
          "I2": "inertia.I2", "mp": "payload.mp", "fv": "friction.fv", "fc": "friction.fc",
          "v_smooth": "friction.vSmooth", "tau_max": "drive.tauMax", "g": "gravity.g",
          "tilt": "gravity.tilt"}


def fmi2_callbacks(messages: list[str]) -> fmi2.fmi2CallbackFunctions:
    """FMI 2 callbacks that collect the FMU's log in messages.

    fmpy's variadic-logger proxy keeps ONE process-wide pointer to the last logger
    registered: fmpy's default callbacks then point to whatever logger another test
    registered last (possibly freed: a segfault at the next message). So every instance
    registers its own logger right before instantiate and keeps it alive."""
    def log(env, name, status, category, message):
        messages.append(message.decode(errors="replace"))

    cb = fmi2.fmi2CallbackFunctions()
    cb.logger = fmi2.fmi2CallbackLoggerTYPE(log)
    cb.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
    cb.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
    addLoggerProxy(C.byref(cb))
    return cb


def fmi2_slave(md, unzip_dir, name: str, messages: list[str], t0: float = 0.0) -> FMU2Slave:
    """An FMI 2 instance of the extracted FMU, set up at t0, its log collected in messages (the
    callbacks kept alive with the instance, see fmi2_callbacks)."""
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzip_dir),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.fivebar_callbacks = fmi2_callbacks(messages)
    fmu.instantiate(callbacks=fmu.fivebar_callbacks)
    fmu.setupExperiment(startTime=t0)
    return fmu


class Plant:
    """One plant instance started at (q0, qd0) in an assembly mode."""

    def __init__(self, params: Params, q0: Sequence[float], qd0: Sequence[float], assembly: int,
                 tau_max: float | None = None, rtol: float = 1e-10, atol: float = 1e-12,
                 t0: float = 0.0):
        if not PLANT_FMU.exists():
            pytest.fail(f"plant FMU {PLANT_FMU} missing: run `make build`")
        md = read_model_description(str(PLANT_FMU))
        self._dir = extract(str(PLANT_FMU))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu = fmi2_slave(md, self._dir, "plant", self.messages, t0)
        start = {PARAMS[k]: float(getattr(params, k)) for k in PARAMS}
        if tau_max is not None:
            start["drive.tauMax"] = tau_max
        start.update({"q0[1]": q0[0], "q0[2]": q0[1], "qd0[1]": qd0[0], "qd0[2]": qd0[1],
                      "solver.rtol": rtol, "solver.atol": atol})
        self.fmu.setReal([self.vr[k] for k in start], list(start.values()))
        self.fmu.setInteger([self.vr["assemblyMode0"]], [assembly])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self._out = [self.vr[k] for k in OUTPUTS]
        self._tau = [self.vr["tau[1]"], self.vr["tau[2]"]]
        self.t = t0

    def outputs(self) -> dict[str, float]:
        return dict(zip(OUTPUTS, self.fmu.getReal(self._out)))

    def step(self, h: float, tau: Sequence[float]) -> dict[str, float]:
        self.fmu.setReal(self._tau, [float(tau[0]), float(tau[1])])
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h
        return self.outputs()

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self._dir, ignore_errors=True)


def closed_loop(params: Params, cfg: binding.Config, traj: binding.Trajectory, h: float = 1e-3,
                t_extra: float = 0.0, tau_max_plant: float | None = None,
                delay: int = 1) -> dict[str, np.ndarray]:
    """Plant + controller at period h, the torque applied `delay` samples late (0 or 1);
    returns the time series of the run."""
    rows = traj.rows()
    t0, t1 = traj.span
    a0 = 1 if rows[0, 13] > 0 else -1
    plant = Plant(params, rows[0, 7:9], rows[0, 9:11], a0, tau_max=tau_max_plant, t0=t0)
    ctrl = binding.Controller(cfg, traj)
    log: dict[str, list] = {k: [] for k in ("t", "q1", "q2", "e1", "e2", "kappa", "kappa_ref",
                                            "tau1", "tau2", "td1", "td2", "w", "fault", "ex")}
    y = plant.outputs()
    tau_prev = (0.0, 0.0)
    n = int(round((t1 - t0 + t_extra) / h))
    try:
        for k in range(n + 1):
            t = t0 + k * h
            q, qd = (y["q[1]"], y["q[2]"]), (y["qd[1]"], y["qd[2]"])
            o = ctrl.step_raw(t, q, qd)
            for key, v in (("t", t), ("q1", q[0]), ("q2", q[1]), ("e1", o.error[0]),
                           ("e2", o.error[1]), ("kappa", y["kappa"]), ("kappa_ref", o.kappa_ref),
                           ("tau1", o.tau[0]), ("tau2", o.tau[1]), ("td1", o.tau_demand[0]),
                           ("td2", o.tau_demand[1]), ("w", o.blend_weight), ("fault", o.fault),
                           ("ex", float(np.hypot(y["ee.x"] - o.x_ref, y["ee.y"] - o.y_ref)))):
                log[key].append(v)
            if o.fault or k == n:
                break
            if delay:
                y = plant.step(h, tau_prev)  # one sample of delay
                tau_prev = (o.tau[0], o.tau[1])
            else:
                y = plant.step(h, (o.tau[0], o.tau[1]))
    finally:
        plant.close()
    out = {k: np.asarray(v, dtype=float) for k, v in log.items()}
    out["fault_message"] = ctrl.fault_message  # type: ignore[assignment]
    return out


def leg1_acceleration(params: Params, p: np.ndarray, pd: np.ndarray, pdd: np.ndarray) -> np.ndarray:
    """Acceleration of C computed along leg 1 from full coordinates."""
    l1, l2 = params.l1, params.l2
    e = lambda a: np.array([np.cos(a), np.sin(a)])  # noqa: E731
    ep = lambda a: np.array([-np.sin(a), np.cos(a)])  # noqa: E731
    return (l1 * (pdd[0] * ep(p[0]) - pd[0] ** 2 * e(p[0]))
            + l2 * (pdd[2] * ep(p[2]) - pd[2] ** 2 * e(p[2])))


def record_coast(params: Params, C0: Sequence[float], Cd0: Sequence[float], duration: float,
                 h: float = 1e-3) -> np.ndarray:
    """Trajectory rows of a free coast of the plant (zero torque) from C0 with velocity Cd0.

    A free coast needs zero ideal torque, so it meets the crossing criterion by
    construction; accelerations come from the model's forward dynamics at the
    recorded states (exact, unlike differences of the samples)."""
    p0, pd0, _ = binding.state_from_cartesian(C0, Cd0, (0.0, 0.0), params)
    a0 = 1 if np.sin(p0[3] - p0[2]) > 0 else -1
    plant = Plant(params, p0[:2], pd0[:2], a0)
    rows = []
    y = plant.outputs()
    try:
        for k in range(int(round(duration / h)) + 1):
            p = np.array([y["q[1]"], y["q[2]"], y["phi[1]"], y["phi[2]"]])
            pd = np.array([y["qd[1]"], y["qd[2]"], y["phid[1]"], y["phid[2]"]])
            pdd, _ = binding.forward_dynamics(p, pd, (0.0, 0.0), params)
            Cdd = leg1_acceleration(params, p, pd, pdd)
            rows.append([k * h, y["ee.x"], y["ee.y"], y["ee.vx"], y["ee.vy"], Cdd[0], Cdd[1],
                         p[0], p[1], pd[0], pd[1], pdd[0], pdd[1], np.sin(p[3] - p[2])])
            y = plant.step(h, (0.0, 0.0))
    finally:
        plant.close()
    return np.array(rows)
