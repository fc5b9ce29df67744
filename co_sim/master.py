"""The co-simulation master: plant FMU + sensors + controller + actuators at the control period.

At each sample t_k: measure the plant (encoder model), run the controller
(the FiveBarController FMU or the Python binding of the same C library), push
the demanded torque into the actuator delay line, saturate, and advance the
plant FMU from t_k to t_k + period with the torque that comes out.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from fmpy.fmi1 import FMICallException

import fivebar_params
from fivebar_params import Params

from . import trajectory_file
from .fmu import Fmu, FmuError
from .log import COLUMNS, EXTRA_COLUMNS, FAULT_FAILED_CROSSING, Log, summarize
from .model_error import controller_params
from .scenario import REPO_ROOT, Scenario
from .sensors import Actuator, Encoder

FMU_DIR = REPO_ROOT / "build" / "fmu"
PLANT_FMU = {2: FMU_DIR / "FiveBar.fmu", 3: FMU_DIR / "FiveBar-fmi3.fmu"}
# the controller FMU of the plant's FMI version (the same model source and variable table)
CONTROLLER_FMUS = {2: FMU_DIR / "FiveBarController.fmu", 3: FMU_DIR / "FiveBarController-fmi3.fmu"}
CONTROLLER_FMU = CONTROLLER_FMUS[2]
# tauActed: the torque that acted over the last step (after the drive's saturation and any
# scripted loss), what a drive reports as its torque actual value; fed to the controller's
# tauApplied inputs. (The plant's tauApplied, the clamp of its current input, reads the same
# here, after the step and before the next tau is set, but declares a dependency on tau.)
PLANT_OUTPUTS = ("q[1]", "q[2]", "qd[1]", "qd[2]", "ee.x", "ee.y", "kappa", "constraint.residual",
                 "phi[1]", "tauActed[1]", "tauActed[2]")
PLANT_INPUTS = ("tau[1]", "tau[2]")
FEXT_INPUTS = ("fext.x", "fext.y")  # only when a scenario scripts them
# What every controller adapter returns from step(), in this order.
STEP_FIELDS = ("tau1_demand", "tau2_demand", "q1_ref", "q2_ref", "qd1_ref", "qd2_ref",
               "x_ref", "y_ref", "kappa_ref", "model_weight", "fault_code", "mode_est",
               "mode_conf", "crossing_state")
# Robot parameter -> plant FMU parameter (plant_fmu/model/variables.toml): all are set
# explicitly from the scenario's parameter file, so the FMU's start values never matter.
PLANT_PARAMETERS = {
    "d": "geometry.d", "l1": "geometry.l1", "l2": "geometry.l2", "I1": "inertia.I1",
    "m1": "inertia.m1", "s1": "inertia.s1", "m2": "inertia.m2", "s2": "inertia.s2",
    "I2": "inertia.I2", "mp": "payload.mp", "fv": "friction.fv", "fc": "friction.fc",
    "v_smooth": "friction.vSmooth", "tau_max": "drive.tauMax", "g": "gravity.g",
    "tilt": "gravity.tilt",
}
FAULT_PLANT = 101  # co_sim's own fault code: the plant FMU failed a step (run stops)


class CoSimError(RuntimeError):
    """A run that cannot start (missing FMU or library, inconsistent inputs)."""


class ControllerAdapter(Protocol):
    name: str

    def step(self, t: float, q1: float, q2: float, qd1: float, qd2: float) -> tuple: ...

    def set_passive_angle(self, phi1: float) -> None: ...

    def set_applied_torque(self, tau1: float, tau2: float) -> None: ...

    def close(self) -> None: ...


def controller_settings(s: Scenario, params: Params | None = None) -> dict[str, Any]:
    """The controller's configuration from a scenario: variant, gains, thresholds, limit."""
    c = s.controller
    return {"variant": c["variant"], "wn": c["wn"], "zeta": c["zeta"], "kappa_on": c["kappa_on"],
            "kappa_off": c["kappa_off"], "blend": c["blend"], "ff_advance": c["ff_advance"],
            "following_error_max": c["following_error_max"],
            "tau_max": tau_max(s, params), "estimator": estimator_settings(s)}


def estimator_settings(s: Scenario) -> dict[str, Any]:
    """The scenario's [estimator], with what the estimator must know of the sensor: the
    encoder's noise (quantization res/sqrt(12) and the Gaussian noise) and the torque delay."""
    e, sen = dict(s.estimator), s.sensor
    res = 2 * math.pi / sen["encoder_counts"] if sen["encoder_counts"] > 0 else 0.0
    e["sigma_q"] = max(math.sqrt(res ** 2 / 12 + sen["noise_std"] ** 2), 1e-9)  # ideal: a floor
    e["delay_steps"] = sen["delay_steps"]
    return e


