"""Planning time per variant: `python -m trajectories.bench` (make bench-trajectories).

"cold" is the first plan of a variant in the process (the NLP is built: CasADi
expands the model and generates its derivatives); "warm" re-plans with the NLP
cached, as a long-running process (a sweep) does. Median of the warm repeats.
Wall and CPU time of this process (CPU time is less sensitive to a shared machine).
"""
from __future__ import annotations

import argparse
import statistics
import time

from . import config, planner


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m trajectories.bench")
    ap.add_argument("--repeat", type=int, default=3, help="warm repeats per variant")
    a = ap.parse_args(argv)
    cfg = config.load()
    print(f"{'variant':<10} {'cold wall/cpu [s]':>18} {'warm wall/cpu [s]':>18} {'IPOPT it':>9} "
          f"{'solves':>7}  status")
    for v in planner.VARIANTS:
        planner._problem.cache_clear()
        t0, c0 = time.perf_counter(), time.process_time()
        tr = planner.plan(v, cfg)
        cold = (time.perf_counter() - t0, time.process_time() - c0)
        warm = []
        for _ in range(a.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            planner.plan(v, cfg)
            warm.append((time.perf_counter() - t0, time.process_time() - c0))
        w = (statistics.median(x[0] for x in warm), statistics.median(x[1] for x in warm))
        s = tr.metadata["solver"]
        print(f"{v:<10} {cold[0]:8.3f} / {cold[1]:7.3f} {w[0]:8.3f} / {w[1]:7.3f} "
              f"{s['iterations']:9d} {s['rounds']:7d}  {s['status']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
