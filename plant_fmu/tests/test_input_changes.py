"""Torques that change at every 1 ms communication step (a 1 kHz controller): both
integrators (solver.method 1 = IDA, 2 = Dormand-Prince, 3 = fixed-step RK4, the default) stay
within the accuracy documented in plant_fmu/README.md against a reference run at rtol 1e-11 with
the same piecewise-constant inputs, open loop (a sampled sinusoid, through Type 2 crossings) and
closed loop (a PD law on the plant's own output); the default also against an independent fine
reference (Dormand-Prince at rtol 1e-13, steps <= 0.1 ms)."""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from .conftest import FREE_CROSSING, Plant

STOP, H = 2.0, 1e-3
OUT = ["qTrue[1]", "qTrue[2]", "qd[1]", "qd[2]", "kappa", "constraint.residual"]
REFERENCE = {"solver.method": 1, "solver.rtol": 1e-11, "solver.atol": 1e-13}
FINE = {"solver.method": 2, "solver.rtol": 1e-13, "solver.atol": 1e-15, "solver.maxStep": 1e-4}
DEFAULT_METHOD = 3
# documented bounds (README "Solver"): max |q - q_ref| over the 2 s at default tolerances
BOUND = {1: 5e-5, 2: 1e-7, 3: 1e-7}

Law = Callable[[float, np.ndarray], tuple[float, float]]


def sine(t: float, _y: np.ndarray) -> tuple[float, float]:
    return 0.01 * math.sin(20.0 * t), -0.01 * math.cos(30.0 * t)


def pd(q_start: np.ndarray) -> Law:
    def law(t: float, y: np.ndarray) -> tuple[float, float]:
        ref = q_start + 0.3 * (np.sin(6.0 * t + np.arange(2)) - np.sin(np.arange(2)))
        tau = 0.5 * (ref - y[:2]) - 0.025 * y[2:4]
        return float(tau[0]), float(tau[1])
    return law


def drive(p: Plant, params: dict, law_name: str, stop: float = STOP) -> np.ndarray:
    """Master loop: the law's torque from the last outputs, held over each step."""
    p.init(params)
    y = p.get_many(OUT)
    law = sine if law_name == "sine" else pd(y[:2].copy())
    rows = [y]
    for k in range(int(round(stop / H))):
        tau = law(k * H, y)
        p.set({"tau[1]": tau[0], "tau[2]": tau[1]})
        p.step(k * H, H)
        y = p.get_many(OUT)
        rows.append(y)
    return np.array(rows)


@pytest.fixture(scope="module")
def references(fmu_dirs) -> dict[str, np.ndarray]:  # noqa: ANN001
    from .conftest import make_plant
    refs = {}
    for law in ("sine", "pd"):
        p = make_plant(fmu_dirs[2], 2)
        refs[law] = drive(p, {**FREE_CROSSING, **REFERENCE}, law)
        p.free()
    return refs


@pytest.mark.parametrize("law", ["sine", "pd"])
@pytest.mark.parametrize("method", [1, 2, 3], ids=["ida", "dopri5", "rk4"])
def test_changing_torque_within_documented_accuracy(plant_factory, references, law, method):
    p = plant_factory(2)
    params = dict(FREE_CROSSING)
    if method != DEFAULT_METHOD:
        params["solver.method"] = method  # the default must be the default: not set
    out = drive(p, params, law)
    assert p.get("solver.method") == method
    ref = references[law]
    assert ref[:, 4].min() < 0 < ref[:, 4].max(), "the run must cross a Type 2 singularity"
    err = np.max(np.abs(out[:, :2] - ref[:, :2]))
    assert err < BOUND[method], f"{law}, method {method}: joint error {err:.3g} rad"
    assert np.max(out[:, 5]) < 1e-12, "projected onto the loop closure"
    if method != 1:  # one step per communication step: the torque change costs nothing
        assert p.get("solver.nSteps") <= 1.1 * STOP / H


