"""A crossing trajectory for the bench tests, made with the controller's own models.

Rest-to-rest degree-7 polynomial of C along a straight segment through the
Type 2 singularity on the symmetry axis (x = 0, distal links aligned), q/qd/qdd
from the IGM (fbc_state_from_cartesian). Used until the planner's robust.csv
exists (and as a fixture independent of the planner).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from controller import binding
import fivebar_params

HEADER = "t,x,y,xd,yd,xdd,ydd,q1,q2,qd1,qd2,qdd1,qdd2,kappa"


def singular_point_on_axis(p: fivebar_params.Params) -> tuple[float, float]:
    """C = (0, y*) where both distal links are horizontal and aligned."""
    return 0.0, math.sqrt(p.l1**2 - (p.l2 - p.d / 2) ** 2)


def write_crossing(path: Path, duration: float = 0.6, half_stroke: float = 0.02,
                   period: float = 1e-3, x_offset: float = 0.0) -> Path:
    """Write a crossing trajectory CSV (contract of ARCHITECTURE.md) and return its path."""
    par = fivebar_params.load()
    _, ys = singular_point_on_axis(par)
    c0 = np.array([x_offset, ys - half_stroke])
    c1 = np.array([x_offset, ys + half_stroke])
    n = int(round(duration / period))
    lines = ["# generator = controller/bench/tests/bench_trajectory.py (degree-7 rest-to-rest)",
             f"# working_mode = {par.working_mode[0]} {par.working_mode[1]}",
             f"# crossing_time = {duration / 2:.6f}", HEADER]
    for k in range(n + 1):
        t = k * period
        s = t / duration
        # 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7: zero velocity, acceleration and jerk at both ends
        u = 35 * s**4 - 84 * s**5 + 70 * s**6 - 20 * s**7
        ud = (140 * s**3 - 420 * s**4 + 420 * s**5 - 140 * s**6) / duration
        udd = (420 * s**2 - 1680 * s**3 + 2100 * s**4 - 840 * s**5) / duration**2
        c, cd, cdd = c0 + (c1 - c0) * u, (c1 - c0) * ud, (c1 - c0) * udd
        pp, pd, pdd = binding.state_from_cartesian(c, cd, cdd, par)
        kappa = math.sin(pp[3] - pp[2])
        row = [t, *c, *cd, *cdd, pp[0], pp[1], pd[0], pd[1], pdd[0], pdd[1], kappa]
        lines.append(",".join(repr(float(v)) for v in row))
    path.write_text("\n".join(lines) + "\n")
    return path


if __name__ == "__main__":
    import sys
    print(write_crossing(Path(sys.argv[1])))
