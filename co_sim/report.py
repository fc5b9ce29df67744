"""`make demo`: experiments 1-3 and 5 (and a small Monte Carlo) into one markdown report."""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fivebar_params  # noqa: E402

from . import scenario as sc  # noqa: E402
from . import trajectory_file  # noqa: E402
from .master import plant_params, simulate, tau_max  # noqa: E402
from .outputs import write_outputs  # noqa: E402

SCEN_DIR = Path(__file__).resolve().parent / "scenarios"
EXPERIMENTS = (("1", "naive"), ("2", "criterion-full"), ("3", "robust-multimodel"))
BAND_STUDY = (0.05, 0.1, 0.15, 0.2, 0.3)  # kappa_off values (kappa_on = kappa_off + 0.05)


IDEAL_FIT_BAND = 0.03  # |kappa| below which the ideal torque is fitted by a + b kappa + c / kappa
KAPPA_SINGULAR = 1e-9  # below: the full model is 0/0 in floating point (value by continuity only)


def ideal_torques(path: Path, params: fivebar_params.Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, tau (n, 2), kappa) of the exact full inverse dynamics along a trajectory file;
    NaN at samples with |kappa| < KAPPA_SINGULAR, where the inverse cannot be evaluated."""
    from controller import binding

    tr = trajectory_file.read(path)
    tau = np.full((len(tr.data), 2), np.nan)
    for i, row in enumerate(tr.data):
        if abs(row[13]) < KAPPA_SINGULAR:
            continue
        p, pd, pdd = binding.state_from_cartesian(row[1:3], row[3:5], row[5:7], params)
        try:
            tau[i] = binding.tau_full(p, pd, pdd, params)
        except binding.ControllerError:
            pass
    return tr.col("t"), tau, tr.col("kappa")


def singular_coefficient(tau: np.ndarray, kappa: np.ndarray, band: float = IDEAL_FIT_BAND) -> np.ndarray:
    """c per axis of the least-squares fit tau = a + b kappa + c / kappa over the samples with
    |kappa| < band: the strength of the 1/kappa divergence (0 when the criterion holds)."""
    ok = (np.abs(kappa) < band) & np.all(np.isfinite(tau), axis=1)
    if ok.sum() < 4:
        raise ValueError(f"only {ok.sum()} samples with |kappa| < {band}: cannot fit")
    k = kappa[ok]
    A = np.column_stack((np.ones_like(k), k, 1.0 / k))
    coef, *_ = np.linalg.lstsq(A, tau[ok], rcond=None)
    return coef[2]


def plot_ideal_torques(traj_dir: Path, params: fivebar_params.Params, out: Path
                       ) -> dict[str, tuple[float, float, float]]:
    """Experiment 1's figure: |ideal torque| along the planner's three trajectories, in time and
    against |kappa| with the fitted a + c/kappa law; returns per trajectory (peak at the
    samples, 1/kappa coefficient c, |kappa| below which c/|kappa| exceeds tau_max)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    peaks = {}
    kk = np.logspace(-6, np.log10(0.03), 100)
    for v, color in (("naive", "tab:blue"), ("criterion", "tab:orange"), ("robust", "tab:green")):
        t, tau, kappa = ideal_torques(traj_dir / f"{v}.csv", params)
        mag = np.max(np.abs(tau), axis=1)  # NaN at the skipped samples
        coef = singular_coefficient(tau, kappa)
        c = float(np.max(np.abs(coef)))
        peaks[v] = (float(np.nanmax(mag)), c, c / params.tau_max)
        ax1.semilogy(t, mag, color=color, label=f"{v} (peak {peaks[v][0]:.3g} N.m at the samples)")
        band = (np.abs(kappa) < 0.03) & np.isfinite(mag)
        ax2.loglog(np.abs(kappa[band]), mag[band], "o", color=color, ms=4, label=f"{v}: samples")
        ax2.loglog(kk, c / kk, "--", color=color, lw=1, label=f"{v}: c/|kappa|, c = {c:.2g} N.m")
    for ax in (ax1, ax2):
        ax.axhline(params.tau_max, color="r", ls=":", label="drive limit")
    ax1.set_ylim(1e-4, 1e2)
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("max_i |tau_i| ideal (N.m)")
    ax1.legend(loc="lower center", fontsize=8)
    ax2.set_ylim(1e-6, 1e3)
    ax2.set_xlabel("|kappa|")
    ax2.set_ylabel("max_i |tau_i| ideal (N.m)")
    ax2.legend(loc="upper right", fontsize=7)
    fig.suptitle("Ideal torques (exact full inverse dynamics) along the planned trajectories")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return peaks


