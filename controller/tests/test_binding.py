"""The ctypes binding: models, errors with their messages, trajectory and controller objects."""
from __future__ import annotations

import math

import numpy as np
import pytest

from controller import binding as b
from conftest import quintic_rows


def test_models_through_the_binding(params):
    q, phi = b.igm((0.0, 0.12), params)
    C, phi2 = b.dgm(q, 1, params)
    assert np.allclose(C, (0.0, 0.12), atol=1e-14) and np.allclose(phi, phi2)
    p, pd, pdd = b.state_from_cartesian((0.0, 0.12), (0.1, -0.2), (1.0, 2.0), params)
    p2, pd2, pdd2 = b.state_from_joints(p[:2], pd[:2], pdd[:2], 1, params)
    assert np.allclose(pd, pd2) and np.allclose(pdd, pdd2)
    # forward dynamics inverts the full model
    tau = b.tau_full(p, pd, pdd, params)
    pdd3, _ = b.forward_dynamics(p, pd, tau, params)
    assert np.allclose(pdd3, pdd, rtol=1e-9, atol=1e-9)
    A, B = b.first_order(p, params)
    assert np.allclose(A @ [0.1, -0.2], B @ pd[:2], atol=1e-15)
    assert abs(np.linalg.det(A) - params.l2**2 * math.sin(p[3] - p[2])) < 1e-15
    ts = b.singular_direction(p)
    assert abs(np.linalg.norm(ts) - 1) < 1e-15
    z = b.null_vector(p, params)
    assert abs(np.linalg.norm(z) - 1) < 1e-12
    assert 0 < b.type1_clearance(p) <= 1 and b.b1b2_distance(q, params) > 0
    assert math.isfinite(b.criterion(p, pd, pdd, params))
    ts_model = b.tau_simplified(p[:2], pd[:2], pdd[:2], params)
    assert ts_model.shape == (2,) and np.all(np.isfinite(ts_model))


def test_model_errors_are_clear(params):
    with pytest.raises(b.ControllerError, match=r"IGM of C = \(1.0, 1.0\): pose does not exist"):
        b.igm((1.0, 1.0), params)
    with pytest.raises(b.ControllerError, match="mode must be"):
        b.dgm((1.8, 1.3), 0, params)
    with pytest.raises(b.ControllerError, match="non-finite"):
        b.state_from_cartesian((math.nan, 0.1), (0, 0), (0, 0), params)
    with pytest.raises(ValueError, match="expected 2 numbers"):
        b.igm((0.0,), params)


def test_config_validation(params):
    cfg = b.Config.default(params)
    assert cfg.variant == "multimodel" and cfg.kp == (3600.0, 3600.0)
    cfg.to_c()
    with pytest.raises(b.ControllerError, match=r"kp\[1\] = -1"):
        cfg.with_changes(kp=(-1.0, 3600.0)).to_c()
    with pytest.raises(b.ControllerError, match="kappa_on = 0.1"):
        cfg.with_changes(kappa_on=0.1, kappa_off=0.2).to_c()
    with pytest.raises(b.ControllerError, match="variant = 'fastest'"):
        cfg.with_changes(variant="fastest").to_c()
    with pytest.raises(b.ControllerError, match="wn = -3"):
        cfg.with_gains(-3.0)
    # the saturation follows the given parameters' drive limit
    assert b.Config.default(params.with_changes(tau_max=0.7)).tau_max == (0.7, 0.7)
    with pytest.raises(b.ControllerError, match=r"robot parameters: I1 = 0"):
        b.params_to_c(params.__class__(**{**params.as_dict(), "I1": 0.0}))
    assert cfg.with_gains(50, 0.7).kd == pytest.approx((70.0, 70.0))


def test_trajectory_errors_name_line_and_column(params, tmp_path):
    rows = quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.05)
    header = ",".join(b.TRAJ_COLUMNS)
    lines = ["# planner = test", "# crossing_time = none", header]
    lines += [",".join(repr(float(v)) for v in r) for r in rows]
    good = tmp_path / "good.csv"
    good.write_text("\n".join(lines) + "\n")
    tr = b.Trajectory.load(good, params)
    assert len(tr) == len(rows) and tr.period == pytest.approx(1e-3)
    assert tr.meta("planner") == "test" and tr.meta("nothing") is None
    assert np.array_equal(tr.rows(), rows)
    ref = tr.eval(0.0105)
    assert rows[10, 7] < ref.q[0] < rows[11, 7] or rows[11, 7] < ref.q[0] < rows[10, 7]
    bad = list(lines)
    bad[7] = bad[7].replace(",", ",x", 1)  # line 8, column 2
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(bad) + "\n")
    with pytest.raises(b.ControllerError, match=rf"{p}:8: column 2 \(x\) = 'x"):
        b.Trajectory.load(p, params)
    with pytest.raises(b.ControllerError, match="cannot open"):
        b.Trajectory.load(tmp_path / "missing.csv", params)
    with pytest.raises(b.ControllerError, match="expected \\(n, 14\\)"):
        b.Trajectory.from_array(rows[:, :5], params)
    with pytest.raises(b.ControllerError, match="<text>:2: column 2 of the header is .y., expected .x."):
        b.Trajectory.parse("# x\nt,y\n", "<text>", params)


