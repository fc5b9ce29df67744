"""Measured limits of the assembly-mode estimator on synthetic data from the plant FMU.

Open-loop crossings from rest under constant torques (both directions), 17-bit encoders,
one sample of torque delay, the estimator beside the plant seeing only the quantized angles
and the torque commands. For each estimator band it reports whether every decision was
right, the true |kappa| at the decision and the time from the true pose leaving the band to
the decision.

    .venv/bin/python -m controller.mode_limits [--model-error-inertia 0.2]
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import fivebar_params
from controller.binding import ModeEstimator

H = 1e-3


def extracted_plant() -> Path:
    """The FMI 2 plant FMU, extracted into a temporary folder."""
    from fmpy import extract
    from plant_fmu.tests.conftest import FMU2, require_fmus
    require_fmus()
    return Path(extract(str(FMU2), tempfile.mkdtemp(prefix="fivebar-mode-")))


def synthetic(plant_dir: Path, mode0: int, tau: tuple[float, float], stop: float, cpr: int = 131072,
              delay: int = 1, qd0: tuple[float, float] = (0.0, 0.0), inertia_error: float = 0.0,
              **settings) -> dict:
    """Run the plant open loop with the constant command tau (received `delay` samples late)
    and the estimator beside it (its model's inertias off by inertia_error); time series."""
    from plant_fmu.tests.conftest import make_plant
    par = fivebar_params.load()
    if inertia_error:
        f = 1.0 + inertia_error
        par = par.with_changes(I1=par.I1 * f, I2=par.I2 * f, m2=par.m2 * f)
    p = make_plant(plant_dir, 2)
    try:
        p.init({"assemblyMode0": mode0, "encoder.countsPerRev": cpr, "qd0[1]": qd0[0],
                "qd0[2]": qd0[1]})
        e = ModeEstimator(mode0, par, delay_steps=delay,
                          sigma_q=(2 * np.pi / cpr / np.sqrt(12) if cpr else 1e-9), **settings)
        line = [(0.0, 0.0)] * delay
        prev = (0.0, 0.0)
        rows = []
        for k in range(int(round(stop / H))):
            t = k * H
            o = e.update(t, (p.get("q[1]"), p.get("q[2]")), prev)
            rows.append((t, p.get("kappa"), o.mode, o.confidence, o.state, o.abs_kappa, o.certain))
            prev = tau                       # this sample's command
            line.append(tau)
            applied = line.pop(0)            # what reaches the plant now
            p.set({"tau[1]": applied[0], "tau[2]": applied[1]})
            p.step(t, H)
    finally:
        p.free()
    a = np.array(rows)
    return {"t": a[:, 0], "kappa": a[:, 1], "mode": a[:, 2].astype(int), "conf": a[:, 3],
            "state": a[:, 4].astype(int), "abs_kappa": a[:, 5], "certain": a[:, 6].astype(int)}


def decision(r: dict, band: float, mode_after: int) -> dict:
    """Right or wrong, |kappa| and delay (ms after the true pose left the band) of the first
    decision after the band passage."""
    after = np.flatnonzero((np.abs(r["kappa"]) > band) & (np.sign(r["kappa"]) == mode_after))
    dec = np.flatnonzero((r["mode"] != 0) & (r["state"] >= 2))
    wrong = bool(np.any((r["mode"] != 0) & (r["mode"] != np.sign(r["kappa"]))))
    if not len(after) or not len(dec):
        return {"decided": False, "wrong": wrong}
    k = int(dec[0])
    return {"decided": True, "wrong": wrong, "abs_kappa": float(abs(r["kappa"][k])),
            "delay_ms": float((k - after[0]) * H * 1e3), "mode": int(r["mode"][k])}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m controller.mode_limits", description=__doc__)
    ap.add_argument("--model-error-inertia", type=float, default=0.0,
                    help="relative error of the estimator's inertias and distal masses")
    ap.add_argument("--fit-extra", type=int, default=0, choices=(0, 1, 2),
                    help="estimator fit: 0 plain, 1 free gain, 2 free constant acceleration")
    a = ap.parse_args(argv)
    d = extracted_plant()
    print(f"estimator model inertia error {a.model_error_inertia:+.0%}, fit_extra {a.fit_extra}; "
          f"17-bit encoders, 1 sample of delay, window 20 samples")
    print("| torque (N.m) | direction | band | right | |kappa| at decision | ms after leaving the band |")
    print("|---|---|---|---|---|---|")
    for tq in (0.02, 0.1):
        for mode0 in (1, -1):
            for band in (0.02, 0.05, 0.1, 0.15):
                r = synthetic(d, mode0, (tq, -tq), 0.8, kappa_band=band,
                              inertia_error=a.model_error_inertia, fit_extra=a.fit_extra)
                if np.sign(r["kappa"][-1]) == mode0:
                    print(f"| {tq:g} | {mode0:+d} -> | {band:g} | (did not cross) | | |")
                    continue
                x = decision(r, band, -mode0)
                ok = "no (a wrong estimate)" if x["wrong"] else ("yes" if x["decided"] else "undecided")
                print(f"| {tq:g} | {mode0:+d} -> {-mode0:+d} | {band:g} | {ok} | "
                      f"{x.get('abs_kappa', float('nan')):.3f} | {x.get('delay_ms', float('nan')):.0f} |",
                      flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