def ideal_torque_figures(peaks: dict[str, tuple[float, float, float]], params: fivebar_params.Params
                         ) -> dict[str, Any]:
    """plot_ideal_torques' numbers as the docs' figures take them (ideal_torques.json)."""
    return {"tau_max_Nm": params.tau_max, "fit_band": IDEAL_FIT_BAND, "trajectories": {
        v: {"peak_Nm": p, "c_Nm": c, "kappa_limit": k} for v, (p, c, k) in peaks.items()}}


def band_study(out: Path) -> list[dict[str, Any]]:
    """Robust trajectory + multi-model CTC for several band widths, same model error."""
    base = sc.load(SCEN_DIR / "robust-multimodel.toml")
    rows = []
    for k_off in BAND_STUDY:
        s = base.with_changes("controller", kappa_off=k_off, kappa_on=k_off + 0.05)
        sm = simulate(s).summary
        rows.append({"kappa_off": k_off, "kappa_on": k_off + 0.05, **{k: sm[k] for k in (
            "success", "crossed", "max_tracking_error_mm", "max_abs_torque_Nm", "saturated_fraction")}})
    (out / "band_study.json").write_text(json.dumps(rows, indent=2) + "\n")
    return rows


def matrix_study(out: Path) -> list[dict[str, Any]]:
    """Every trajectory x every controller variant, same model error and sensors as exp. 3."""
    base = sc.load(SCEN_DIR / "robust-multimodel.toml")
    rows = []
    for traj in ("naive", "criterion", "robust"):
        for variant in ("full", "multimodel", "simplified"):
            s = sc.parse({**base.raw, "trajectory": {"variant": traj},
                          "controller": {**base.raw["controller"], "variant": variant}},
                         f"{base.source} ({traj} x {variant})")
            sm = simulate(s).summary
            rows.append({"trajectory": traj, "controller": variant, **{k: sm[k] for k in (
                "success", "crossed", "max_tracking_error_mm", "max_abs_torque_Nm",
                "saturated_fraction")}})
    (out / "matrix_study.json").write_text(json.dumps(rows, indent=2) + "\n")
    return rows


