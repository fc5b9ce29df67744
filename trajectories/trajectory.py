"""The planned trajectory (a B-spline of C in time + metadata) and its CSV file.

CSV contract (ARCHITECTURE.md): ``#`` comment lines for metadata (``# key: json``),
the header ``t,x,y,xd,yd,xdd,ydd,q1,q2,qd1,qd2,qdd1,qdd2,kappa``, then one row
per sample at a fixed period.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import BSpline

import trajectory_csv
from fivebar_params import Params
from trajectory_csv import TrajectoryFileError

from . import model

COLUMNS = trajectory_csv.COLUMNS
# Metadata every trajectory file carries (the reader rejects a file without them).
REQUIRED_METADATA = ("format", "variant", "duration_s", "crossing_times_s", "sample_period_s",
                     "working_mode", "assembly_modes", "robot_params", "planner")
FORMAT = "fivebar-trajectory/1"
# Below this |kappa| the torque is evaluated by continuity (l'Hopital), not num/den,
# provided the criterion holds there (|t_s.w_p|/|w_p| below CRITERION_MET): otherwise
# there is no limit and num/den (huge or infinite) is the honest value.
KAPPA_LHOPITAL = 1e-9
CRITERION_MET = 1e-6


@dataclass
class Trajectory:
    """C(t) = spline(t / duration) for t in [0, duration], with its metadata."""

    spline: BSpline            # vector-valued (x, y) over s in [0, 1]
    duration: float
    crossing_times: list[float]
    params: Params
    metadata: dict[str, Any] = field(default_factory=dict)

    def cartesian(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        """X, Xd, Xdd, Xddd at times t (each of shape (n, 2))."""
        t = np.atleast_1d(np.asarray(t, float))
        if np.any((t < -1e-12) | (t > self.duration * (1 + 1e-12))):
            raise ValueError(f"time outside [0, {self.duration}] s")
        s = np.clip(t / self.duration, 0.0, 1.0)
        T = self.duration
        return tuple(self.spline.derivative(m)(s) / T**m if m else self.spline(s)
                     for m in range(4))

    def evaluate(self, t: np.ndarray) -> dict[str, np.ndarray]:
        """Every model quantity (model.SAMPLE_OUTPUTS) at times t; tau by continuity at kappa = 0."""
        X, Xd, Xdd, Xddd = self.cartesian(t)
        mf = model.build(self.params)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = model.evaluate(mf, X, Xd, Xdd)
        near = np.flatnonzero((np.abs(out["kappa"][:, 0]) < KAPPA_LHOPITAL)
                              & (np.abs(out["criterion"][:, 0]) < CRITERION_MET))
        for k in near:
            tau, tau_deg = (np.asarray(v).ravel() for v in mf.crossing(X[k], Xd[k], Xdd[k], Xddd[k])[:2])
            out["tau"][k], out["tau_deg"][k] = tau, tau_deg
        out["t"] = np.atleast_1d(np.asarray(t, float))
        out["X"], out["Xd"], out["Xdd"] = X, Xd, Xdd
        return out

    def times(self, period: float) -> np.ndarray:
        """Sample times 0, period, ... up to the duration (the last one included if it falls on it)."""
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"sample period = {period!r} must be a finite number > 0")
        n = int(math.floor(self.duration / period + 1e-9))
        if n + 1 > trajectory_csv.MAX_ROWS:   # bounded before anything is allocated
            raise ValueError(f"sample period = {period} s over {self.duration} s gives {n + 1} rows, "
                             f"more than {trajectory_csv.MAX_ROWS}")
        if n < 1:
            raise ValueError(f"sample period = {period} s is longer than the duration {self.duration} s")
        return np.arange(n + 1) * period

    def arrays(self, period: float = 1e-3) -> dict[str, np.ndarray]:
        """The CSV columns sampled at a fixed period."""
        e = self.evaluate(self.times(period))
        cols = [e["t"], e["X"][:, 0], e["X"][:, 1], e["Xd"][:, 0], e["Xd"][:, 1],
                e["Xdd"][:, 0], e["Xdd"][:, 1], e["q"][:, 0], e["q"][:, 1], e["qd"][:, 0],
                e["qd"][:, 1], e["qdd"][:, 0], e["qdd"][:, 1], e["kappa"][:, 0]]
        return dict(zip(COLUMNS, cols))

    def write_csv(self, path: str | Path, period: float = 1e-3) -> Path:
        """Write the contract CSV at a fixed sample period (default 1 kHz)."""
        a = self.arrays(period)
        meta = dict(self.metadata, format=FORMAT, sample_period_s=period,
                    duration_s=self.duration, crossing_times_s=self.crossing_times)
        missing = [k for k in REQUIRED_METADATA if k not in meta]
        if missing:
            raise ValueError(f"trajectory metadata lacks {missing}")
        data = np.column_stack([a[c] for c in COLUMNS])
        return trajectory_csv.write(path, meta, data)   # atomic, with rows + data_crc32


@dataclass
class TrajectoryData:
    """A trajectory file read back: the columns and the metadata."""

    columns: dict[str, np.ndarray]
    metadata: dict[str, Any]

    @property
    def period(self) -> float:
        return float(self.metadata["sample_period_s"])


def read_csv(path: str | Path) -> TrajectoryData:
    """Read a planner's trajectory CSV: the contract (trajectory_csv.read: header, numbers,
    completeness), the planner's metadata and the fixed period."""
    tf = trajectory_csv.read(path)
    meta, data = tf.meta, tf.data
    missing = [k for k in REQUIRED_METADATA if k not in meta]
    if missing:
        raise TrajectoryFileError(f"{path}: metadata lacks {missing}")
    period = meta["sample_period_s"]
    if not isinstance(period, (int, float)) or not period > 0:
        raise TrajectoryFileError(f"{path}: metadata sample_period_s = {period!r} must be a number > 0")
    dt = np.diff(data[:, 0])
    if np.max(np.abs(dt - period)) > 1e-9 * max(1.0, data[-1, 0]):
        raise TrajectoryFileError(f"{path}: rows are not at the fixed period {period} s")
    return TrajectoryData(dict(zip(COLUMNS, data.T.copy())), meta)
