"""Command line: python -m co_sim {run,plot,montecarlo,ssp,ssp-run,demo} ... (see co_sim/README.md)."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from userinput import exit_process, run_main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m co_sim", description=__doc__)
    sub = ap.add_subparsers(dest="cmd", required=True)

    r = sub.add_parser("run", help="one closed-loop co-simulation of a scenario")
    r.add_argument("scenario")
    r.add_argument("--out", required=True, help="output folder")
    r.add_argument("--implementation", choices=("binding", "fmu"),
                   help="controller path (default: the scenario's)")
    r.add_argument("--fmi-version", type=int, choices=(2, 3), help="plant FMU (default: the scenario's)")
    r.add_argument("--gif", action="store_true",
                   help="also draw the animation crossing.gif (adds ~5 s; `demo` always draws it)")
    r.add_argument("--quiet", action="store_true", help="no progress display")

    p = sub.add_parser("plot", help="summary.json + plots + animation of any result.csv / bench log")
    p.add_argument("csv")
    p.add_argument("--out", required=True)
    p.add_argument("--params", help="robot parameter file (default: fivebar_params/fivebar.toml)")
    p.add_argument("--tau-max", type=float, help="drive limit drawn on the torque plot (N.m)")
    p.add_argument("--controller", default="unknown")
    p.add_argument("--trajectory", default="unknown")
    p.add_argument("--max-tracking-error-mm", type=float, default=2.0)
    p.add_argument("--final-error-mm", type=float, default=1.0)

    m = sub.add_parser("montecarlo", help="Monte Carlo over model errors (Dask; resumable)")
    m.add_argument("scenarios", nargs="+")
    m.add_argument("--out", required=True)
    m.add_argument("--samples", type=int, help="samples per scenario (default: [montecarlo] samples)")
    m.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    m.add_argument("--scheduler", help="address of a running Dask scheduler instead of a LocalCluster")
    m.add_argument("--no-progress", action="store_true")
    m.add_argument("--log-samples", action="store_true", help="print one line per finished sample")

    s = sub.add_parser("ssp", help="package plant + controller FMUs as an SSP")
    s.add_argument("--out", required=True, help="the .ssp file to write")
    s.add_argument("--trajectory", help="trajectory CSV embedded for the controller FMU")

    sr = sub.add_parser("ssp-run", help="run an SSP of plant + controller (run_ssp), write its CSV")
    sr.add_argument("ssp")
    sr.add_argument("--out", required=True, help="CSV of time and every output connector")
    sr.add_argument("--step", type=float, default=1e-3, help="communication step (s)")

    d = sub.add_parser("demo", help="experiments 1-3 and 5 (+ a small Monte Carlo) into a report")
    d.add_argument("--out", default="results")
    d.add_argument("--montecarlo-samples", type=int, default=0)

    f = sub.add_parser("figures", help="docs' result figures from a demo run: docs/figures/figures.json "
                       "(+ the images, copied) and the generated blocks of the READMEs")
    f.add_argument("--results", default="results/cosim", help="the demo's results folder")
    f.add_argument("--check", action="store_true",
                   help="only check that the docs' blocks are what figures.json renders and their "
                   "images the ones copied (exit 1 if not)")

    a = ap.parse_args(argv)
    return run_main(lambda: _dispatch(a), "co_sim")


def _dispatch(a: argparse.Namespace) -> int:
    """One subcommand; every user mistake propagates to run_main (one line, exit 2)."""
    from .atomic import result_folder
    if a.cmd == "run":
        return _run(a)
    if a.cmd == "plot":
        from .outputs import plot_csv
        with result_folder(a.out) as tmp:
            summary = plot_csv(a.csv, tmp, a.params, a.tau_max, a.controller, a.trajectory,
                               {"max_tracking_error_mm": a.max_tracking_error_mm,
                                "final_error_mm": a.final_error_mm})
        print(f"{a.out}: crossed={summary['crossed']} success={summary['success']}")
        return 0
    if a.cmd == "montecarlo":
        from .montecarlo import sweep, table_markdown
        on = (lambda n, i: print(f"sample done {n} {i}", flush=True)) if a.log_samples else None
        with result_folder(a.out, resumable=True) as tmp:   # Ctrl-C: resumed by the next run
            agg = sweep(a.scenarios, tmp, a.samples, a.workers, a.scheduler,
                        progress=not a.no_progress, on_sample=on)
        print(table_markdown(agg))
        return 0
    if a.cmd == "ssp":
        from .ssp import build_ssp
        print(build_ssp(Path(a.out), a.trajectory))
        return 0
    if a.cmd == "ssp-run":
        from userinput import replace_atomically

        from .ssp import run_ssp
        r = run_ssp(a.ssp, a.step)
        lines = [",".join(r)] + [",".join(repr(float(v)) for v in row) for row in zip(*r.values())]
        replace_atomically(a.out, ("\n".join(lines) + "\n").encode())
        print(f"{a.out}: {len(r['time'])} rows")
        return 0
    if a.cmd == "figures":
        from . import doc_figures
        if a.check:
            bad = doc_figures.check() + doc_figures.image_problems()
            print("\n".join(bad) or "docs' figures agree with docs/figures/figures.json",
                  file=sys.stderr if bad else sys.stdout)
            return 1 if bad else 0
        for p in doc_figures.update(Path(a.results)):
            print(f"wrote {p}")
        return 0
    if a.cmd == "demo":
        from .report import demo
        with result_folder(a.out) as tmp:
            report = demo(tmp, a.montecarlo_samples)
        print(Path(a.out) / report.relative_to(tmp))
        return 0
    return 1


def _run(a: argparse.Namespace) -> int:
    from . import scenario as sc
    from .atomic import result_folder
    from .master import plant_params, simulate, tau_max
    from .outputs import write_outputs

    t0 = time.perf_counter()

    def phase(msg: str) -> None:
        if not a.quiet:
            print(f"[{time.perf_counter() - t0:5.2f} s] {msg}", file=sys.stderr, flush=True)

    phase(f"scenario {a.scenario}")
    s = sc.load(a.scenario)
    if a.fmi_version:
        s = s.with_changes("plant", fmi_version=a.fmi_version)
    with result_folder(a.out) as tmp:     # locked now: a second run into --out is refused
        phase("simulating")
        res = simulate(s, implementation=a.implementation)
        write_outputs(res.log, res.summary, tmp, plant_params(s), tau_max(s), gif=a.gif,
                      progress=phase)
        phase(f"moving the results into {a.out}")
    sm = res.summary
    print(f"{a.out}: crossed={sm['crossed']} success={sm['success']} "
          f"max_err={sm['max_tracking_error_mm']} mm peak_demand={sm['max_abs_torque_Nm']} N.m "
          f"saturated={sm['saturated_fraction']:.3f} rtf={sm['real_time_factor']:.1f}x")
    return 0


if __name__ == "__main__":
    exit_process(main())
