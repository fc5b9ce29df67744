"""The assembly-mode estimator (fbc_mode_*) on synthetic data from the plant FMU: both modes,
both directions, at rest, at the band edge, with encoder quantization and torque delay.

The plant runs open loop under constant torques (from rest, they push it through kappa = 0);
the estimator sees only what a robot has: the quantized encoder angles and the torque
commands, delayed as the plant received them."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from controller.binding import ControllerError, ModeEstimator
from controller.mode_limits import decision, extracted_plant, synthetic
from plant_fmu.tests.conftest import make_plant, require_fmus

H = 1e-3
BAND = 0.15


@pytest.fixture(scope="module")
def plant_dir() -> Path:
    require_fmus()
    return extracted_plant()


def check_never_wrong(r: dict) -> None:
    """A decided estimate is always the true mode (sign of the plant's kappa)."""
    decided = r["mode"] != 0
    wrong = decided & (r["mode"] != np.sign(r["kappa"]))
    assert not wrong.any(), f"wrong estimate at t = {r['t'][wrong][:5]}"


@pytest.mark.parametrize("mode0,torque,max_ms", [(1, 0.1, 30.0), (-1, 0.1, 30.0),
                                                (1, 0.02, 200.0), (-1, 0.02, 200.0)],
                         ids=["plus-to-minus-fast", "minus-to-plus-fast", "plus-to-minus-slow",
                              "minus-to-plus-slow"])
def test_crossing_is_seen_in_both_directions(plant_dir, mode0, torque, max_ms):
    """Decided right, and within max_ms of the true pose leaving the band (measured by
    python -m controller.mode_limits: 21 ms for the fast crossing = the 20-sample window, 140 ms
    for the slow one, whose dynamics tell the modes apart only from |kappa| ~ 0.47)."""
    r = synthetic(plant_dir, mode0, (torque, -torque), 0.3 if torque > 0.05 else 0.8,  # one crossing
                  fit_extra=0)
    assert np.sign(r["kappa"][0]) == mode0 and np.sign(r["kappa"][-1]) == -mode0, \
        "the scenario must cross kappa = 0"
    check_never_wrong(r)
    assert r["mode"][0] == mode0 and r["conf"][0] == 1.0, "the start mode is known"
    assert r["mode"][-1] == -mode0 and r["state"][-1] == 2, "crossed: the new mode is found"
    assert 0.5 < r["conf"][-1] <= 1.0
    d = decision(r, BAND, -mode0)
    assert d["decided"] and not d["wrong"] and d["delay_ms"] <= max_ms, d


@pytest.mark.parametrize("mode0", [1, -1], ids=["plus-to-minus", "minus-to-plus"])
def test_sequential_decision_is_right_and_earlier(plant_dir, mode0):
    """mode.decision = "sequential": the fit grows from the band exit; on the fast crossing it
    decides right, sooner than the full window (both directions); at rest it never decides."""
    at = {}
    for d in ("window", "sequential"):
        r = synthetic(plant_dir, mode0, (0.1, -0.1), 0.3, fit_extra=0, decision=d)
        check_never_wrong(r)
        assert r["mode"][-1] == -mode0 and r["state"][-1] == 2, d
        at[d] = decision(r, BAND, -mode0)
        assert at[d]["decided"] and not at[d]["wrong"], (d, at[d])
    assert at["sequential"]["delay_ms"] < at["window"]["delay_ms"], at
    r = synthetic(plant_dir, mode0, (0.0, 0.0), 0.1, decision="sequential")
    assert np.all(r["mode"] == mode0) and np.all(r["state"] == 0)


def test_at_rest_the_start_mode_is_kept(plant_dir):
    """No torque, at rest: no dynamic evidence either way, and none is needed: the mode
    cannot change without passing the band, so the start mode stays, fully confident."""
    for mode0 in (1, -1):
        r = synthetic(plant_dir, mode0, (0.0, 0.0), 0.1)
        assert np.all(r["mode"] == mode0) and np.all(r["conf"] == 1.0)
        assert np.all(r["state"] == 0), "approaching: no band passage"


def test_band_edge(plant_dir):
    """Inside |kappa| < band the estimate is undecided (0, confidence 0, state in band) once
    |kappa| has come within the certainty bound of 0; before that the start mode is certain
    and kept (the mode cannot have changed); just outside the band it is never wrong."""
    r = synthetic(plant_dir, 1, (0.02, -0.02), 0.8, fit_extra=0)
    inside = r["abs_kappa"] < BAND
    assert np.all(r["state"][inside] == 1)
    lost = int(np.flatnonzero(r["certain"] == 0)[0])
    assert r["abs_kappa"][lost] < 0.02 + 0.03 and r["abs_kappa"][lost - 1] > 0.02, \
        "certainty lost at the bound (0.02 + 3 steps of |kappa|)"
    assert np.all(np.sign(r["kappa"][:lost]) == 1), "still in the start mode while certain"
    certain_in = inside & (np.arange(len(inside)) < lost)
    assert certain_in.any() and np.all(r["mode"][certain_in] == 1) and np.all(r["conf"][certain_in] == 1.0)
    undecided = inside & (np.arange(len(inside)) >= lost)
    assert undecided.any() and np.all(r["mode"][undecided] == 0) and np.all(r["conf"][undecided] == 0.0)
    near = (np.abs(r["kappa"]) > BAND) & (np.abs(r["kappa"]) < BAND + 0.05)
    assert near.any()
    check_never_wrong(r)
    # the estimator's |kappa| is the measured one: within quantization of the true one away
    # from kappa = 0 (at 0, |kappa|(q) has a square-root corner: one count moves it by ~0.01)
    away = np.abs(r["kappa"]) > 0.05
    assert np.max(np.abs(r["abs_kappa"] - np.abs(r["kappa"]))[away]) < 2e-3


@pytest.mark.parametrize("cpr,delay", [(0, 0), (131072, 1), (131072, 2), (65536, 1)],
                         ids=["ideal-no-delay", "17bit-1", "17bit-2", "16bit-1"])
def test_quantization_and_delay(plant_dir, cpr, delay):
    r = synthetic(plant_dir, 1, (0.02, -0.02), 0.8, cpr=cpr, delay=delay, fit_extra=0)
    check_never_wrong(r)
    assert r["mode"][-1] == -1


def test_default_fit_is_never_wrong_on_constant_torque(plant_dir):
    """The default fit (a free constant acceleration per axis, fit_extra = 2, against torque
    offsets: friction, payload) cannot tell the modes apart under a constant torque in open
    loop: it stays undecided there, and is never wrong."""
    for mode0 in (1, -1):
        r = synthetic(plant_dir, mode0, (0.1, -0.1), 0.3)
        check_never_wrong(r)
        assert np.sign(r["kappa"][-1]) == -mode0


def square_wave_rss(plant_dir, delay_told: int, applied: int = 0, late: int = 0) -> float:
    """Mean fit residual of the +1 hypothesis over 200 samples of the plant (mode +1) under a
    torque changing sign every 20 ms that reaches it 3 samples late; the estimator told
    delay_told, fed the command (applied = 0) or the plant's tauApplied read after each step,
    `late` samples late (applied = 1)."""
    p = make_plant(plant_dir, 2)
    p.init({"encoder.countsPerRev": 131072})
    e = ModeEstimator(1, delay_steps=delay_told, fit_extra=0, applied_torque=applied)
    line, prev, rss = [(0.0, 0.0)] * 3, (0.0, 0.0), []
    acted = [(0.0, 0.0)] * (late + 1)  # tauApplied readings, newest last
    for k in range(200):
        t = k * H
        o = e.update(t, (p.get("q[1]"), p.get("q[2]")), acted[0] if applied else prev)
        rss.append(o.rss[0])
        prev = (0.05, -0.05) if (k // 20) % 2 == 0 else (-0.05, 0.05)
        line.append(prev)
        a = line.pop(0)
        p.set({"tau[1]": a[0], "tau[2]": a[1]})
        p.step(t, H)
        acted = acted[1:] + [(p.get("tauApplied[1]"), p.get("tauApplied[2]"))]
    p.free()
    return float(np.mean(rss[50:]))


def test_a_wrong_torque_delay_is_noticed(plant_dir):
    """The estimator's evidence depends on the torque timing: told delay 0 while the plant gets
    the command 3 samples late under a torque that changes sign every 20 ms, its fits are worse.
    (So the delay setting is not decorative.)"""
    assert square_wave_rss(plant_dir, 3) < 0.5 * square_wave_rss(plant_dir, 0)


def test_measured_applied_torque_replaces_the_delay(plant_dir):
    """mode.applied_torque = 1, fed the plant's tauApplied read after each step (the torque
    that acted over the interval ending at the next sample): the same fits as the command told
    with the right delay (3 samples here), without being told it; the command told delay 0 is
    worse. The sample the reading belongs to matters: fed one sample late, it is worse too."""
    def run(delay_told: int, applied: int, late: int = 0) -> float:
        return square_wave_rss(plant_dir, delay_told, applied, late)
    told = run(3, 0)
    assert run(0, 1) == pytest.approx(told, rel=1e-9)
    assert run(3, 1) == pytest.approx(told, rel=1e-9), "delay_steps is not applied to a reading"
    assert run(0, 1) < 0.5 * run(0, 0)
    assert run(0, 1) < 0.5 * run(0, 1, late=1)


def test_bad_settings_are_named():
    with pytest.raises(ControllerError, match="mode.window = 2"):
        ModeEstimator(1, window=2)
    with pytest.raises(ControllerError, match="mode.kappa_band = 1.5"):
        ModeEstimator(1, kappa_band=1.5)
    with pytest.raises(ControllerError, match="unknown estimator setting"):
        ModeEstimator(1, windows=20)
    with pytest.raises(ControllerError, match="mode.applied_torque = 2"):
        ModeEstimator(1, applied_torque=2)
    with pytest.raises(ControllerError, match="mode.decision = 'cusum': must be one of"):
        ModeEstimator(1, decision="cusum")
    with pytest.raises(ControllerError, match=r"mode.decision = 2: must be 0 \(window\) or 1"):
        ModeEstimator(1, decision=2)
