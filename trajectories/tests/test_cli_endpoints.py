"""The planner takes its endpoints on the command line too (issue 13)."""
from __future__ import annotations

import pytest

from trajectories import read_csv
from trajectories.__main__ import main


def test_start_and_goal_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "n.csv"
    assert main(["plan", "--variant", "naive", "--out", str(out), "--quiet",
                 "--start=-0.01,0.12", "--goal", "0.012,0.05"]) == 0
    c = read_csv(out).columns
    assert (c["x"][0], c["y"][0]) == pytest.approx((-0.01, 0.12), abs=1e-12)
    assert (c["x"][-1], c["y"][-1]) == pytest.approx((0.012, 0.05), abs=1e-12)
    assert c["kappa"][0] > 0 > c["kappa"][-1]        # modes from the side each endpoint lies on


def test_a_malformed_point_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["plan", "--variant", "naive", "--out", str(tmp_path / "n.csv"), "--start", "0.1"])
    assert e.value.code == 2 and "is not X,Y" in capsys.readouterr().err
