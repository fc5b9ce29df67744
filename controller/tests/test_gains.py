"""Gain design of the sampled loop: margins against an independent frequency sweep."""
from __future__ import annotations

import math

import numpy as np
import pytest

from controller import gains


def sweep_margins(kp: float, kd: float, ts: float, delay: int) -> tuple[float, float, float]:
    """Phase margin (deg), crossover (rad/s), gain margin (factor) from L(e^{jwT}) on a grid."""
    w = np.linspace(1e-2, math.pi / ts * 0.999999, 400001)
    z = np.exp(1j * w * ts)
    L = (kp * ts**2 * (z + 1) / (2 * (z - 1) ** 2) + kd * ts / (z - 1)) * z ** (-delay)
    mag, ph = np.abs(L), np.unwrap(np.angle(L))
    i = np.argmax(mag < 1.0)  # first crossing of |L| = 1
    pm = 180.0 + math.degrees(ph[i])
    j = np.argmax(ph < -math.pi)  # phase crossover
    return pm, float(w[i]), float(1.0 / mag[j])


@pytest.mark.parametrize("wn,zeta,delay", [(60.0, 1.0, 1), (120.0, 0.7, 1), (60.0, 1.0, 0)])
def test_margins_match_independent_sweep(wn, zeta, delay):
    d = gains.analyse(wn, zeta, 1e-3, delay)
    assert d.kp == pytest.approx(wn * wn) and d.kd == pytest.approx(2 * zeta * wn)
    pm, wc, gm = sweep_margins(d.kp, d.kd, 1e-3, delay)
    assert d.phase_margin_deg == pytest.approx(pm, abs=0.05)
    assert d.crossover_rad_s == pytest.approx(wc, rel=1e-3)
    if delay:
        assert d.gain_margin == pytest.approx(gm, rel=1e-3)
    assert d.delay_margin_s == pytest.approx(math.radians(d.phase_margin_deg) / d.crossover_rad_s)
    assert d.stable and d.max_pole_radius < 1


def test_too_fast_loop_is_unstable_and_design_meets_margins():
    assert not gains.analyse(1500.0, 1.0, 1e-3, 1).stable
    d = gains.design(zeta=1.0, pm_min_deg=45.0, gm_min_db=6.0)
    assert d.stable and d.phase_margin_deg >= 45.0 - 1e-6 and d.gain_margin_db >= 6.0
    # slightly faster breaks the phase-margin requirement: the design is the largest wn
    assert gains.analyse(d.wn * 1.01, 1.0).phase_margin_deg < 45.0


def test_bad_gain_inputs():
    with pytest.raises(gains.GainError, match="wn = -60"):
        gains.analyse(-60.0)
    with pytest.raises(gains.GainError, match="zeta = 0"):
        gains.analyse(60.0, 0.0)
    with pytest.raises(gains.GainError, match="delay_samples = -1"):
        gains.loop_transfer(1.0, 1.0, 1e-3, -1)
