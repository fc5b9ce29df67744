"""A trajectory file is whole or refused, by every reader (issue 13).

Readers: trajectory_csv.read (co_sim's and every Python side's), trajectories.read_csv
(the planner's, stricter on metadata) and the C reader (controller library: controller,
its FMU, the bench) through the binding, from a file and from text.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import trajectory_csv
from controller import binding
from trajectories import TrajectoryFileError, read_csv

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / "build" / "trajectories" / "robust.csv"


def _c_load(path: Path) -> None:
    binding.Trajectory.load(path)


READERS = {"trajectory_csv": trajectory_csv.read, "planner": read_csv, "C": _c_load}
REFUSED = (TrajectoryFileError, binding.ControllerError)


@pytest.fixture(scope="module")
def robust_lines() -> list[str]:
    if not ROBUST.is_file():
        pytest.fail(f"{ROBUST} missing: run `make trajectories-default`")
    return ROBUST.read_text().splitlines(keepends=True)


def test_the_planner_file_is_accepted_by_every_reader(robust_lines):
    meta = trajectory_csv.read(ROBUST).meta
    assert meta["rows"] == sum(1 for ln in robust_lines if ln[0].isdigit())
    for name, read in READERS.items():
        read(ROBUST)   # raises if refused


def test_truncation_at_every_line_boundary_is_refused(robust_lines, tmp_path):
    p = tmp_path / "cut.csv"
    params = None
    for k in range(len(robust_lines)):      # keep the first k lines: every shorter file
        text = "".join(robust_lines[:k])
        p.write_text(text)
        for name, read in READERS.items():
            with pytest.raises(REFUSED):
                read(p)
        with pytest.raises(binding.ControllerError):
            binding.Trajectory.parse(text, "cut.csv", params)


def test_the_refusal_names_expected_against_found(robust_lines, tmp_path):
    p = tmp_path / "cut.csv"
    p.write_text("".join(robust_lines[:-100]))
    n = trajectory_csv.read(ROBUST).meta["rows"]
    for name, read in READERS.items():
        with pytest.raises(REFUSED, match=rf"incomplete: metadata rows = {n}, found {n - 100}"):
            read(p)


def test_a_changed_byte_in_the_data_is_refused(robust_lines, tmp_path):
    lines = list(robust_lines)
    i = len(lines) - 50
    fields = lines[i].split(",")
    fields[1] = repr(float(fields[1]) + 1e-12)     # still a valid, consistent-looking row
    lines[i] = ",".join(fields)
    p = tmp_path / "changed.csv"
    p.write_text("".join(lines))
    for name, read in READERS.items():
        with pytest.raises(REFUSED, match="checksum mismatch"):
            read(p)


def _hand_written(tmp_path: Path, rows: slice, end_speed: float = 0.0) -> Path:
    """A file without rows/checksum (as written by hand): the planner's rows[rows], its
    metadata dropped, the last row's xd set to end_speed when nonzero."""
    data = trajectory_csv.read(ROBUST).data[rows].copy()
    if end_speed:
        data[-1, trajectory_csv.COLUMNS.index("xd")] = end_speed
    p = tmp_path / f"hand{len(data)}_{end_speed:g}.csv"
    with p.open("w") as f:
        f.write("# written by hand\n# working_mode = 1,-1\n" + ",".join(trajectory_csv.COLUMNS) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.17g")
    return p


def test_a_hand_written_file_is_accepted_at_rest_and_refused_moving(tmp_path):
    tol = trajectory_csv.REST_TOL
    whole = slice(None)
    for p in (_hand_written(tmp_path, whole), _hand_written(tmp_path, whole, 0.9 * tol)):
        trajectory_csv.read(p)
        binding.Trajectory.load(p)
    cut = _hand_written(tmp_path, slice(0, 200))       # cut at speed (~0.3 m/s)
    over = _hand_written(tmp_path, whole, 3 * tol)     # at rest but for 3 tolerances
    for p, what in ((cut, "xd = "), (over, f"xd = {3 * tol:g}")):
        with pytest.raises(TrajectoryFileError, match=f"not at rest.*{what}"):
            trajectory_csv.read(p)
        with pytest.raises(binding.ControllerError, match=f"not at rest.*{what}"):
            binding.Trajectory.load(p)


def test_non_regular_and_oversized_files_are_refused(tmp_path):
    for name, read in READERS.items():
        with pytest.raises(REFUSED, match="not a regular file|is a directory"):
            read(Path(os.devnull) if name != "trajectory_csv" else Path("/dev/zero"))
        with pytest.raises(REFUSED, match="not a regular file|is a directory"):
            read(tmp_path)
    big = tmp_path / "big.csv"
    with big.open("wb") as f:
        f.truncate(trajectory_csv.MAX_BYTES + 1)    # sparse: no disk used
    for name, read in READERS.items():
        with pytest.raises(REFUSED, match="more than"):
            read(big)


@pytest.mark.timeout(30)
def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "trajectory.csv"
    os.mkfifo(fifo)   # nobody writes: a plain open() would block until somebody does
    for name, read in READERS.items():
        with pytest.raises(REFUSED, match="not a regular file"):
            read(fifo)


def test_the_planner_bounds_the_rows_before_allocating():
    from trajectories.trajectory import Trajectory
    tr = Trajectory.__new__(Trajectory)
    tr.duration = 0.35
    with pytest.raises(ValueError, match="more than"):
        tr.times(1e-9)
