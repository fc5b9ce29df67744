"""Log contract (CSV round trip, summary logic, plots on any CSV) and the sensor/actuator models."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from co_sim import log as lg
from co_sim.__main__ import main
from co_sim.sensors import Actuator, Encoder

BOUNDS = {"max_tracking_error_mm": 2.0, "final_error_mm": 0.5}


def synthetic_log(n: int = 200, err_m: float = 0.0, demand: float = 0.5,
                  cross: bool = True) -> lg.Log:
    """A log of C moving straight down through kappa = 0, with a given offset error."""
    t = np.linspace(0.0, 0.4, n)
    s = t / t[-1]
    kref = 0.5 - s if cross else 0.5 - 0.4 * s
    L: lg.Log = {c: np.zeros(n) for c in lg.COLUMNS}
    L.update(t=t, x_ref=np.zeros(n), y_ref=0.12 - 0.08 * s, kappa_ref=kref, kappa=kref.copy(),
             q1=1.8 + 0.3 * s, q2=1.3 - 0.3 * s, model_weight=np.ones(n))
    L["q1_ref"], L["q2_ref"] = L["q1"].copy(), L["q2"].copy()
    L["x"] = L["x_ref"] + err_m
    L["y"] = L["y_ref"].copy()
    L["tau1_demand"] = demand * np.sin(2 * np.pi * s)
    L["tau2_demand"] = -L["tau1_demand"]
    L["tau1"], L["tau2"] = np.clip(L["tau1_demand"], -1.5, 1.5), np.clip(L["tau2_demand"], -1.5, 1.5)
    L["saturated"] = (np.abs(L["tau1_demand"]) > 1.5).astype(float)
    L["model_weight"][np.abs(kref) < 0.2] = 0.0
    return L


def summ(L: lg.Log) -> dict:
    return lg.summarize(L, controller="c", trajectory="tr", bounds=BOUNDS, wall_time_s=1.0)


def test_csv_round_trip_keeps_contract_columns(tmp_path: Path) -> None:
    L = synthetic_log()
    L["extra_col"] = np.arange(len(L["t"]), dtype=float)
    lg.write_csv(tmp_path / "r.csv", L)
    header = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert header == ",".join(lg.COLUMNS) + ",extra_col"
    R = lg.read_csv(tmp_path / "r.csv")
    for c in L:
        np.testing.assert_array_equal(R[c], L[c])  # repr() of doubles round-trips exactly


def test_read_rejects_wrong_header(tmp_path: Path) -> None:
    (tmp_path / "b.csv").write_text("t,q2,q1\n0,1,2\n")
    with pytest.raises(lg.LogError, match="header must start with"):
        lg.read_csv(tmp_path / "b.csv")
    L = synthetic_log()
    del L["kappa_ref"]
    with pytest.raises(lg.LogError, match="kappa_ref"):
        lg.write_csv(tmp_path / "c.csv", L)


def test_summary_success_and_each_way_to_fail() -> None:
    s = summ(synthetic_log())
    assert set(lg.SUMMARY_KEYS) <= set(s)
    assert s["crossed"] and s["success"]
    assert s["max_abs_torque_Nm"] == pytest.approx(0.5, rel=1e-3)
    assert s["saturated_fraction"] == 0.0 and s["kappa_crossings"] == 1
    assert s["sim_time_s"] == pytest.approx(0.4)
    assert 0 < s["simplified_model_fraction"] < 1

    far = summ(synthetic_log(err_m=3e-3))                       # tracking bound
    assert far["crossed"] and not far["success"]
    assert far["max_tracking_error_mm"] == pytest.approx(3.0)
    sat = summ(synthetic_log(demand=5.0))                       # saturation
    assert sat["crossed"] and not sat["success"] and sat["saturated_fraction"] > 0
    assert sat["max_abs_torque_Nm"] == pytest.approx(5.0, rel=1e-3)
    assert sat["max_abs_torque_applied_Nm"] == pytest.approx(1.5)
    L = synthetic_log()
    L["kappa"] = np.abs(L["kappa"]) + 0.01                      # stayed in the first mode
    stuck = summ(L)
    assert not stuck["crossed"] and not stuck["success"] and stuck["kappa_crossings"] == 0
    L = synthetic_log()
    L["fault_code"][150:] = 5                                   # a supervisor fault
    f = summ(L)
    assert not f["success"] and f["first_fault_code"] == 5
    no_plan = summ(synthetic_log(cross=False))                  # nothing planned to cross
    assert not no_plan["crossed"]


def test_summary_non_finite_demand_is_null_and_fails() -> None:
    L = synthetic_log()
    L["tau1_demand"][10] = math.inf
    s = summ(L)
    assert s["max_abs_torque_Nm"] is None and not s["success"]
    json.dumps(s, allow_nan=False)


def test_plot_cli_on_any_log(tmp_path: Path) -> None:
    """The bench runtime's log is plotted by the same code: only the contract columns."""
    lg.write_csv(tmp_path / "bench.csv", synthetic_log(demand=5.0))
    with open(tmp_path / "bench.csv", "a") as f:      # a whole bench log ends with its trailer
        f.write("# result completed fault_code=0 fault=none\n")
    out = tmp_path / "plots"
    assert main(["plot", str(tmp_path / "bench.csv"), "--out", str(out), "--controller", "bench"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["controller"] == "bench" and s["saturated_fraction"] > 0 and not s["success"]
    for f in ("joint_tracking.png", "cartesian_tracking.png", "torques.png", "kappa.png", "crossing.gif"):
        assert (out / f).stat().st_size > 1000, f
    from PIL import Image
    with Image.open(out / "crossing.gif") as im:
        assert im.n_frames > 10


def test_encoder_quantization_and_difference_velocity() -> None:
    enc = Encoder(counts_per_rev=1024, noise_std=0.0, seed=0, period=1e-3, velocity="difference")
    res = 2 * math.pi / 1024
    m = enc.measure(0.1234, -0.5, 7.0, 8.0)
    assert m[0] / res == pytest.approx(round(m[0] / res), abs=1e-9)
    assert abs(m[0] - 0.1234) <= res / 2 and abs(m[1] + 0.5) <= res / 2
    assert m[2:] == (7.0, 8.0)                   # first sample: the known initial rate
    m2 = enc.measure(0.1234 + 10 * res, -0.5, 0.0, 0.0)
    assert m2[2] == pytest.approx(10 * res / 1e-3) and m2[3] == 0.0
    ideal = Encoder(0, 0.0, 0, 1e-3, "plant")
    assert ideal.measure(0.1234, -0.5, 7.0, 8.0) == (0.1234, -0.5, 7.0, 8.0)


def test_encoder_noise_is_reproducible_with_seed() -> None:
    a = [Encoder(0, 1e-3, 42, 1e-3, "plant").measure(0.0, 0.0, 0.0, 0.0) for _ in range(2)]
    b = Encoder(0, 1e-3, 43, 1e-3, "plant").measure(0.0, 0.0, 0.0, 0.0)
    assert a[0] == a[1] and a[0] != b and a[0][0] != 0.0
    with pytest.raises(ValueError, match="velocity"):
        Encoder(0, 0.0, 0, 1e-3, "estimated")


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_actuator_saturation_and_delay(delay: int) -> None:
    act = Actuator(delay, tau_max=1.5)
    demands = [(0.1 * k, -2.0 if k == 2 else 0.0) for k in range(1, 7)]
    sent = [act.command(*d) for d in demands]
    for (d1, d2), (c1, c2, sat) in zip(demands, sent):
        assert c1 == pytest.approx(d1) and c2 == (-1.5 if d2 == -2.0 else 0.0)
        assert sat == (1 if d2 == -2.0 else 0)
    applied = [act.delay(c1, c2) for c1, c2, _ in sent]
    for k, a in enumerate(applied):
        assert a == (sent[k - delay][:2] if k >= delay else (0.0, 0.0))


def test_trajectory_file_errors_name_the_line(tmp_path: Path) -> None:
    from co_sim.trajectory_file import COLUMNS, TrajectoryFileError, read

    head = "# variant = test\n" + ",".join(COLUMNS) + "\n"
    at_rest = {"xd", "yd", "xdd", "ydd", "qd1", "qd2", "qdd1", "qdd2"}   # hand-written: ends at rest
    row = lambda t: ",".join([str(t)] + ["0" if c in at_rest else "0.5" for c in COLUMNS[1:]]) + "\n"  # noqa: E731
    p = tmp_path / "t.csv"
    p.write_text(head + row(0.0) + row(0.001))
    tr = read(p)
    assert tr.data.shape == (2, len(COLUMNS)) and tr.meta["variant"] == "test" and tr.t_last == 0.001
    for text, match in ((head.replace("kappa", "k"), r"t.csv:2: header"),
                        (head + row(0.0) + "0.001,abc\n", r"t.csv:4: bad data row: expected 14 numbers"),
                        (head + row(0.0) + row(0.0), r"not strictly increasing"),
                        (head + row(0.0) + row("nan"), r"t.csv:4: non-finite value"),
                        (head + row(0.0), r"at least 2"),
                        (head, r"0 data row\(s\)"),
                        (head + row(0.0) + row(0.001).replace(",0,", ",0.01,", 1), r"not at rest.*xd = 0.01")):
        p.write_text(text)
        with pytest.raises(TrajectoryFileError, match=match):
            read(p)