def tau_max(s: Scenario, params: Params | None = None) -> float:
    """Drive limit: the scenario's [actuator] tau_max, else the plant parameter file's."""
    t = s.actuator.get("tau_max")
    return float(t) if t is not None else (params or plant_params(s)).tau_max


def plant_params(s: Scenario) -> Params:
    return fivebar_params.load(s.plant["params"])


class BindingController:
    """The C controller through its ctypes binding (controller.binding)."""

    name = "binding"

    def __init__(self, model: Params, settings: dict[str, Any], trajectory: Path,
                 text: str | None = None) -> None:
        try:
            from controller import binding
        except ImportError as e:  # the package is part of the repository
            raise CoSimError(f"controller binding not importable: {e}") from None
        try:
            cfg = binding.Config.default(model).with_gains(settings["wn"], settings["zeta"])
            e = settings["estimator"]
            cfg = cfg.with_changes(variant=settings["variant"], kappa_on=settings["kappa_on"],
                                   kappa_off=settings["kappa_off"], blend=settings["blend"],
                                   ff_advance=settings["ff_advance"],
                                   following_error_max=settings["following_error_max"],
                                   tau_max=(settings["tau_max"],) * 2,
                                   mode_estimator=e["enabled"],
                                   mode={"window": e["window"], "sigma_q": e["sigma_q"],
                                         "decide_llr": e["decide_llr"],
                                         "kappa_band": e["kappa_band"],
                                         "delay_steps": e["delay_steps"],
                                         "fit_extra": int(e["fit_extra"]),
                                         "confirm": e["confirm"],
                                         "certain_kappa": e["certain_kappa"],
                                         "applied_torque": int(e["applied_torque"]),
                                         "decision": e["decision"]},
                                   mode_ref_margin=e["ref_margin"],
                                   mode_certain_margin=e["certain_margin"],
                                   mode_certain_horizon=e["certain_horizon"],
                                   failed_crossing_reaction=e["reaction"],
                                   passive_sensor=e["passive_sensor"])
            self.traj = _controller_trajectory(binding, trajectory, text, model, cfg.traj_tol)
            self.ctrl = binding.Controller(cfg, self.traj)
        except binding.ControllerError as e:  # bad trajectory or settings, named by the library
            raise CoSimError(f"controller (binding): {e}") from None

    def step(self, t: float, q1: float, q2: float, qd1: float, qd2: float) -> tuple:
        o = self.ctrl.step_raw(t, (q1, q2), (qd1, qd2))
        td, qr, qdr = o.tau_demand, o.q_ref, o.qd_ref
        return (td[0], td[1], qr[0], qr[1], qdr[0], qdr[1], o.x_ref, o.y_ref, o.kappa_ref,
                o.blend_weight, o.fault, o.mode_est, o.mode_conf, o.crossing_state)

    def set_passive_angle(self, phi1: float) -> None:
        """The passive-joint sensor's reading for the next step."""
        self.ctrl.set_passive_angle(phi1)

    def set_applied_torque(self, tau1: float, tau2: float) -> None:
        """The torque that acted on the plant over the last period, for the next step."""
        self.ctrl.set_applied_torque((tau1, tau2))

    def close(self) -> None:
        self.ctrl = None  # type: ignore[assignment]


# What the C trajectory check reads of the parameters (the IGM: base distance, link lengths,
# working modes; the other fields are checked with the controller's config at fbc_create).
TRAJECTORY_GEOMETRY = ("d", "l1", "l2", "working_mode")
_c_trajectories: dict[str, tuple[tuple, Any]] = {}


def _controller_trajectory(binding: Any, path: Path, text: str | None, model: Params,
                           tol: float) -> Any:
    """The C library's checked trajectory. With the file's text (trajectory_file.read_cached):
    kept per path and reused while the text, the geometry and the tolerance are unchanged
    (the C controller only reads it), so a Monte Carlo worker checks it once."""
    if text is None or "\0" in text:  # no text, or one the C string cannot carry: its own read
        return binding.Trajectory.load(path, model, tol=tol)
    key = (text, tuple(getattr(model, f) for f in TRAJECTORY_GEOMETRY), tol)
    hit = _c_trajectories.get(str(path))
    if hit is not None and hit[0] == key:
        return hit[1]
    tr = binding.Trajectory.parse(text, str(path), model, tol=tol)  # what load does after reading
    _c_trajectories.clear()  # one kept: a worker runs one trajectory at a time
    _c_trajectories[str(path)] = (key, tr)
    return tr


