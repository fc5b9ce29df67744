"""Experiment 6's failed crossing where the joints keep tracking (a push along the
uncontrollable motion at the crossing makes the robot fall back): misreported as crossed
without the assembly-mode estimator, detected with it; the controller FMU reports the same
estimate as the library; scripted disturbances are validated."""
from __future__ import annotations

import numpy as np
import pytest

from co_sim import failed_crossings as fc
from co_sim import scenario as sc
from co_sim.log import FAULT_FAILED_CROSSING, SUMMARY_KEYS, mode_summary
from co_sim.master import simulate, tau_max

FALLS_BACK = next(c for c in fc.CASES if c.push_N and c.version == "falls back")


@pytest.fixture(scope="module")
def runs() -> dict:
    out = {}
    for est in (False, True):
        r = simulate(fc.case_scenario(FALLS_BACK, est))
        out[est] = (r.log, r.summary)
    return out


def test_without_estimator_the_failed_crossing_is_misreported(runs):
    log, sm = runs[False]
    assert fc.truth(log)["failed"] and np.sign(log["kappa"][-1]) == 1, \
        "the push must make the robot fall back into its start mode"
    assert sm["first_fault_code"] == 0, "nothing trips: the joints keep tracking"
    assert np.max(np.abs(log["q1"] - log["q1_ref"])) < 0.1
    assert log["mode_est"][-1] == -1, "the controller believes it crossed"
    assert sm["failed_crossing_detected"] is False


def test_with_estimator_the_failed_crossing_is_detected(runs):
    log, sm = runs[True]
    assert sm["failed_crossing_detected"] is True
    k = int(np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)[0])
    assert log["mode_est"][k] == np.sign(log["kappa"][k]) == 1, "the estimate is the true mode"
    assert log["mode_conf"][k] > 0.99
    # measured (experiment 6), from the estimator's own band: 23 ms with the scenario's band 0.1,
    # calibrated fit and measured applied torque (27 ms with the band at 0.15), 120 ms with the
    # library's default fit (free constant acceleration)
    assert sm["failed_crossing_latency_ms"] is not None and sm["failed_crossing_latency_ms"] <= 40.0
    # never the full model of the wrong mode: while the robot is in +1 and the reference in -1
    # the model weight is 0 (simplified model) until the stop
    wrong = (np.sign(log["kappa"][:k]) == 1) & (np.sign(log["kappa_ref"][:k]) == -1)
    assert wrong.any() and np.all(log["model_weight"][:k][wrong] == 0.0)
    assert np.all(log["tau1"][k:] == 0.0) and np.all(log["tau2"][k:] == 0.0), "reaction: stop"
    for key in SUMMARY_KEYS:
        assert key in sm


def test_the_fall_back_is_detected_within_20_ms_of_leaving_the_singularity_band(runs):
    """Issue #11's goal: within 20 ms of the true pose leaving abs(kappa) < 0.15 (experiment 6's
    band), with the estimator's band at 0.1 (the bound: the modes are told apart from ~0.1 on);
    with the estimator's band at 0.15 it was 27 ms. (0 ms: the fault at the first sample out of
    abs(kappa) < 0.15, the sequential decision having accumulated from 0.1.)"""
    log, _ = runs[True]
    ref = mode_summary(log, fc.REFERENCE_BAND)
    assert ref["failed_crossing_latency_from"] == "band exit"
    assert 0.0 <= ref["failed_crossing_latency_ms"] <= 20.0
    log15 = simulate(fc.case_scenario(FALLS_BACK, True, kappa_band=fc.REFERENCE_BAND)).log
    assert mode_summary(log15, fc.REFERENCE_BAND)["failed_crossing_latency_ms"] > 20.0, \
        "the estimator's band is what makes the difference"


def test_sequential_decision_detects_within_20_ms_of_its_own_band_without_false_alarm():
    """decision = sequential (experiment 6's scenario): the fit grows sample by sample from the
    band exit, so the push that falls back is detected within 20 ms of the true pose leaving the
    estimator's own band (the full window + confirmations: more than 20 ms); on every case of
    experiment 6 no false alarm (fault 12 while the robot is in the reference's mode) and the
    same first fault as with the window decision."""
    assert fc.case_scenario(FALLS_BACK, True).estimator["decision"] == "sequential"
    own = {d: simulate(fc.case_scenario(FALLS_BACK, True, decision=d)).summary[
        "failed_crossing_latency_ms"] for d in ("sequential", "window")}
    assert own["sequential"] is not None and own["window"] is not None
    assert own["sequential"] <= 20.0 < own["window"], own
    for case in fc.CASES:
        first = {}
        for d in ("sequential", "window"):
            r = simulate(fc.case_scenario(case, True, decision=d))
            hits = np.flatnonzero(r.log["fault_code"] == FAULT_FAILED_CROSSING)
            assert not (len(hits) and np.sign(r.log["kappa"][hits[0]]) ==
                        np.sign(r.log["kappa_ref"][hits[0]])), f"{case}, {d}: a false alarm"
            first[d] = r.summary["first_fault_code"]
        assert first["sequential"] == first["window"], (case, first)


