"""Just enough of the trajectory CSV contract for the master: start pose and span.

The controller library validates the trajectory fully (IGM consistency, fixed
period); here only the header, the numbers and the time order are checked.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

COLUMNS = ("t", "x", "y", "xd", "yd", "xdd", "ydd", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "kappa")


class TrajectoryFileError(ValueError):
    """A trajectory file that breaks the CSV contract."""


@dataclass(frozen=True)
class TrajectoryFile:
    path: Path
    data: np.ndarray            # (n, 14), columns COLUMNS
    meta: dict[str, str]        # '# key = value' lines

    def col(self, name: str) -> np.ndarray:
        return self.data[:, COLUMNS.index(name)]

    @property
    def t_first(self) -> float:
        return float(self.data[0, 0])

    @property
    def t_last(self) -> float:
        return float(self.data[-1, 0])


def read(path: str | Path) -> TrajectoryFile:
    """Read a trajectory CSV; TrajectoryFileError names the file and line."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise TrajectoryFileError(f"trajectory file {path} does not exist") from None
    meta: dict[str, str] = {}
    header_no = 0
    for no, ln in enumerate(lines, start=1):
        s = ln.strip()
        if not s:
            continue
        if s.startswith("#"):
            key, sep, value = s[1:].partition("=")
            if sep:
                meta[key.strip()] = value.strip()
            continue
        if tuple(h.strip() for h in s.split(",")) != COLUMNS:
            raise TrajectoryFileError(f"{path}:{no}: header must be {','.join(COLUMNS)}")
        header_no = no
        break
    if not header_no:
        raise TrajectoryFileError(f"{path}: no header line {','.join(COLUMNS)}")
    numbered = [(no, ln) for no, ln in enumerate(lines[header_no:], start=header_no + 1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    try:
        data = np.loadtxt([ln for _, ln in numbered], delimiter=",", ndmin=2)
        bad = None if data.shape[1] == len(COLUMNS) else 0
    except ValueError:
        data, bad = np.empty((0, len(COLUMNS))), None
        for i, (_, ln) in enumerate(numbered):  # find the line to name
            try:
                if len([float(v) for v in ln.split(",")]) != len(COLUMNS):
                    bad = i
                    break
            except ValueError:
                bad = i
                break
    if bad is not None:
        raise TrajectoryFileError(f"{path}:{numbered[bad][0]}: expected {len(COLUMNS)} numbers")
    if len(data) < 2:
        raise TrajectoryFileError(f"{path}: needs a header and at least two rows")
    finite = np.all(np.isfinite(data), axis=1)
    if not np.all(finite):
        raise TrajectoryFileError(f"{path}:{numbered[int(np.argmin(finite))][0]}: a value is not finite")
    if np.any(np.diff(data[:, 0]) <= 0):
        raise TrajectoryFileError(f"{path}: t is not strictly increasing")
    return TrajectoryFile(path=path, data=data, meta=meta)