@pytest.fixture(scope="module")
def fine_references(fmu_dirs) -> dict[str, np.ndarray]:  # noqa: ANN001
    from .conftest import make_plant
    refs = {}
    for law in ("sine", "pd"):
        p = make_plant(fmu_dirs[2], 2)
        refs[law] = drive(p, {**FREE_CROSSING, **FINE}, law)
        p.free()
    return refs


@pytest.mark.parametrize("law", ["sine", "pd"])
def test_default_against_fine_reference(plant_factory, references, fine_references, law):
    """The default integrator against a second, independent reference (adaptive
    Dormand-Prince at rtol 1e-13 with steps <= 0.1 ms): joint error <= 1e-7 rad, and the two
    references agree far better than that (else the comparison would measure the reference)."""
    fine = fine_references[law]
    p = plant_factory(2)
    out = drive(p, dict(FREE_CROSSING), law)
    assert p.get("solver.method") == DEFAULT_METHOD
    assert np.max(np.abs(references[law][:, :2] - fine[:, :2])) < 0.3 * BOUND[DEFAULT_METHOD]
    err = np.max(np.abs(out[:, :2] - fine[:, :2]))
    assert err < BOUND[DEFAULT_METHOD], f"{law}: joint error {err:.3g} rad against the fine reference"
    print(f"{law}: default vs fine {err:.3g} rad, IDA reference vs fine "
          f"{np.max(np.abs(references[law][:, :2] - fine[:, :2])):.3g} rad")
    assert np.max(out[:, 5]) < 1e-12, "projected onto the loop closure"


def test_rk4_step_follows_the_tolerance(plant_factory, fine_references):
    """RK4 has no error estimate: its step is 1 ms x (rtol / 1e-8)^(1/4), so a 100x tighter
    rtol takes ~3.2x smaller steps (4 per 1 ms step) and is more accurate; maxStep caps it."""
    errs, steps = {}, {}
    for rtol in (1e-8, 1e-10):
        p = plant_factory(2)
        out = drive(p, {**FREE_CROSSING, "solver.rtol": rtol, "solver.atol": rtol * 1e-2}, "sine")
        errs[rtol] = np.max(np.abs(out[:, :2] - fine_references["sine"][:, :2]))
        steps[rtol] = p.get("solver.nSteps")
    assert steps[1e-8] == STOP / H and steps[1e-10] == 4 * STOP / H
    assert errs[1e-10] < 0.5 * errs[1e-8], errs
    p = plant_factory(2)
    drive(p, {**FREE_CROSSING, "solver.maxStep": 2e-4}, "sine", stop=0.1)
    assert p.get("solver.nSteps") == 5 * round(0.1 / H)


def test_accuracy_check_detects_a_wrong_model(plant_factory, references):
    """The comparison can fail: 0.5 % more payload leaves the documented bound."""
    p = plant_factory(2)
    out = drive(p, {**FREE_CROSSING, "payload.mp": 0.201}, "pd")
    assert np.max(np.abs(out[:, :2] - references["pd"][:, :2])) > BOUND[DEFAULT_METHOD]


def test_rk4_stable_with_stiff_friction(plant_factory):
    """A tiny friction.vSmooth makes the Coulomb term stiff: RK4's fixed step shrinks to its
    stability limit (not a silent blow-up) and agrees with Dormand-Prince's error-controlled run."""
    stiff = {**FREE_CROSSING, "friction.fv": 2e-3, "friction.fc": 5e-3, "friction.vSmooth": 1e-4}
    outs, steps = {}, {}
    for method in (2, 3):
        p = plant_factory(2)
        outs[method] = drive(p, {**stiff, "solver.method": method}, "pd", stop=0.05)
        steps[method] = p.get("solver.nSteps")
    assert steps[3] > 10 * 0.05 / H, "RK4 must take more, smaller steps"
    assert np.all(np.isfinite(outs[3]))
    assert np.max(np.abs(outs[3][:, :2] - outs[2][:, :2])) < 1e-7