def _hold(band: float) -> dict:
    return simulate(fc.case_scenario(FALLS_BACK, True, kappa_band=band).with_changes(
        "estimator", reaction="hold")).log


def _check_hold(log: dict) -> int:
    """The hold reaction's promise, from the plant's true kappa: the true mode kept after the
    fault, no other fault, the robot driven to the held pose and at rest there, within the drive
    limit; returns the fault step."""
    k = int(np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)[0])
    assert np.sign(log["kappa"][k]) == 1, "the robot fell back into its start mode"
    assert np.all(np.sign(log["kappa"][k:]) == 1), "held in the true mode"
    assert np.all(log["fault_code"][k:] == FAULT_FAILED_CROSSING), "no other fault while holding"
    assert np.any(log["tau1"][k:] != 0.0), "the hold reaction drives the robot"
    held = slice(-50, None)
    for i in (1, 2):
        assert np.all(log[f"q{i}_ref"][held] == log[f"q{i}_ref"][-1]), "the held pose reached"
        assert np.max(np.abs(log[f"q{i}"][held] - log[f"q{i}_ref"][held])) < 0.02, "at the held pose"
        assert np.max(np.abs(log[f"qd{i}"][held])) < 0.05, "at rest"
        limit = tau_max(fc.case_scenario(FALLS_BACK, True))
        assert np.max(np.abs(log[f"tau{i}_demand"][k:])) <= limit, "within the drive limit"
    return k


def test_hold_reaction_keeps_the_true_mode():
    """With the detection at the estimator's band 0.15 (abs(kappa) above kappa_off = 0.2 at the fault)."""
    log = _hold(fc.REFERENCE_BAND)
    assert abs(log["kappa"][_check_hold(log)]) > 0.2


def test_hold_of_an_early_detection_keeps_the_true_mode():
    """Detected with experiment 6's band 0.1 (abs(kappa) < kappa_off at the fault, the simplified
    model): holding the pose of the fault instant let the robot fall through kappa = 0 into the
    other mode; the hold goes on along the joint path to abs(kappa) >= kappa_on + ref_margin (the
    full model of the true mode) and keeps it."""
    log = _hold(fc.case_scenario(FALLS_BACK, True).estimator["kappa_band"])
    k = _check_hold(log)
    assert abs(log["kappa"][k]) < 0.2
    e = fc.case_scenario(FALLS_BACK, True)
    assert abs(log["kappa_ref"][-1]) >= e.controller["kappa_on"] + e.estimator["ref_margin"], "held off the singularity"


def test_controller_fmu_reports_the_same_estimate_as_the_library(runs):
    log_b, _ = runs[True]
    log_f = simulate(fc.case_scenario(FALLS_BACK, True), implementation="fmu").log
    for c in ("mode_est", "mode_conf", "crossing_state", "fault_code", "tau1", "tau2"):
        np.testing.assert_array_equal(log_f[c], log_b[c], err_msg=c)


def test_fmi3_controller_fmu_reports_the_crossing_state_as_the_library():
    """FMI 3: crossingState is an Enumeration, read through fmi3GetInt64 (co_sim/fmu.py); step
    for step the binding's, through more than one state (approaching, in band, decided)."""
    s = fc.case_scenario(FALLS_BACK, True).with_changes("plant", fmi_version=3)
    log_b, log_f = simulate(s).log, simulate(s, implementation="fmu").log
    for c in ("mode_est", "mode_conf", "crossing_state", "fault_code", "tau1", "tau2"):
        np.testing.assert_array_equal(log_f[c], log_b[c], err_msg=c)
    states = set(log_f["crossing_state"].astype(int).tolist())
    assert len(states) >= 3 and states <= {0, 1, 2, 3}, states


