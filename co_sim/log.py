"""The run log contract: result.csv columns and summary.json keys.

The bench runtime writes the same columns, so one reader, one summary and one
set of plots serve co-simulation results and bench logs alike (README.md).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from userinput import InputFileError, read_text

LOG_MAX_BYTES = 4 << 30   # ~3 h of a 1 kHz bench log

# Contract: exactly these, in this order; extra columns only after them.
COLUMNS: tuple[str, ...] = (
    "t", "q1", "q2", "qd1", "qd2", "q1_ref", "q2_ref", "qd1_ref", "qd2_ref",
    "x", "y", "x_ref", "y_ref", "kappa", "kappa_ref",
    "tau1_demand", "tau2_demand", "tau1", "tau2", "model_weight", "saturated", "fault_code",
)
# Extra columns the co-simulation adds (not required in a bench log).
EXTRA_COLUMNS: tuple[str, ...] = ("q1_meas", "q2_meas", "constraint_residual", "tau1_applied",
                                   "tau2_applied", "mode_est", "mode_conf", "crossing_state",
                                   "fext_x", "fext_y")
INT_COLUMNS = frozenset({"saturated", "fault_code", "mode_est", "crossing_state", "mode_sensor"})
FAULT_FAILED_CROSSING = 12  # fbc_fault FBC_FAULT_FAILED_CROSSING (controller library)

# Contract: summary.json holds at least these keys.
SUMMARY_KEYS: tuple[str, ...] = (
    "crossed", "success", "max_tracking_error_mm", "final_error_mm", "max_abs_torque_Nm",
    "saturated_fraction", "controller", "trajectory", "wall_time_s", "sim_time_s",
    "failed_crossing_detected", "failed_crossing_latency_ms", "failed_crossing_latency_from",
    "mode_estimate_final",
)


class LogError(ValueError):
    """A log file that does not follow the column contract."""


Log = dict[str, np.ndarray]


def write_csv(path: str | Path, log: Log) -> None:
    """Write a log with the contract columns first, then any extra ones present."""
    names = [c for c in COLUMNS]
    missing = [c for c in names if c not in log]
    if missing:
        raise LogError(f"log to write to {path} lacks columns {missing}")
    names += [c for c in log if c not in COLUMNS]
    n = len(log["t"])
    cols = []
    for c in names:
        a = np.asarray(log[c])
        if len(a) != n:
            raise LogError(f"column {c} has {len(a)} rows, t has {n}")
        cols.append([str(int(v)) for v in a] if c in INT_COLUMNS else [repr(float(v)) for v in a])
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in zip(*cols):
            f.write(",".join(row) + "\n")


def read_csv(path: str | Path) -> Log:
    """Read a log (co-simulation result or bench log); '#' lines are comments."""
    path = Path(path)
    try:   # a regular UTF-8 file of bounded size (a wrong path must not read /dev/zero forever)
        text = read_text(path, "log file", LOG_MAX_BYTES)
    except InputFileError as e:
        raise LogError(str(e)) from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise LogError(f"{path}: empty log")
    header = [h.strip() for h in lines[0].split(",")]
    if tuple(header[: len(COLUMNS)]) != COLUMNS:
        raise LogError(f"{path}: header must start with {','.join(COLUMNS)}; got {lines[0]!r}")
    try:
        data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]], dtype=float)
    except ValueError as e:
        raise LogError(f"{path}: a value is not a number: {e}") from None
    if data.size == 0:
        raise LogError(f"{path}: no data rows")
    if data.ndim != 2 or data.shape[1] != len(header):
        raise LogError(f"{path}: rows do not all have {len(header)} values")
    return {h: data[:, i] for i, h in enumerate(header)}


def tracking_error_mm(log: Log) -> np.ndarray:
    """Cartesian distance between C and its reference, mm, per sample."""
    return 1e3 * np.hypot(log["x"] - log["x_ref"], log["y"] - log["y_ref"])


def mode_summary(log: Log, band: float = 0.15) -> dict[str, Any]:
    """Assembly-mode keys of a summary: whether a failed crossing was detected (the
    controller's fault 12), its latency, and the last estimate. The latency runs from the true
    pose last leaving the band |kappa| < band before the detection (kappa is the plant's true one
    in a co-simulation; failed_crossing_latency_from = "band exit"), or, for a pose that never
    entered the band (or is still in it at the detection), from the reference's last kappa = 0
    crossing before it ("reference crossing"). Logs without mode_est (older bench logs) give None."""
    if "mode_est" not in log:
        return {"failed_crossing_detected": None, "failed_crossing_latency_ms": None,
                "failed_crossing_latency_from": None, "mode_estimate_final": None}
    t, kappa, kr = log["t"], np.abs(log["kappa"]), log["kappa_ref"]
    hits = np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)
    latency, since = None, None
    if len(hits):
        k = int(hits[0])
        inside = np.flatnonzero(kappa[: k + 1] < band)
        sign_change = np.flatnonzero(np.sign(kr[1: k + 1]) != np.sign(kr[:k])) + 1
        if len(inside) and inside[-1] < k:
            latency, since = float(1e3 * (t[k] - t[int(inside[-1]) + 1])), "band exit"
        elif len(sign_change):
            latency, since = float(1e3 * (t[k] - t[int(sign_change[-1])])), "reference crossing"
    return {"failed_crossing_detected": bool(len(hits)), "failed_crossing_latency_ms": latency,
            "failed_crossing_latency_from": since, "mode_estimate_final": int(log["mode_est"][-1])}


def summarize(log: Log, *, controller: str, trajectory: str, bounds: dict[str, float],
              wall_time_s: float | None = None, extra: dict[str, Any] | None = None,
              mode_band: float = 0.15) -> dict[str, Any]:
    """The summary of a run from its log alone (works on bench logs too).

    crossed: the final assembly mode (sign of kappa) is the planned one and differs
    from the initial one. success: crossed, tracking within bounds, never saturated
    and no fault.
    """
    t = log["t"]
    err = tracking_error_mm(log)
    kappa, kref = log["kappa"], log["kappa_ref"]
    planned_final, initial = np.sign(kref[-1]), np.sign(kappa[0])
    crossed = bool(planned_final != 0 and initial != planned_final and np.sign(kappa[-1]) == planned_final)
    signs = np.sign(kappa[kappa != 0])
    n_crossings = int(np.count_nonzero(np.diff(signs))) if len(signs) > 1 else 0
    demand = np.maximum(np.abs(log["tau1_demand"]), np.abs(log["tau2_demand"]))
    saturated_fraction = float(np.mean(log["saturated"] != 0))
    faults = log["fault_code"][log["fault_code"] != 0]
    max_err = float(np.max(err))
    final_err = float(err[-1])
    within = (max_err <= bounds["max_tracking_error_mm"]
              and final_err <= bounds["final_error_mm"])
    success = bool(crossed and within and saturated_fraction == 0.0 and len(faults) == 0
                   and np.all(np.isfinite(demand)))
    mw = log["model_weight"]
    s: dict[str, Any] = {
        "crossed": crossed,
        "success": success,
        "max_tracking_error_mm": _num(max_err),
        "final_error_mm": _num(final_err),
        "max_abs_torque_Nm": _num(float(np.max(demand))),
        "saturated_fraction": saturated_fraction,
        "controller": controller,
        "trajectory": trajectory,
        "wall_time_s": wall_time_s,
        "sim_time_s": float(t[-1] - t[0]),
        # beyond the contract
        "max_abs_torque_applied_Nm": _num(float(np.max(np.maximum(np.abs(log["tau1"]), np.abs(log["tau2"]))))),
        "max_joint_error_rad": _num(float(np.max(np.maximum(np.abs(log["q1"] - log["q1_ref"]),
                                                             np.abs(log["q2"] - log["q2_ref"]))))),
        "kappa_crossings": n_crossings,
        "min_abs_kappa": _num(float(np.min(np.abs(kappa)))),
        "simplified_model_fraction": float(np.mean(mw < 1.0)),
        "first_fault_code": int(faults[0]) if len(faults) else 0,
        "bounds": dict(bounds),
        "samples": int(len(t)),
        **mode_summary(log, mode_band),
    }
    if extra:
        s.update(extra)
    return s


def _num(x: float) -> float | None:
    """JSON has no NaN/inf: a non-finite figure becomes null (and success is false)."""
    return x if math.isfinite(x) else None


def write_summary(path: str | Path, summary: dict[str, Any]) -> None:
    """Write summary.json (sorted keys, readable)."""
    Path(path).write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