def make_controller(implementation: str, model: Params, settings: dict[str, Any],
                    trajectory: Path, period: float, start_time: float,
                    fmi_version: int = 2, text: str | None = None) -> ControllerAdapter:
    """The controller adapter for 'binding' or 'fmu' (the FiveBarController FMU of fmi_version);
    text: the trajectory file's text when the caller has read it (the binding reuses its check)."""
    if implementation == "binding":
        return BindingController(model, settings, trajectory, text)
    if implementation == "fmu":
        from .controller_fmu import FmuController
        return FmuController(CONTROLLER_FMUS[fmi_version], model, settings, trajectory, period,
                             start_time)
    raise CoSimError(f"[controller] implementation = {implementation!r}: must be binding or fmu")


@dataclass
class RunResult:
    log: Log
    summary: dict[str, Any]


def simulate(s: Scenario, implementation: str | None = None, plant_fmu: Path | None = None) -> RunResult:
    """Run one scenario in closed loop; returns the log and its summary (nothing written)."""
    wall0 = time.perf_counter()
    impl = implementation or s.controller["implementation"]
    params = plant_params(s)
    model = controller_params(params, s.model_error)
    traj, traj_text = trajectory_file.read_cached(s.trajectory_file)
    h = s.simulation["period"]
    t0 = traj.t_first
    n_steps = int(round((traj.t_last + s.simulation["settle_time"] - t0) / h))
    q0 = (float(traj.col("q1")[0]), float(traj.col("q2")[0]))
    qd0 = (float(traj.col("qd1")[0]), float(traj.col("qd2")[0]))
    kappa0 = float(traj.col("kappa")[0])
    if kappa0 == 0.0:
        raise CoSimError(f"{s.trajectory_file}: starts on a Type 2 singularity (kappa = 0)")
    fmu_path = Path(plant_fmu) if plant_fmu else PLANT_FMU[s.plant["fmi_version"]]
    start = {"q0[1]": q0[0], "q0[2]": q0[1], "qd0[1]": qd0[0], "qd0[2]": qd0[1],
             "assemblyMode0": 1 if kappa0 > 0 else -1,
             "encoder.countsPerRev": 0}  # quantization is the master's (same for both controllers)
    start.update({fmu_name: getattr(params, f) for f, fmu_name in PLANT_PARAMETERS.items()})
    settings = controller_settings(s, params)
    start["drive.tauMax"] = settings["tau_max"]  # the drive limit may differ from the file's
    for key, name in (("rtol", "solver.rtol"), ("atol", "solver.atol")):
        if s.plant[key] is not None:
            start[name] = s.plant[key]
    try:
        ctrl = make_controller(impl, model, settings, s.trajectory_file, h, t0,
                               s.plant["fmi_version"], traj_text)
    except FmuError as e:
        raise CoSimError(str(e)) from None
    script = Script(s.disturbances, _crossing_time(traj))
    hold = settings["estimator"]["enabled"] and settings["estimator"]["reaction"] == "hold"
    inputs = PLANT_INPUTS + (FEXT_INPUTS if script.uses_fext else ())
    try:
        plant = Fmu(fmu_path, inputs, PLANT_OUTPUTS, start, instance_name="plant",
                    start_time=t0)
    except FmuError as e:
        ctrl.close()
        raise CoSimError(str(e)) from None
    sen = s.sensor
    enc = Encoder(sen["encoder_counts"], sen["noise_std"], sen["seed"], h, sen["velocity"])
    act = Actuator(sen["delay_steps"], settings["tau_max"])
    rows: list[tuple] = []
    y = plant.outputs()
    plant_error = ""
    loop0 = time.perf_counter()
    try:
        t = t0
        for k in range(n_steps + 1):
            if k:
                t += h  # accumulated as an FMU does (t + h), so every part sees the same t
            q1, q2, qd1, qd2, x, yy, kappa, resid, phi1, ta1, ta2 = y
            m1, m2, v1, v2 = enc.measure(q1, q2, qd1, qd2)
            if settings["estimator"]["passive_sensor"]:
                ctrl.set_passive_angle(phi1)
            if settings["estimator"]["applied_torque"]:
                ctrl.set_applied_torque(ta1, ta2)
            c = ctrl.step(t, m1, m2, v1, v2)
            fault = c[10]
            # sent this sample: the clipped demand (zero on a fault, as the controller does,
            # except a failed crossing with the hold reaction, which keeps driving the robot)
            drive = not fault or (fault == FAULT_FAILED_CROSSING and hold)
            tau1, tau2, sat = act.command(c[0], c[1]) if drive else (0.0, 0.0, 0)
            a1, a2 = act.delay(tau1, tau2)  # what reaches the plant now
            scale1, scale2, fx, fy = script.at(t)
            a1, a2 = a1 * scale1, a2 * scale2  # a drive that loses torque
            rows.append((t, q1, q2, qd1, qd2, c[2], c[3], c[4], c[5], x, yy, c[6], c[7], kappa,
                         c[8], c[0], c[1], tau1, tau2, c[9], sat, fault, m1, m2, resid, a1, a2,
                         c[11], c[12], c[13], fx, fy))
            if k == n_steps:
                break
            try:
                y = plant.step(t, h, (a1, a2, fx, fy) if script.uses_fext else (a1, a2))
            except (FMICallException, FmuError) as e:
                # the plant cannot go on (solver failure): record it as a fault and stop
                last = list(rows[-1])
                last[COLUMNS.index("fault_code")] = FAULT_PLANT
                rows[-1] = tuple(last)
                plant_error = f"{e}: {plant.last_messages()}"
                break
    finally:
        loop = time.perf_counter() - loop0
        plant.free()
        ctrl.close()
    data = np.array(rows, dtype=float)
    log = {c: data[:, i] for i, c in enumerate(COLUMNS + EXTRA_COLUMNS)}
    wall = time.perf_counter() - wall0
    summary = summarize(log, controller=f"{s.controller['variant']} ({impl})",
                        trajectory=s.trajectory_name, bounds=s.bounds, wall_time_s=wall,
                        mode_band=s.estimator["kappa_band"],
                        extra=_run_extra(s, impl, fmu_path, model, settings, plant_error, wall,
                                         loop, log))
    return RunResult(log=log, summary=summary)


