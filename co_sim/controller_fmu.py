"""The FiveBarController FMU (FMI 2.0 CS or FMI 3.0 CS) as a controller of the master loop.

Same C library as the binding; the scenario's trajectory is given to it by its String
parameter trajectory.file (an absolute path: the FMU resolves a relative one against the
process's current directory), nothing is copied into the extracted FMU. One doStep from t
to t + period = one control step at t with the measurement set before it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from fivebar_params import Params

from .fmu import Fmu, FmuError

INPUTS = ("q[1]", "q[2]", "qd[1]", "qd[2]", "passiveAngle", "tauApplied[1]", "tauApplied[2]")
# in the order of master.STEP_FIELDS
OUTPUTS = ("tauDemand[1]", "tauDemand[2]", "qRef[1]", "qRef[2]", "qdRef[1]", "qdRef[2]",
           "ee.xRef", "ee.yRef", "kappaRef", "blendWeight", "faultCode", "modeEstimate",
           "modeConfidence", "crossingState")
VARIANTS = {"full": 0, "simplified": 1, "multimodel": 2}
MODEL_PARAMETERS = {
    "d": "plantModel.geometry.d", "l1": "plantModel.geometry.l1", "l2": "plantModel.geometry.l2",
    "I1": "plantModel.inertia.I1", "m1": "plantModel.inertia.m1", "s1": "plantModel.inertia.s1",
    "m2": "plantModel.inertia.m2", "s2": "plantModel.inertia.s2", "I2": "plantModel.inertia.I2",
    "mp": "plantModel.payload.mp", "fv": "plantModel.friction.fv", "fc": "plantModel.friction.fc",
    "v_smooth": "plantModel.friction.vSmooth", "g": "plantModel.gravity.g",
    "tilt": "plantModel.gravity.tilt",
}


def fmu_parameters(model: Params, settings: dict[str, Any], trajectory: Path) -> dict[str, Any]:
    """Start values of the controller FMU for a model, the scenario's settings and trajectory."""
    wn, zeta = settings["wn"], settings["zeta"]
    start: dict[str, Any] = {name: getattr(model, f) for f, name in MODEL_PARAMETERS.items()}
    start["trajectory.file"] = str(Path(trajectory).resolve())
    start.update({
        "plantModel.workingMode[1]": model.working_mode[0],
        "plantModel.workingMode[2]": model.working_mode[1],
        "variant": VARIANTS[settings["variant"]], "kappaOn": settings["kappa_on"],
        "kappaOff": settings["kappa_off"], "blend": bool(settings["blend"]),
        "ffAdvance": settings["ff_advance"], "followingErrorMax": settings["following_error_max"],
    })
    e = settings.get("estimator")
    if e:
        start.update({"modeEstimator": bool(e["enabled"]), "modeWindow": int(e["window"]),
                      "modeSigmaQ": e["sigma_q"], "modeDecideLlr": e["decide_llr"],
                      "modeKappaBand": e["kappa_band"], "modeDelaySteps": int(e["delay_steps"]),
                      "modeRefMargin": e["ref_margin"], "modeConfirm": int(e["confirm"]),
                      "modeFitExtra": int(e["fit_extra"]),
                      "modeDecision": {"window": 0, "sequential": 1}[e.get("decision", "window")],
                      "modeCertainKappa": e["certain_kappa"],
                      "modeCertainMargin": e["certain_margin"],
                      "modeCertainHorizon": e["certain_horizon"],
                      "passiveSensor": bool(e.get("passive_sensor", False)),
                      "modeAppliedTorque": bool(e.get("applied_torque", False)),
                      "failedCrossingReaction": {"stop": 0, "hold": 1}[e["reaction"]]})
    for i in (1, 2):
        start.update({f"kp[{i}]": wn * wn, f"kd[{i}]": 2 * zeta * wn, f"tauMax[{i}]": settings["tau_max"]})
    return start


class FmuController:
    """Controller adapter over the FiveBarController FMU."""

    name = "fmu"

    def __init__(self, fmu: Path, model: Params, settings: dict[str, Any], trajectory: Path,
                 period: float, start_time: float) -> None:
        self.period = period
        self.phi1 = 0.0  # passiveAngle: read by the FMU only when passiveSensor is true
        self.tau_applied = (0.0, 0.0)  # tauApplied: read only when modeAppliedTorque is true
        if not Path(trajectory).is_file():
            raise FmuError(f"trajectory {trajectory} for {fmu}: does not exist")
        try:
            self.fmu = Fmu(fmu, INPUTS, OUTPUTS, fmu_parameters(model, settings, trajectory),
                           "controller", start_time=start_time)
        except FmuError as e:
            raise FmuError(f"{e} (its trajectory.file is {trajectory})") from None

    def step(self, t: float, q1: float, q2: float, qd1: float, qd2: float) -> tuple:
        return tuple(self.fmu.step(t, self.period, (q1, q2, qd1, qd2, self.phi1) + self.tau_applied))

    def set_passive_angle(self, phi1: float) -> None:
        """The passive-joint sensor's reading for the next step (the FMU's passiveAngle)."""
        self.phi1 = phi1

    def set_applied_torque(self, tau1: float, tau2: float) -> None:
        """The torque that acted on the plant over the last period (the FMU's tauApplied)."""
        self.tau_applied = (tau1, tau2)

    def close(self) -> None:
        self.fmu.free()
