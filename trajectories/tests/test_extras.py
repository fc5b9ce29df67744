"""Round trips (several crossings), minimum time, the workspace map, and a physics check
of METHOD.md's note on the acceleration needed to cross at 0.5 m/s."""
from __future__ import annotations

import math

import numpy as np
import pytest

import trajectories
from trajectories import model
from trajectories.workspace import workspace_map

from .conftest import REPO


def test_round_trip_crosses_twice_with_criterion(cfg, params):
    """The shipped round-trip config: + -> - -> + through the default end pose."""
    c = trajectories.load_config(REPO / "trajectories" / "roundtrip.toml")
    assert c.start == c.end == cfg.start and c.via[0][1:] == cfg.end
    tr = trajectories.plan("criterion", c)
    e = tr.evaluate(np.linspace(0, tr.duration, 4001))
    k = e["kappa"][:, 0]
    assert np.sum(np.diff(np.sign(k)) != 0) == 2 and k[0] > 0 and k[-1] > 0
    assert tr.metadata["assembly_modes"] == [1, -1, 1]
    np.testing.assert_allclose(tr.cartesian(tr.duration / 2)[0][0], cfg.end, atol=1e-9)
    for cr in tr.metadata["report"]["crossings"]:
        assert abs(cr["criterion_residual"]) < 1e-8 and abs(cr["kappa"]) < 1e-12
    assert np.max(np.abs(e["tau"])) < params.tau_max


def test_naive_refuses_several_crossings(cfg):
    c = cfg.with_changes(end=cfg.start, via=((0.5, *cfg.end),), crossings=(0.25, 0.75))
    with pytest.raises(trajectories.PlanningError, match="single crossing"):
        trajectories.plan("naive", c)


def test_minimum_time_is_limited_by_torque(cfg):
    tau_max = 0.5
    c = cfg.with_changes(free_duration=True, objective="time", tau_max=tau_max)
    tr = trajectories.plan("criterion", c)
    assert tr.duration < 0.6 * cfg.duration
    peak = tr.metadata["report"]["peak_abs_tau_Nm"]
    # the limit is what stops it (active on the grid; between grid samples the dense check
    # may exceed it by the interpolation error, here < 2 %)
    assert 0.98 * tau_max < peak < 1.02 * tau_max
    assert abs(tr.metadata["report"]["crossings"][0]["criterion_residual"]) < 1e-8


def test_workspace_map_counts_the_lens_without_clearances(params, cfg):
    """No clearances: 'both modes' is the whole intersection of the two reach disks."""
    assert params.l1 == params.l2     # then each leg's reach annulus is a full disk
    c = cfg.with_changes(type1_min=0.0, elbow_gap_min=0.0)
    m = workspace_map(params, c, resolution=1e-3, kappa_margin=0.0)
    R, d = params.l1 + params.l2, params.d
    lens = 2 * R**2 * math.acos(d / (2 * R)) - d / 2 * math.sqrt(4 * R**2 - d**2)
    assert abs(m.area_both - lens) < 0.01 * lens


def test_workspace_gain_with_default_clearances(params, cfg, tmp_path):
    m = workspace_map(params, cfg, resolution=1e-3)
    assert m.mode == 1 and 0 < m.area_one < m.area_both
    # the region the crossing opens is the kappa < 0 one (plus the margin strip)
    with np.errstate(invalid="ignore"):
        neg = np.sum(m.both & (m.kappa < 0)) * 1e-6
    assert m.area_both - m.area_one >= neg
    assert m.plot(tmp_path / "ws.png").stat().st_size > 1000


def test_acceleration_needed_to_cross_at_half_a_metre_per_second(cfg, params):
    """METHOD.md: 'crossing at 0.5 m/s with distal inertia needs a nonzero normal
    acceleration'. Checked: with distal inertia, zero acceleration violates the criterion,
    but a purely tangential one can meet it (so 'nonzero acceleration', not 'normal');
    without distal inertia, zero acceleration meets it."""
    tr = trajectories.plan("criterion", cfg.with_changes(cross_speed_min=0.5))
    X, V, _, _ = (a[0] for a in tr.cartesian(tr.crossing_times[0]))
    assert np.linalg.norm(V) >= 0.5 - 1e-9
    vh = V / np.linalg.norm(V)

    def ts_wp(p, a_t: float) -> float:
        e = model.evaluate(model.build(p), X, V, a_t * vh)
        return float(e["t_s"][0] @ e["w_p"][0])

    g0, g1 = ts_wp(params, 0.0), ts_wp(params, 1.0)
    assert abs(g0) > 1e-3                          # N: zero acceleration misses the criterion
    a_t = -g0 / (g1 - g0)                          # t_s.w_p is affine in the acceleration
    assert abs(ts_wp(params, a_t)) < 1e-12 and abs(a_t) > 0.05
    bare = params.with_changes(m2=0.0, I2=0.0)
    assert abs(ts_wp(bare, 0.0)) < 1e-12