def _crossing_time(traj: trajectory_file.TrajectoryFile) -> float | None:
    """The planned crossing instant: the first sign change of the reference's kappa."""
    k = traj.col("kappa")
    idx = np.flatnonzero(np.sign(k[1:]) != np.sign(k[:-1]))
    return float(traj.col("t")[idx[0] + 1]) if len(idx) else None


class Script:
    """Scripted plant inputs ([[disturbance]]): at time t, the torque factors of the two drives
    and the external force at C (neutral outside every disturbance's interval)."""

    def __init__(self, disturbances: tuple, crossing_time: float | None) -> None:
        self.items = []
        for d in disturbances:
            if d.relative_to == "crossing" and crossing_time is None:
                raise CoSimError(f"[[disturbance]] {d.input}: relative_to = 'crossing' but the "
                                 f"trajectory never crosses kappa = 0")
            t0 = d.start + (crossing_time if d.relative_to == "crossing" else 0.0)
            self.items.append((d.input, d.value, t0, t0 + d.duration))
        self.uses_fext = any(i[0].startswith("fext") for i in self.items)

    def at(self, t: float) -> tuple[float, float, float, float]:
        v = {"torque_scale[1]": 1.0, "torque_scale[2]": 1.0, "fext.x": 0.0, "fext.y": 0.0}
        for name, value, a, b in self.items:
            if a <= t + 1e-12 < b:
                v[name] = value
        return v["torque_scale[1]"], v["torque_scale[2]"], v["fext.x"], v["fext.y"]


def _run_extra(s: Scenario, impl: str, fmu_path: Path, model: Params, settings: dict[str, Any],
               plant_error: str, wall: float, loop: float, log: Log) -> dict[str, Any]:
    """Summary keys of a co-simulation run beyond the log's own (what was run, how)."""
    sim = float(log["t"][-1] - log["t"][0])
    return {
        "scenario": s.name,
        "implementation": impl,
        "plant_fmu": str(fmu_path),
        "fmi_version": s.plant["fmi_version"],
        "controller_fmu": str(CONTROLLER_FMUS[s.plant["fmi_version"]]) if impl == "fmu" else None,
        "model_error": {"inertia": s.model_error.inertia, "payload": s.model_error.payload,
                        "friction": s.model_error.friction},
        "controller_settings": settings,
        "controller_model": {k: v for k, v in model.as_dict().items() if k != "working_mode"},
        "sensor": dict(s.sensor),
        "estimator": settings["estimator"],
        "disturbances": [vars(d) for d in s.disturbances],
        "period_s": s.simulation["period"],
        "plant_error": plant_error,
        "real_time_factor": sim / wall if wall > 0 else math.inf,     # whole run, set-up included
        "loop_time_s": loop,                                             # the stepping loop alone
        "loop_real_time_factor": sim / loop if loop > 0 else math.inf,
        "max_constraint_residual_m": float(np.max(log["constraint_residual"])),
    }