def test_passive_joint_sensor_reads_the_mode():
    """With an encoder on distal joint 1 the mode is read (certain off the singularity): the
    fall-back is caught once the reference is certain_margin past kappa = 0, within 20 ms of the
    reference's crossing, with confidence 1, and no estimator is needed."""
    s = fc.case_scenario(FALLS_BACK, False).with_changes("estimator", passive_sensor=True)
    log, sm = (r := simulate(s)).log, r.summary
    assert sm["failed_crossing_detected"] is True
    k = int(np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)[0])
    assert log["mode_est"][k] == np.sign(log["kappa"][k]) == 1 and log["mode_conf"][k] == 1.0
    assert -log["kappa_ref"][k] > s.estimator["certain_margin"]
    assert abs(log["kappa_ref"][k]) < s.estimator["kappa_band"] + s.estimator["ref_margin"], \
        "before the band rule would"
    assert sm["failed_crossing_latency_from"] == "reference crossing"
    assert sm["failed_crossing_latency_ms"] <= 20.0


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_controller_fmu_reads_the_passive_joint_sensor_as_the_library(fmi_version):
    """The FMU's passiveAngle input (passiveSensor = true) gives the binding's outputs, step by
    step: the mode read from the sensor, the failed crossing caught at the same step."""
    s = fc.case_scenario(FALLS_BACK, False).with_changes("estimator", passive_sensor=True) \
        .with_changes("plant", fmi_version=fmi_version)
    log_b, log_f = simulate(s).log, simulate(s, implementation="fmu").log
    for c in ("mode_est", "mode_conf", "crossing_state", "fault_code", "tau1", "tau2"):
        np.testing.assert_array_equal(log_f[c], log_b[c], err_msg=c)
    k = int(np.flatnonzero(log_f["fault_code"] == FAULT_FAILED_CROSSING)[0])
    assert np.all(np.abs(log_f["mode_est"][:k + 1]) == 1), "read at every step, never undecided"
    assert np.all(log_f["mode_conf"][:k + 1] == 1.0)


