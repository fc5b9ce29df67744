"""Clamped uniform B-splines on normalised time s in [0, 1].

A coordinate is ``x(s) = sum_j N_j(s) P_j``; the planner only needs the basis
matrices (value and s-derivatives up to 3) at fixed points, so every sampled
quantity is linear in the control points P.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline


def knots(n_ctrl: int, degree: int) -> np.ndarray:
    """Clamped uniform knot vector for n_ctrl control points."""
    if n_ctrl < degree + 1:
        raise ValueError(f"n_ctrl = {n_ctrl} must be >= degree + 1 = {degree + 1}")
    inner = np.linspace(0.0, 1.0, n_ctrl - degree + 1)
    return np.concatenate([np.zeros(degree), inner, np.ones(degree)])


def basis(s: np.ndarray, n_ctrl: int, degree: int, max_deriv: int = 3) -> list[np.ndarray]:
    """[N, dN/ds, ...] at points s: arrays of shape (len(s), n_ctrl)."""
    s = np.asarray(s, float)
    if np.any((s < 0.0) | (s > 1.0)):
        raise ValueError("spline basis evaluated outside s in [0, 1]")
    t = knots(n_ctrl, degree)
    out = [np.zeros((s.size, n_ctrl)) for _ in range(max_deriv + 1)]
    for j in range(n_ctrl):
        c = np.zeros(n_ctrl)
        c[j] = 1.0
        b = BSpline(t, c, degree)  # extrapolate=True: s = 1 uses the last interval
        for m in range(max_deriv + 1):
            out[m][:, j] = (b.derivative(m) if m else b)(s)
    return out
