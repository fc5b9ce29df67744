"""CSV contract round trip, reader errors, command line (report, errors, nothing written)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import trajectories
from trajectories import COLUMNS, read_csv
from trajectories.__main__ import main
from trajectories.trajectory import REQUIRED_METADATA, TrajectoryFileError

from .conftest import REPO


@pytest.mark.parametrize("period", [1e-3, 2.5e-3])
def test_csv_round_trip(plans, tmp_path, period):
    tr = plans["robust"]
    path = tr.write_csv(tmp_path / "r.csv", period)
    back = read_csv(path)
    ref = tr.arrays(period)
    assert tuple(back.columns) == COLUMNS
    for c in COLUMNS:
        np.testing.assert_array_equal(back.columns[c], ref[c], err_msg=c)
    assert np.allclose(np.diff(back.columns["t"]), period, rtol=0, atol=1e-12)
    assert back.columns["t"][-1] <= tr.duration + 1e-12
    assert tr.duration - back.columns["t"][-1] < period
    m = back.metadata
    for k in REQUIRED_METADATA:
        assert k in m, k
    assert m["variant"] == "robust" and m["working_mode"] == [1, -1]
    assert m["assembly_modes"] == [1, -1]
    assert m["crossing_times_s"] == tr.crossing_times and m["duration_s"] == tr.duration
    assert m["robot_params"]["l1"] == tr.params.l1 and m["planner"]["kappa_band"] > 0
    assert m["sample_period_s"] == period
    # the file's own columns are consistent: kappa and q from the IGM of (x, y)
    e = tr.evaluate(back.columns["t"])
    np.testing.assert_allclose(back.columns["q1"], e["q"][:, 0], atol=1e-12)
    np.testing.assert_allclose(back.columns["kappa"], e["kappa"][:, 0], atol=1e-12)


def test_reader_rejects_broken_files(plans, tmp_path):
    good = plans["naive"].write_csv(tmp_path / "n.csv").read_text().splitlines()
    head = next(i for i, ln in enumerate(good) if not ln.startswith("#"))
    cases = {
        "header": good[:head] + ["t,x,y"] + good[head + 1:],
        "metadata lacks": [ln for ln in good if not ln.startswith("# variant")],
        "fixed period": good[:head + 3] + good[head + 4:],
        "non-finite": good[:head + 2] + [good[head + 2].replace(good[head + 2].split(",")[1], "nan", 1)]
        + good[head + 3:],
    }
    for what, lines in cases.items():
        p = tmp_path / f"{what}.csv"
        p.write_text("\n".join(lines) + "\n")
        with pytest.raises(TrajectoryFileError, match=what):
            read_csv(p)
    with pytest.raises(TrajectoryFileError, match="does not exist"):
        read_csv(tmp_path / "missing.csv")


def test_cli_plan_writes_csv_and_report(tmp_path, capsys):
    out = tmp_path / "c.csv"
    assert main(["plan", "--variant", "criterion", "--out", str(out), "--period", "0.002"]) == 0
    text = capsys.readouterr()
    for word in ("duration", "crossing 1", "criterion", "peak ideal torque", "solver",
                 "Solve_Succeeded"):
        assert word in text.out
    assert "IPOPT" in text.err          # the progress display
    d = read_csv(out)
    assert d.period == 0.002 and d.metadata["variant"] == "criterion"


def test_cli_infeasible_request_writes_nothing(tmp_path, capsys):
    cfg = (REPO / "trajectories" / "planner.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(cfg.replace("end = [0.015, 0.045]", "end = [0.0, 0.13]"))
    out = tmp_path / "x.csv"
    assert main(["plan", "--variant", "robust", "--out", str(out), "--config", str(bad)]) == 2
    assert "same assembly mode" in capsys.readouterr().err and not out.exists()
    bad.write_text(cfg.replace("tau_max = 0.0", "tau_max = 0.02").replace("max_iter = 500", "max_iter = 40"))
    assert main(["plan", "--variant", "criterion", "--out", str(out), "--config", str(bad)]) == 3
    err = capsys.readouterr().err
    assert "IPOPT failed: status" in err and "torque" in err and "nothing written" in err
    assert not out.exists()


def test_config_errors_name_key_and_file(tmp_path):
    cfg = (REPO / "trajectories" / "planner.toml").read_text()
    p = tmp_path / "c.toml"
    for text, what in ((cfg.replace("qd_max = 30.0", "qd_max = -1.0"), "qd_max = -1.0"),
                       (cfg + "\n[extra]\nx = 1\n", "unknown section"),
                       (cfg.replace("degree = 5", "degree = 5\nordre = 3"), "unknown key"),
                       (cfg.replace('kind = "effort"', 'kind = "time"'), "free_duration")):
        p.write_text(text)
        with pytest.raises(trajectories.ConfigError, match=what) as ex:
            trajectories.load_config(p)
        assert str(p) in str(ex.value)


def test_module_entry_point_runs(tmp_path):
    """`python -m trajectories` as the README documents it (a separate interpreter)."""
    out = tmp_path / "n.csv"
    r = subprocess.run([sys.executable, "-m", "trajectories", "plan", "--variant", "naive",
                        "--out", str(out), "--quiet"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert read_csv(out).metadata["variant"] == "naive"


def test_cli_plot_and_workspace(plans, tmp_path, capsys):
    csvs = [str(plans[v].write_csv(tmp_path / f"{v}.csv")) for v in ("naive", "robust")]
    png = tmp_path / "p.png"
    assert main(["plot", *csvs, "--out", str(png)]) == 0 and png.stat().st_size > 10000
    ws = tmp_path / "w.png"
    assert main(["workspace", "--resolution", "0.002", "--out", str(ws)]) == 0
    out = capsys.readouterr().out
    assert "one assembly mode" in out and "gain: x" in out and ws.stat().st_size > 10000
