"""The ideal-detector bound of the failed-crossing latency (co_sim/mode_detectability.py): the
sequential test against closed forms, the predictions against the plant, and the ideal
detectors on experiment 6's scenarios."""
from __future__ import annotations

import math

import numpy as np
import pytest

from co_sim import failed_crossings as fc
from co_sim import mode_detectability as md
from co_sim.master import plant_params, simulate
from co_sim.model_error import controller_params

DT = 1e-3


def _synthetic(da: float, n: int) -> tuple[np.ndarray, np.ndarray, dict[int, np.ndarray]]:
    """Mode +1 measured exactly; mode -1 predicts an extra constant acceleration da on axis 1."""
    t = DT * np.arange(n)
    truth = np.c_[0.3 + 0.2 * t, -0.1 * t]
    other = truth + np.c_[0.5 * da * t ** 2, np.zeros(n)]
    return truth, t, {1: truth, -1: other}


def _first(values: np.ndarray) -> int:
    return int(np.flatnonzero(values >= md.DECIDE_LLR)[0])


@pytest.mark.parametrize("da", [0.3, 2.0, 10.0])
def test_known_start_llr_is_the_closed_form(da):
    y, t, pred = _synthetic(da, 80)
    llr = md.llr_curve(md.rss_curve(y, pred[1], t, False), md.rss_curve(y, pred[-1], t, False))
    m = np.arange(80)
    # sum_{k<=m} (0.5 da (k dt)^2)^2 / (2 sigma^2), sum k^4 = m(m+1)(2m+1)(3m^2+3m-1)/30
    closed = (0.5 * da * DT ** 2) ** 2 * m * (m + 1) * (2 * m + 1) * (3 * m ** 2 + 3 * m - 1) / 30 \
        / (2 * md.SIGMA_Q ** 2)
    np.testing.assert_allclose(llr, closed, rtol=1e-9, atol=1e-9)
    assert md.first_decision(llr) == (_first(closed), 1)


@pytest.mark.parametrize("da", [0.3, 2.0, 10.0])
def test_free_start_llr_is_the_closed_form(da):
    """With the start angle and rate free, the part of 0.5 da t^2 a line explains is lost: what
    is left is the discrete orthogonal polynomial of degree 2, sum p2^2 = N (N^2-1) (N^2-4) / 180."""
    y, t, pred = _synthetic(da, 80)
    llr = md.llr_curve(md.rss_curve(y, pred[1], t, True), md.rss_curve(y, pred[-1], t, True))
    N = np.arange(1, 81)
    closed = (0.5 * da * DT ** 2) ** 2 * N * (N ** 2 - 1) * (N ** 2 - 4) / 180 / (2 * md.SIGMA_Q ** 2)
    np.testing.assert_allclose(llr, closed, rtol=1e-6, atol=1e-6)
    k, sign = md.first_decision(llr)
    assert sign == 1 and k == _first(closed)
    # and the decision is later than with the start known
    k_known, _ = md.first_decision(md.llr_curve(md.rss_curve(y, pred[1], t, False),
                                                md.rss_curve(y, pred[-1], t, False)))
    assert k > k_known


def test_own_variance_weakens_a_model_error_instead_of_faking_evidence():
    """Both hypotheses off by a large model error (a 50 LSB ripple on both): with sigma_q only the
    small difference between them reads as overwhelming evidence; with the fit's own variance not."""
    y, t, pred = _synthetic(0.05, 60)
    ripple = np.c_[50 * md.LSB * np.sin(2 * np.pi * t / 0.013), np.zeros(len(t))]
    bad = {a: p + ripple for a, p in pred.items()}
    rss = {a: md.rss_curve(y, bad[a], t, True) for a in (1, -1)}
    assert np.max(np.abs(md.llr_curve(rss[1], rss[-1]))) > 10 * md.DECIDE_LLR
    assert md.first_decision(md.llr_curve(rss[1], rss[-1], free=4)) == (None, 0)


FALLS_BACK = next(c for c in fc.CASES if c.push_N and c.version == "falls back")


@pytest.fixture(scope="module")
def push_run():
    s = fc.case_scenario(FALLS_BACK, True)
    log = simulate(s).log
    plant = plant_params(s)
    return log, plant, controller_params(plant, s.model_error)


def test_the_true_hypothesis_predicts_the_plant(push_run):
    """Open loop from the plant's state at the band exit under the logged applied torques, the
    true branch follows the plant FMU within a hundredth of an LSB over the horizon; the other
    branch leaves it by more than an LSB."""
    log, plant, _ = push_run
    i0 = md.band_exit(log["kappa"], fc.REFERENCE_BAND)
    y, t, q0, qd0, tau = md._window(log, i0, i0 + md.HORIZON)
    true_q = np.c_[log["q1"][i0:i0 + md.HORIZON], log["q2"][i0:i0 + md.HORIZON]]
    d = md.Dynamics(plant)
    mode = int(np.sign(log["kappa"][i0]))
    assert np.max(np.abs(d.predict(q0, qd0, tau, DT, mode) - true_q)) < 0.01 * md.LSB
    assert np.max(np.abs(d.predict(q0, qd0, tau, DT, -mode) - true_q)) > md.LSB


@pytest.fixture(scope="module")
def bound():
    return md.summary(md.run(0))


def test_ideal_detectors_decide_the_true_mode_on_every_scenario(bound):
    """The exact and the calibrated model decide, and decide right, on every experiment-6 run
    that passes through the band (failing or not), from every start; the model taken as exact
    (its error ignored) decides wrong somewhere: the model error is what sets the false alarms."""
    passes = [c for c in bound["cases"] if c["in_band"]]
    assert any(c["failed"] for c in passes) and any(not c["failed"] for c in passes)
    for c in passes:
        for sn, st in c["starts"].items():
            for name in ("oracle", "exact model", "calibrated model", md.ROBUST):
                assert st[name]["decided_right"] is True, (c["cause"], c["version"], sn, name)
    assert any(st["model taken as exact"]["decided_right"] is False
               for c in passes for st in c["starts"].values())


def test_from_the_band_exit_alone_20_ms_is_out_of_reach(bound):
    """The push that falls back: a test that starts at the band exit (today's estimator ignores
    the band) and does not know the state there cannot decide within 20 ms, even with the exact
    model; the oracle (true state) can; starting inside the band, before the exit."""
    c = next(c for c in bound["cases"] if c["failed"] and c["in_band"])
    exit_, inner = c["starts"]["band exit"], c["starts"]["abs(kappa) = 0.1"]
    assert exit_["exact model"]["decision_ms"] > 20.0
    assert exit_["oracle"]["decision_ms"] <= 20.0
    assert inner["calibrated model"]["decision_ms"] < 0.0
    assert math.isclose(exit_["start_ms"], 0.0)
