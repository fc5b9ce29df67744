"""Outer-loop gain design for the computed-torque controller, in the sampled loop.

With an exact model, CTC leaves one double integrator per axis, qdd = v, with
v = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q), Kp = wn^2, Kd = 2 zeta wn. The
loop here is what the controller really sees: the torque is held by a ZOH over
one period Ts, applied one sample late (computation/communication delay), and
q, qd are sampled. Loop transfer broken at the plant input:

    L(z) = z^-d [Kp Ts^2 (z + 1) / (2 (z - 1)^2) + Kd Ts / (z - 1)]

(the ZOH equivalents of 1/s^2 for the position and 1/s for the velocity).
Margins come from python-control; the delay margin is PM / w_crossover.

    .venv/bin/python -m controller.gains --wn 60 --zeta 1
    .venv/bin/python -m controller.gains --design --pm 45
"""
from __future__ import annotations

import argparse
import json
import math
import warnings
from dataclasses import asdict, dataclass

import control
import numpy as np


class GainError(ValueError):
    """Gains or loop settings that cannot be designed or analysed."""


@dataclass(frozen=True)
class GainDesign:
    """Gains and the sampled loop's margins."""

    wn: float
    zeta: float
    kp: float
    kd: float
    ts: float
    delay_samples: int
    gain_margin: float          # factor (inf if none)
    gain_margin_db: float
    phase_margin_deg: float
    crossover_rad_s: float      # gain crossover frequency
    delay_margin_s: float       # extra delay the loop tolerates
    stable: bool
    max_pole_radius: float      # largest closed-loop pole modulus (< 1 = stable)


def loop_transfer(kp: float, kd: float, ts: float = 1e-3, delay_samples: int = 1) -> control.TransferFunction:
    """L(z) of one axis: PD on a ZOH double integrator with delay_samples of delay."""
    _check_positive(kp=kp, kd=kd, ts=ts)
    if delay_samples < 0 or int(delay_samples) != delay_samples:
        raise GainError(f"delay_samples = {delay_samples!r}: must be an integer >= 0")
    # one fraction (no pole-zero pairs to cancel numerically)
    num = np.polyadd(np.array([kp * ts * ts / 2, kp * ts * ts / 2]), np.array([kd * ts, -kd * ts]))
    den = np.polymul([1.0, -2.0, 1.0], np.concatenate(([1.0], np.zeros(int(delay_samples)))))
    return control.tf(num, den, ts)


def _check_positive(**values: float) -> None:
    for name, v in values.items():
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise GainError(f"{name} = {v!r}: must be a finite number > 0")


def analyse(wn: float, zeta: float = 1.0, ts: float = 1e-3, delay_samples: int = 1) -> GainDesign:
    """Kp = wn^2, Kd = 2 zeta wn, and the margins of the sampled loop."""
    _check_positive(wn=wn, zeta=zeta, ts=ts)
    kp, kd = wn * wn, 2 * zeta * wn
    L = loop_transfer(kp, kd, ts, delay_samples)
    with warnings.catch_warnings():  # python-control notes when it switches to its 'frd' method
        warnings.filterwarnings("ignore", message="stability_margins", category=UserWarning)
        gm, pm, _wcg, wcp = control.margin(L)
    cl = control.feedback(L, 1)
    radius = float(np.max(np.abs(control.poles(cl))))
    gm = float(gm) if gm is not None and np.isfinite(gm) else math.inf
    pm = float(pm)
    wcp = float(wcp)
    dm = math.radians(pm) / wcp if wcp > 0 and pm > 0 else 0.0
    return GainDesign(wn=wn, zeta=zeta, kp=kp, kd=kd, ts=ts, delay_samples=int(delay_samples),
                      gain_margin=gm, gain_margin_db=20 * math.log10(gm) if gm > 0 else -math.inf,
                      phase_margin_deg=pm, crossover_rad_s=wcp, delay_margin_s=dm,
                      stable=radius < 1.0, max_pole_radius=radius)


def design(zeta: float = 1.0, pm_min_deg: float = 45.0, gm_min_db: float = 6.0, ts: float = 1e-3,
           delay_samples: int = 1) -> GainDesign:
    """Largest wn whose sampled loop is stable with at least the given margins (bisection)."""
    _check_positive(zeta=zeta, pm_min_deg=pm_min_deg, gm_min_db=gm_min_db, ts=ts)

    def ok(wn: float) -> bool:
        d = analyse(wn, zeta, ts, delay_samples)
        return d.stable and d.phase_margin_deg >= pm_min_deg and d.gain_margin_db >= gm_min_db

    lo, hi = 1.0, 0.5 * math.pi / ts  # Nyquist bounds any useful bandwidth
    if not ok(lo):
        raise GainError(f"no wn >= 1 rad/s meets PM >= {pm_min_deg} deg, GM >= {gm_min_db} dB")
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return analyse(lo, zeta, ts, delay_samples)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m controller.gains", description=__doc__.split("\n")[0])
    ap.add_argument("--wn", type=float, default=60.0, help="natural frequency, rad/s")
    ap.add_argument("--zeta", type=float, default=1.0)
    ap.add_argument("--ts", type=float, default=1e-3, help="sample period, s")
    ap.add_argument("--delay", type=int, default=1, help="delay in samples")
    ap.add_argument("--design", action="store_true", help="largest wn meeting --pm/--gm")
    ap.add_argument("--pm", type=float, default=45.0, help="minimum phase margin, deg")
    ap.add_argument("--gm", type=float, default=6.0, help="minimum gain margin, dB")
    a = ap.parse_args(argv)
    try:
        d = (design(a.zeta, a.pm, a.gm, a.ts, a.delay) if a.design
             else analyse(a.wn, a.zeta, a.ts, a.delay))
    except GainError as e:
        ap.error(str(e))
    print(json.dumps(asdict(d), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
