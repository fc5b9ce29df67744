"""Each change against the previous binary, in one invocation: several FMI 2 FiveBar.so builds
(copies saved after each change, oldest first) run interleaved in the C driver with the
torque changing at every step, the FMU's default solver and solver.method 2; best of
--rounds, and instructions per communication step (callgrind, marginal) beside it.

    .venv/bin/python plant_fmu/bench/compare_builds.py OLD.so ... NEW.so [--rounds 7] [--out FILE]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_plant import ROOT, c_driver, instructions  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("builds", nargs="+", type=Path, help="FiveBar.so files, oldest first")
    ap.add_argument("--build", type=Path, default=ROOT / "build", help="where the C driver is")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    res: dict = {"builds": [str(b) for b in a.builds]}
    for method in ("0", "2"):
        best = {b: float("inf") for b in a.builds}
        for _ in range(a.rounds):  # interleaved: the machine's load changes within seconds
            for b in a.builds:
                r = c_driver(a.build, f"method={method}", "vary=0.01", "repeat=3", so=b)
                best[b] = min(best[b], float(r["us_per_comm_step"]))
        rows, prev = [], None
        for b in a.builds:
            row = {"build": str(b), "us_per_step": best[b],
                   "instructions_per_step": instructions(a.build, f"method={method}", "vary=0.01", so=b)}
            if prev is not None:
                row["wall_ratio_to_previous"] = best[b] / best[prev]
            rows.append(row)
            prev = b
        res["default" if method == "0" else "dopri5"] = rows
    res["load_average"] = Path("/proc/loadavg").read_text().split()[0]
    text = json.dumps(res, indent=2)
    if a.out:
        a.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