def _fmt(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def demo(out: Path, montecarlo_samples: int = 0) -> Path:
    """Run the experiments, write their folders and out/REPORT.md; returns the report path."""
    out.mkdir(parents=True, exist_ok=True)
    scens = {name: sc.load(SCEN_DIR / f"{name}.toml") for _, name in EXPERIMENTS}  # all checked first
    params = fivebar_params.load()
    lines = ["# Co-simulation report: crossing a Type 2 singularity", "",
             "Plant FMU (SUNDIALS; its default solver.method) driven by fmpy at 1 kHz, controller = the C library "
             "through its binding; controller model off by the scenario's relative errors, "
             "17-bit encoders, one sample of delay. Produced by `make demo` "
             "(`python -m co_sim demo`).", ""]

    c3 = scens["robust-multimodel"]
    try:
        from controller.gains import analyse
        g = analyse(c3.controller["wn"], c3.controller["zeta"], c3.simulation["period"],
                    c3.sensor["delay_steps"])
        lines += [f"Outer loop wn = {g.wn:g} rad/s, zeta = {g.zeta:g} at {1 / g.ts:g} Hz with "
                  f"{g.delay_samples} sample(s) of delay (controller.gains, python-control): gain "
                  f"margin {g.gain_margin_db:.1f} dB, phase margin {g.phase_margin_deg:.1f} deg, "
                  f"delay margin {g.delay_margin_s * 1e3:.2f} ms.", ""]
    except ImportError as e:
        lines += [f"(gain margins not available: {e})", ""]
    me = c3.model_error
    lines += [f"Model error of the controller (all three experiments): inertias {me.inertia:+.0%}, "
              f"payload {me.payload:+.0%}, friction {me.friction:+.0%}.", ""]

    peaks = plot_ideal_torques(sc.TRAJECTORY_DIR, params, out / "ideal_torques.png")
    (out / "ideal_torques.json").write_text(json.dumps(ideal_torque_figures(peaks, params), indent=2) + "\n")
    lines += ["## Experiment 1: ideal torques along the planned trajectories", "",
              "Exact full inverse dynamics at the trajectories' 1 ms samples (a sample that lands "
              f"within |kappa| < {KAPPA_SINGULAR:g} of the singularity is skipped: 0/0 there). The "
              "naive one grows like 1/kappa, so its peak is set by how close a sample gets to "
              "kappa = 0; the criterion ones stay bounded. c is the fitted 1/kappa coefficient "
              f"(tau = a + b kappa + c / kappa for |kappa| < {IDEAL_FIT_BAND:g}): the ideal torque exceeds the "
              "drive limit for |kappa| < c / tau_max.", "",
              "| trajectory | peak ideal torque at the samples (N.m) | c (N.m) | |kappa| where c/|kappa| = tau_max |",
              "|---|---|---|---|"]
    lines += [f"| {v} | {p:.4g} | {c:.3g} | {k:.3g} |" for v, (p, c, k) in peaks.items()]
    lines += ["", "![ideal torques](ideal_torques.png)", ""]

    keys = ("crossed", "success", "max_tracking_error_mm", "final_error_mm", "max_abs_torque_Nm",
            "saturated_fraction", "first_fault_code", "real_time_factor")
    lines += ["## Experiments 1-3 in closed loop", "",
              "| exp | scenario | controller | trajectory | " + " | ".join(keys) + " |",
              "|---|---|---|---|" + "---|" * len(keys)]
    for exp, name in EXPERIMENTS:
        s = scens[name]
        res = simulate(s)
        write_outputs(res.log, res.summary, out / name, plant_params(s), tau_max(s))
        sm = res.summary
        lines.append(f"| {exp} | {name} | {sm['controller']} | {sm['trajectory']} | "
                     + " | ".join(_fmt(sm[k]) for k in keys) + " |")
    lines.append("")
    for _, name in EXPERIMENTS:
        lines += [f"### {name}", "", f"![torques]({name}/torques.png) ![kappa]({name}/kappa.png)",
                  f"![cartesian]({name}/cartesian_tracking.png) ![crossing]({name}/crossing.gif)", ""]

    rows = band_study(out)
    lines += ["## Band width of the multi-model law (robust trajectory, same model error)", "",
              "| kappa_off | kappa_on | success | crossed | max tracking error (mm) | "
              "peak demanded torque (N.m) | saturated fraction |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['kappa_off']:.2f} | {r['kappa_on']:.2f} | {r['success']} | {r['crossed']} | "
              f"{_fmt(r['max_tracking_error_mm'])} | {_fmt(r['max_abs_torque_Nm'])} | "
              f"{r['saturated_fraction']:.3f} |" for r in rows]
    lines.append("")

    rows = matrix_study(out)
    lines += ["## Which part buys the crossing: trajectory x controller (same model error)", "",
              "| trajectory | controller | success | crossed | max tracking error (mm) | "
              "peak demanded torque (N.m) | saturated fraction |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['trajectory']} | {r['controller']} | {r['success']} | {r['crossed']} | "
              f"{_fmt(r['max_tracking_error_mm'])} | {_fmt(r['max_abs_torque_Nm'])} | "
              f"{r['saturated_fraction']:.3f} |" for r in rows]
    lines.append("")

    lines += workspace_section(out)

    from .failed_crossings import section as failed_crossings_section  # experiment 6
    lines += [ln.replace("](failed_crossings.png)", "](failed_crossings/failed_crossings.png)")
              .replace("](mode_detectability.png)", "](failed_crossings/mode_detectability.png)")
              for ln in failed_crossings_section(out / "failed_crossings", montecarlo_samples)]

    if montecarlo_samples > 0:
        from .montecarlo import sweep, table_markdown
        shutil.rmtree(out / "montecarlo", ignore_errors=True)  # the report is always fresh
        agg = sweep([SCEN_DIR / "criterion-full.toml", SCEN_DIR / "robust-multimodel.toml"],
                    out / "montecarlo", montecarlo_samples, progress=False)
        lines += ["## Experiment 4: Monte Carlo over model errors (small; `make montecarlo` "
                  "runs the full one)", "", table_markdown(agg), "",
                  "![montecarlo](montecarlo/montecarlo.png)", ""]
    report = out / "REPORT.md"
    report.write_text("\n".join(lines) + "\n")
    return report


def workspace_section(out: Path) -> list[str]:
    """Experiment 5: the planner's workspace map (area with one assembly mode vs both)."""
    from .workspace import workspace_figure
    try:
        fig, text = workspace_figure(out / "workspace.png")
    except ImportError as e:  # the planner's map is a separate part: say so, keep the rest
        print(f"demo: experiment 5 skipped: {e}", file=sys.stderr)
        return ["## Experiment 5: workspace gain", "", f"NOT PRODUCED: {e}", ""]
    return ["## Experiment 5: workspace gain", "", text, "", f"![workspace]({fig.name})", ""]
