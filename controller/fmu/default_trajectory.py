"""Write the FiveBarController FMU's default resources/trajectory.csv (run at build time).

A rest-to-rest degree-5 motion of C from (-0.02, 0.13) to (0.03, 0.115) m in 0.3 s,
away from singularities, through the controller library's IGM (the binding), so
that the FMU runs out of the box; co-simulation replaces it with a planned file.
Usage: python controller/fmu/default_trajectory.py OUT.csv
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from controller import binding

CA, CB, T, DT = (-0.02, 0.13), (0.03, 0.115), 0.3, 1e-3


def rows(params=None) -> np.ndarray:
    Ca, Cb = np.array(CA), np.array(CB)
    out = []
    for k in range(int(round(T / DT)) + 1):
        s = k * DT / T
        u = s**3 * (10 - 15 * s + 6 * s * s)
        ud = (30 * s * s - 60 * s**3 + 30 * s**4) / T
        udd = (60 * s - 180 * s * s + 120 * s**3) / T**2
        C, Cd, Cdd = Ca + u * (Cb - Ca), ud * (Cb - Ca), udd * (Cb - Ca)
        p, pd, pdd = binding.state_from_cartesian(C, Cd, Cdd, params)
        out.append([k * DT, *C, *Cd, *Cdd, p[0], p[1], pd[0], pd[1], pdd[0], pdd[1],
                    np.sin(p[3] - p[2])])
    return np.array(out)


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    r = rows()
    lines = ["# FiveBarController default trajectory (controller/fmu/default_trajectory.py)",
             "# params = fivebar_params/fivebar.toml", "# working_mode = 1,-1",
             ",".join(binding.TRAJ_COLUMNS)]
    lines += [",".join(repr(float(v)) for v in row) for row in r]
    Path(argv[0]).parent.mkdir(parents=True, exist_ok=True)
    Path(argv[0]).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