@pytest.mark.parametrize("table,needle", [
    ({"input": "tau[9]", "value": 1.0, "start": 0.1, "duration": 0.01}, "input = 'tau[9]'"),
    ({"input": "fext.x", "value": 1.0, "start": 0.1}, "missing key [[disturbance]] #1 duration"),
    ({"input": "fext.x", "value": 1.0, "start": 0.1, "duration": 0.01, "at": 3}, "unknown key"),
    ({"input": "fext.x", "value": 1.0, "start": 0.1, "duration": "-1 ms"}, "duration"),
])
def test_bad_disturbances_are_named(table, needle):
    raw = dict(sc.load(fc.BASE).raw)
    raw["disturbance"] = [table]
    with pytest.raises(sc.ScenarioError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        sc.parse(raw, "t.toml", base_dir=fc.SCEN_DIR)


UNDERPOWERED = [c for c in fc.CASES if c.version == "falls back" and not c.push_N and not c.loss_axis]


@pytest.mark.parametrize("case", UNDERPOWERED, ids=lambda c: c.cause)
def test_underpowered_fall_back_is_stopped_by_fault_5_before_the_reference_crosses(case):
    """Why fault 12 cannot name these: the following error trips while the reference itself is
    still in the start mode (no mode differs yet)."""
    log = simulate(fc.case_scenario(case, True)).log
    k = int(np.flatnonzero(log["fault_code"] != 0)[0])
    assert log["fault_code"][k] == 5
    assert log["kappa_ref"][k] > 0 and log["kappa"][k] > 0 and log["mode_est"][k] == 1


@pytest.mark.parametrize("sensor", [False, True], ids=["estimator", "sensor"])
@pytest.mark.parametrize("case", UNDERPOWERED, ids=lambda c: c.cause)
def test_certain_rule_names_the_fall_back_within_20_ms(case, sensor):
    """With the following-error limit out of the way, the robot that never came near kappa = 0
    is certainly in its start mode: fault 12 once the reference is certain_margin past 0."""
    s = fc.case_scenario(case, not sensor, passive_sensor=sensor,
                         following_error_max=fc.WIDE_FOLLOWING_ERROR)
    log, sm = (r := simulate(s)).log, r.summary
    assert sm["first_fault_code"] == FAULT_FAILED_CROSSING
    k = int(np.flatnonzero(log["fault_code"] != 0)[0])
    assert log["mode_est"][k] == np.sign(log["kappa"][k]) == 1 and log["mode_conf"][k] == 1.0
    assert np.min(np.abs(log["kappa"][:k + 1])) > 0.2, "never near kappa = 0"
    assert sm["failed_crossing_latency_from"] == "reference crossing"
    assert sm["failed_crossing_latency_ms"] <= 20.0


LATE = next(c for c in fc.CASES if c.loss_axis and c.version == "falls back")


def test_a_late_crossing_is_not_stopped_by_the_certain_rule():
    """Axis 1 without torque for 30 ms makes the robot lag until the reference is 0.15 past
    kappa = 0, and then it crosses: the horizon (it would reach 0 within 50 ms at its rate)
    keeps the certain rule from stopping it; without the horizon it would."""
    s = fc.case_scenario(LATE, True, following_error_max=fc.WIDE_FOLLOWING_ERROR)
    log, sm = (r := simulate(s)).log, r.summary
    assert sm["failed_crossing_detected"] is False and np.sign(log["kappa"][-1]) == -1
    r0 = simulate(s.with_changes("estimator", certain_horizon=0.0))
    assert r0.summary["failed_crossing_detected"] is True, "the horizon is what lets it cross"


@pytest.mark.parametrize("case", [c for c in fc.CASES if c.version == "barely crosses"],
                         ids=lambda c: c.cause)
def test_certain_margin_exceeds_the_lead_of_crossings_that_succeed(case):
    """On a crossing that succeeds, the reference never gets certain_margin past kappa = 0
    while the robot is still certainly in its start mode (else the rule would stop it)."""
    s = fc.case_scenario(case, False, following_error_max=fc.WIDE_FOLLOWING_ERROR)
    log = simulate(s).log
    assert np.sign(log["kappa"][-1]) == np.sign(log["kappa_ref"][-1]), "it crosses"
    assert fc.certain_lead(log, s.estimator["certain_kappa"]) < s.estimator["certain_margin"]


def test_a_torque_loss_misleads_the_command_history_not_the_measured_torque():
    """Axis 1 loses its torque for 30 ms at the crossing (the robot lags, then crosses late):
    the calibrated fit on the estimator's own delayed commands believes the commanded torque
    acted and names a failed crossing while the robot is in the reference's mode (a false
    alarm); fed the torque that reached the plant (the plant's tauApplied, applied_torque), it
    does not. (With the window decision; measured, the sequential one names no failed crossing
    here on either torque: fault 5, as the window on the measured torque.)"""
    runs = {}
    for applied in (False, True):
        s = fc.case_scenario(LATE, True, fit_extra=3, applied_torque=applied, decision="window")
        runs[applied] = (r := simulate(s)).log, r.summary
    log, sm = runs[False]
    lost = (log["tau1_applied"] == 0.0) & (log["tau1"] != 0.0)
    assert lost.sum() >= 25, "the command is not what acted for ~30 samples"
    assert sm["failed_crossing_detected"] is True
    k = int(np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)[0])
    assert np.sign(log["kappa"][k]) == np.sign(log["kappa_ref"][k]), "a false alarm"
    log, sm = runs[True]
    assert sm["failed_crossing_detected"] is False
    assert not np.any(log["fault_code"] == FAULT_FAILED_CROSSING)


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_controller_fmu_takes_the_applied_torque_as_the_library(fmi_version):
    """The FMU's tauApplied inputs (modeAppliedTorque = true) give the binding's outputs step by
    step, on the torque-loss case where the applied torque differs from the command."""
    s = fc.case_scenario(LATE, True, fit_extra=3, applied_torque=True) \
        .with_changes("plant", fmi_version=fmi_version)
    assert s.estimator["applied_torque"] is True
    log_b, log_f = simulate(s).log, simulate(s, implementation="fmu").log
    for c in ("mode_est", "mode_conf", "crossing_state", "fault_code", "tau1", "tau2"):
        np.testing.assert_array_equal(log_f[c], log_b[c], err_msg=c)
    # not the command history: the same run on the commands differs (the loss misleads it)
    log_c = simulate(s.with_changes("estimator", applied_torque=False), implementation="fmu").log
    assert not np.array_equal(log_c["fault_code"], log_f["fault_code"])


def test_controller_fmu_holds_as_the_library():
    """The hold move runs in the controller FMU as in the library (band 0.1), step for step."""
    s = fc.case_scenario(FALLS_BACK, True).with_changes("estimator", reaction="hold")
    log_b, log_f = simulate(s).log, simulate(s, implementation="fmu").log
    assert np.any(log_b["fault_code"] == FAULT_FAILED_CROSSING)
    for c in ("fault_code", "q1_ref", "q2_ref", "tau1", "tau2", "kappa"):
        np.testing.assert_array_equal(log_f[c], log_b[c], err_msg=c)