def test_rk4_inaccurate_step_is_redone_then_fails(plant_factory):
    """RK4 has no error estimate: its loop-closure residual before the projection is the check.
    A 0.01 N.m torque passes in one step; 1e3 N.m (tauMax lifted) is redone with more steps until
    the closure holds; an absurd one (1e9 N.m) makes the step
    inaccurate at any affordable step count: doStep fails with a message naming RK4 (the
    closure check, or ERKStep's own tolerance check), never a silent garbage state."""
    p = plant_factory(2)
    p.init({**FREE_CROSSING, "drive.tauMax": 1e300})
    p.set({"tau[1]": 0.01})
    p.step(0.0, H)
    assert p.get("constraint.residualSolver") < 1e-9 and p.get("solver.nSteps") == 1
    p.set({"tau[1]": 1e3})  # 1e5 times the drive's limit: one 1 ms step is not accurate
    p.step(H, H)
    assert p.get("solver.nSteps") > 2, "redone with more steps"
    assert p.get("constraint.residualSolver") < 1e-6
    p.set({"tau[1]": 1e9})
    n = len(p.log)
    with pytest.raises(Exception):
        p.step(2 * H, H)
    text = "\n".join(m for _, _, m in p.log[n:])
    assert "RK4" in text and "failed" in text, text  # the closure check or ERKStep itself


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("method", [2, 3], ids=["dopri5", "rk4"])
def test_erk_replay_is_bit_identical(plant_factory, version, method):
    """Dormand-Prince keeps no history besides its next step size, which is in the FMU
    state, RK4 none: a replay from a restored state equals the uninterrupted run bit for bit."""
    p = plant_factory(version)
    p.init({**FREE_CROSSING, "solver.method": method})
    for k in range(200):
        p.set({"tau[1]": 0.01 * math.sin(20 * k * H)})
        p.step(k * H, H)
    fmu = p.fmu
    state = fmu.getFMUstate() if version == 2 else fmu.getFMUState()

    def cont() -> np.ndarray:
        rows = []
        for k in range(200, 400):
            p.set({"tau[1]": 0.01 * math.sin(20 * k * H)})
            p.step(k * H, H)
            rows.append(p.get_many(OUT))
        return np.array(rows)

    first = cont()
    (fmu.setFMUstate if version == 2 else fmu.setFMUState)(state)
    assert np.array_equal(first, cont())
    (fmu.freeFMUstate if version == 2 else fmu.freeFMUState)(state)


@pytest.mark.parametrize("version", [2, 3])
def test_invalid_method_rejected(plant_factory, version):
    p = plant_factory(version)
    n = len(p.log)
    with pytest.raises(Exception):
        p.set({"solver.method": 4})
    assert "solver.method = 4" in "\n".join(m for _, _, m in p.log[n:])
    assert p.get("solver.method") == DEFAULT_METHOD, "previous value kept"
    p.init()
    p.step(0.0, H)


def test_multipliers_belong_to_the_step_that_reached_the_state(plant_factory):
    """lambda is computed when read (not at every doStep), with the loads of the last step: a
    torque set after the step does not change it; equal to reading it right after the step."""
    outs = []
    for read_before_set in (True, False):
        p = plant_factory(2)
        p.init(FREE_CROSSING)
        for k in range(5):
            p.set({"tau[1]": 0.01 * (k + 1)})
            p.step(k * H, H)
        lam = p.get_many(["lambda[1]", "lambda[2]"]) if read_before_set else None
        p.set({"tau[1]": 0.5, "tau[2]": -0.5})
        after = p.get_many(["lambda[1]", "lambda[2]"])
        if lam is not None:
            assert np.array_equal(lam, after)
        outs.append(after)
    assert np.array_equal(outs[0], outs[1]) and np.all(outs[0] != 0.0)