def test_controller_faults_and_step(params):
    tr = b.Trajectory.from_array(quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.3), params)
    ctrl = b.Controller(b.Config.default(params), tr)
    r = tr.rows()[0]
    out = ctrl.step(0.0, r[7:9], r[9:11])
    assert out.fault == 0 and out.fault_message == "" and out.active_model == "full"
    assert out.kappa == pytest.approx(r[13], abs=1e-12) and out.steps == 1
    out = ctrl.step(0.001, (math.nan, r[8]), (0.0, 0.0))
    assert out.fault == 1 and "q = (nan" in out.fault_message and np.all(out.tau == 0)
    assert ctrl.fault == 1 and b.fault_name(1) == "non-finite measurement"
    out = ctrl.step(0.002, r[7:9], r[9:11])
    assert out.fault == 1  # latched
    ctrl.reset()
    assert ctrl.step(0.002, r[7:9], r[9:11]).fault == 0
    # a reference outside the configured limits is refused at creation
    with pytest.raises(b.ControllerError, match=r"reference row 1 \(t = 0\): q1 ="):
        b.Controller(b.Config.default(params).with_changes(q_max=(r[7] - 0.1, 7.0)), tr)


def test_stale_measurement_on_the_reference_speed(params):
    """A frozen encoder read with difference velocity (q held, qd = 0) while the reference moves
    trips fault 11 after stale_steps repeats (default on: 20); stale_steps = 0 turns it off."""
    cfg = b.Config.default(params)
    assert cfg.stale_steps == 20 and cfg.stale_qd_ref_min == 0.05
    with pytest.raises(b.ControllerError, match="stale_qd_ref_min = -1"):
        cfg.with_changes(stale_qd_ref_min=-1.0).to_c()
    tr = b.Trajectory.from_array(quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.3), params)
    rows = tr.rows()
    k0 = 100
    assert np.all(np.abs(rows[k0:k0 + 30, 9]) > 0.05)  # the reference moves there
    for steps in (20, 0):
        ctrl = b.Controller(cfg.with_changes(stale_steps=steps), tr)
        faults = [ctrl.step(rows[k, 0], rows[k0, 7:9], (0.0, 0.0)).fault for k in range(k0, k0 + 30)]
        if steps:
            assert faults.index(11) == 20 and b.fault_name(11) == "stale measurement"
            assert "the same in 21 readings in a row while |qd" in ctrl.step(0.0, rows[0, 7:9], (0, 0)).fault_message
        else:
            assert set(faults) == {0}


def test_applied_torque_reading(params):
    """mode.applied_torque = 1: a reading before every step (set_applied_torque), else a named
    measurement fault; a non-finite reading too."""
    tr = b.Trajectory.from_array(quintic_rows(params, (-0.02, 0.13), (0.03, 0.115), 0.3), params)
    cfg = b.Config.default(params).with_changes(mode_estimator=True, mode={"applied_torque": 1})
    assert b.Config.default(params).mode["applied_torque"] == 0
    ctrl = b.Controller(cfg, tr)
    r = tr.rows()[0]
    out = ctrl.step(0.0, r[7:9], r[9:11])
    assert out.fault == 1 and "mode.applied_torque = 1" in out.fault_message
    ctrl.reset()
    ctrl.set_applied_torque((0.0, 0.0))
    assert ctrl.step(0.0, r[7:9], r[9:11]).fault == 0
    ctrl.set_applied_torque((math.inf, 0.0))
    out = ctrl.step(0.001, r[7:9], r[9:11])
    assert out.fault == 1 and "(inf, 0)" in out.fault_message
    with pytest.raises(b.ControllerError, match="mode.applied_torque = 3"):
        cfg.with_changes(mode={"applied_torque": 3}).to_c()
