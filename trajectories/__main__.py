"""Command line: python -m trajectories {plan,plot,workspace} ... (see README.md)."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import fivebar_params
from userinput import exit_process, run_main

from . import config as config_mod
from .planner import VARIANTS, SolverFailure, plan


def _progress(t0: float):
    def show(msg: str) -> None:
        print(f"[{time.perf_counter() - t0:6.2f} s] {msg}", file=sys.stderr, flush=True)
    return show


def _cmd_plan(a: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    show = None if a.quiet else _progress(t0)
    if show:
        show(f"planning variant {a.variant} (config {a.config or config_mod.DEFAULT_FILE})")
    overrides = {k: v for k, v in (("start", a.start), ("end", a.goal)) if v is not None}
    cfg = config_mod.load(a.config, **overrides)
    traj = plan(a.variant, cfg, a.params, progress=show)
    path = traj.write_csv(a.out, a.period)
    r, s = traj.metadata["report"], traj.metadata["solver"]
    print(f"variant            {a.variant}")
    print(f"duration           {traj.duration:.4f} s")
    for j, c in enumerate(r["crossings"]):
        print(f"crossing {j + 1}         t = {c['t_s']:.4f} s, speed {c['speed_m_s']:.4f} m/s, "
              f"dkappa/dt {c['kappa_dot_1_s']:+.3f} 1/s")
        print(f"  criterion        normalised residual t_s.w_p/|w_p| = {c['criterion_residual']:.3e}")
    print(f"peak ideal torque  {r['peak_abs_tau_Nm']:.4f} N m (grid of {r['dense_grid_s'] * 1e3:.3g} ms "
          f"beside the crossing instants)")
    for j, c in enumerate(r["crossings"]):
        tc = c["tau_by_continuity_Nm"]
        print(f"  at crossing {j + 1}     " + ("diverges (criterion not met)" if tc is None else
              f"tau = ({tc[0]:+.4f}, {tc[1]:+.4f}) N m by continuity"))
    print(f"band |kappa|<{r['band']:<5g} max |J^T w_p| = {r['band_max_abs_tau_deg_Nm']:.4g} N m, "
          f"max |t_s.w_p| = {r['band_max_abs_ts_wp_N']:.4g} N")
    print(f"solver             {s['status']}, {s['iterations']} IPOPT iterations, "
          f"{s['rounds']} solve(s), {s['solve_time_s']:.2f} s")
    print(f"wrote              {path} ({a.period * 1e3:g} ms period)")
    return 0


def _cmd_plot(a: argparse.Namespace) -> int:
    from .plot import plot_files
    out = plot_files(a.csv, a.out)
    print(f"wrote {out}")
    return 0


def _cmd_workspace(a: argparse.Namespace) -> int:
    from .workspace import workspace_map
    params = fivebar_params.load(a.params)
    cfg = config_mod.load(a.config)
    res = workspace_map(params, cfg, resolution=a.resolution)
    print(f"one assembly mode (the start pose's, kappa {'>' if res.mode > 0 else '<'} 0, "
          f"|kappa| >= {res.kappa_margin:g}): {res.area_one * 1e4:.2f} cm^2")
    print(f"both assembly modes (crossing allowed):            {res.area_both * 1e4:.2f} cm^2")
    print(f"gain: x{res.area_both / res.area_one:.2f}")
    res0 = workspace_map(params, cfg, resolution=a.resolution, kappa_margin=0.0)
    print(f"(with no margin from Type 2, one mode: {res0.area_one * 1e4:.2f} cm^2, "
          f"gain x{res0.area_both / res0.area_one:.2f})")
    if a.out:
        res.plot(a.out)
        print(f"wrote {a.out}")
    return 0


def _point(text: str) -> tuple[float, float]:
    """'X,Y' in metres."""
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not X,Y (two numbers in m, e.g. -0.015,0.125)") from None
    return (x, y)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m trajectories",
                                 description="CasADi planner for Type 2 crossings of the five-bar")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("plan", help="plan a trajectory and write the CSV")
    p.add_argument("--variant", choices=VARIANTS, required=True)
    p.add_argument("--out", type=Path, required=True, help="CSV file to write")
    p.add_argument("--config", type=Path, help="planner TOML (default trajectories/planner.toml)")
    p.add_argument("--params", type=Path, help="robot parameter TOML (default fivebar_params/fivebar.toml)")
    p.add_argument("--period", type=float, default=1e-3, help="sample period of the CSV, s")
    p.add_argument("--start", type=_point, metavar="X,Y",
                   help="C at t = 0, m (default: [endpoints] start of the config); the assembly "
                        "modes follow from the side of the singularity each endpoint lies on; a negative X "
                        "needs the = form: --start=-0.015,0.125")
    p.add_argument("--goal", type=_point, metavar="X,Y",
                   help="C at t = T, m (default: [endpoints] end of the config)")
    p.add_argument("--quiet", action="store_true", help="no progress display")
    p.set_defaults(run=_cmd_plan)
    q = sub.add_parser("plot", help="plot trajectory CSV files")
    q.add_argument("csv", type=Path, nargs="+")
    q.add_argument("--out", type=Path, default=Path("trajectories.png"))
    q.set_defaults(run=_cmd_plot)
    w = sub.add_parser("workspace", help="area reachable in one assembly mode vs both")
    w.add_argument("--config", type=Path)
    w.add_argument("--params", type=Path)
    w.add_argument("--resolution", type=float, default=5e-4, help="grid step, m")
    w.add_argument("--out", type=Path, help="PNG map to write")
    w.set_defaults(run=_cmd_workspace)
    a = ap.parse_args(argv)
    return run_main(lambda: _dispatch(a), "trajectories")


def _dispatch(a: argparse.Namespace) -> int:
    """The subcommand; a user's mistake propagates to run_main (one line, exit 2)."""
    try:
        return a.run(a)
    except SolverFailure as e:
        print(f"trajectories: error: {e}; nothing written", file=sys.stderr)
        return 3


if __name__ == "__main__":
    exit_process(main())
