"""Experiment 6: failed crossings, and whether the assembly-mode estimator sees them.

Each cause of failure in a "barely crosses" and a "falls back" version, on the robust
trajectory + multi-model CTC scenario (its model error), with the estimator on (reaction:
stop; the estimator settings of robust-multimodel-estimator.toml, the Monte Carlo's) and, for
comparison, off. Ground truth is the plant's true kappa. Then false alarms
over a Monte Carlo of nominal crossings (experiment 4's draws, estimator on).

    python -m co_sim.failed_crossings --out results/failed_crossings [--montecarlo-samples N]
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import scenario as sc
from . import trajectory_file
from .log import FAULT_FAILED_CROSSING, Log, mode_summary
from .master import simulate

SCEN_DIR = sc.REPO_ROOT / "co_sim" / "scenarios"
BASE = SCEN_DIR / "robust-multimodel.toml"
MC_SCENARIO = SCEN_DIR / "robust-multimodel-estimator.toml"


@dataclass(frozen=True)
class Case:
    cause: str
    version: str                      # "barely crosses" or "falls back" (as intended)
    changes: dict[str, dict[str, Any]] = field(default_factory=dict)
    push_N: float = 0.0               # impulse along the uncontrollable motion t_s at the crossing
    loss_axis: int = 0                # axis that loses its torque for 30 ms at the crossing


CASES: tuple[Case, ...] = (
    Case("drive limit lowered", "barely crosses", {"actuator": {"tau_max": 0.1}}),
    Case("drive limit lowered", "falls back", {"actuator": {"tau_max": 0.03}}),
    Case("payload +100 % unknown", "barely crosses", {"model_error": {"payload": -0.5}}),
    Case("payload +100 % unknown", "falls back",
         {"model_error": {"payload": -0.5}, "actuator": {"tau_max": 0.05}}),
    Case("axis 1 loses torque 30 ms", "barely crosses", loss_axis=1),
    Case("axis 1 loses torque 30 ms", "falls back", {"actuator": {"tau_max": 0.08}}, loss_axis=1),
    Case("push along t_s at the crossing", "barely crosses", push_N=10.0),
    Case("push along t_s at the crossing", "falls back", push_N=20.0),
)
PUSH_S = 0.005  # duration of the push, centred on the planned crossing instant


def singular_direction_at_crossing(s: sc.Scenario) -> np.ndarray:
    """t_s = ez x u1 at the planned crossing (the motion of C with the actuators locked)."""
    from controller import binding
    traj = trajectory_file.read(s.trajectory_file)
    k = traj.col("kappa")
    i = int(np.flatnonzero(np.sign(k[1:]) != np.sign(k[:-1]))[0]) + 1
    _, phi = binding.igm((float(traj.col("x")[i]), float(traj.col("y")[i])))
    return np.array([-math.sin(phi[0]), math.cos(phi[0])])


# Experiment 6's singularity band: latencies run from the true pose last leaving |kappa| < 0.15,
# whatever band the estimator itself is set to (its scenario's kappa_band: the data it ignores)
REFERENCE_BAND = 0.15
WIDE_FOLLOWING_ERROR = 1.0  # rad: the following-error fault out of the way (what fault 12 sees)


def case_scenario(case: Case, estimator: bool, passive_sensor: bool = False,
                  following_error_max: float | None = None, **settings: Any) -> sc.Scenario:
    """The base scenario with the case's changes, its scripted disturbances and the estimator
    (the Monte Carlo scenario's estimator settings, overridden by settings; following_error_max:
    the controller's limit of fault 5 instead of the scenario's)."""
    base = sc.load(BASE)
    raw = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.raw.items()}
    for section, values in case.changes.items():
        raw.setdefault(section, {}).update(values)
    if following_error_max is not None:
        raw.setdefault("controller", {})["following_error_max"] = following_error_max
    raw["estimator"] = {**sc.load(MC_SCENARIO).raw["estimator"], "enabled": estimator,
                        "reaction": "stop", "passive_sensor": passive_sensor, **settings}
    dist = []
    if case.push_N:
        f = case.push_N * singular_direction_at_crossing(base)
        dist += [{"input": n, "value": float(v), "start": -PUSH_S / 2, "duration": PUSH_S,
                  "relative_to": "crossing"} for n, v in (("fext.x", f[0]), ("fext.y", f[1]))]
    if case.loss_axis:
        dist.append({"input": f"torque_scale[{case.loss_axis}]", "value": 0.0, "start": -0.015,
                     "duration": 0.03, "relative_to": "crossing"})
    raw["disturbance"] = dist
    raw["name"] = f"{case.cause} / {case.version}"
    return sc.parse(raw, f"{BASE} ({raw['name']})", base_dir=SCEN_DIR)


def truth(log: Log) -> dict[str, Any]:
    """What really happened, from the plant's kappa: the crossing failed when the robot is not
    in the planned final mode at the first fault (or at the end, without one): a robot stopped
    by a fault before it crossed, or one that fell back, or one pushed into the wrong mode."""
    t, k, kr, fault = log["t"], log["kappa"], log["kappa_ref"], log["fault_code"]
    first_fault = np.flatnonzero(fault != 0)
    end = int(first_fault[0]) if len(first_fault) else len(t) - 1
    planned = int(np.sign(kr[-1]))
    return {"failed": bool(np.sign(k[end]) != planned), "at_s": float(t[end]),
            "true_mode_final": int(np.sign(k[-1])),
            # the controller's belief at the fault (or just before: most faulted steps report none)
            "belief": int(log["mode_est"][end] or log["mode_est"][max(end - 1, 0)])}


def certain_lead(log: Log, certain_kappa: float) -> float:
    """How far the reference's kappa got past 0 (into the other mode) while the robot was still
    certainly in its start mode: its true |kappa| above the estimator's certainty bound
    (certain_kappa + 3x the largest |kappa| step of the last 3 samples) since the start. The
    certain rule's margin must exceed this on a crossing that succeeds."""
    a, kr = np.abs(log["kappa"]), log["kappa_ref"]
    steps = np.abs(np.diff(a, prepend=a[0]))
    recent = np.maximum(steps, np.maximum(np.roll(steps, 1), np.roll(steps, 2)))
    lost = np.flatnonzero(a <= certain_kappa + 3 * recent)
    end = int(lost[0]) if len(lost) else len(a)
    other = np.sign(kr[:end]) == -np.sign(log["kappa"][0])
    return float(np.max(np.abs(kr[:end][other]))) if other.any() else 0.0


def evaluate(case: Case, **settings: Any) -> dict[str, Any]:
    """Run a case with the estimator on and off; the per-scenario figures of experiment 6."""
    row: dict[str, Any] = {"cause": case.cause, "version": case.version}
    for est in (True, False):
        s = case_scenario(case, est, **settings)
        res = simulate(s)
        log, sm = res.log, res.summary
        band = s.estimator["kappa_band"]
        tr = truth(log)
        hits = np.flatnonzero(log["fault_code"] == FAULT_FAILED_CROSSING)
        detected = bool(len(hits))
        k = int(hits[0]) if detected else -1
        # a detection is false when the robot was in the reference's mode at that instant
        false_alarm = detected and np.sign(log["kappa"][k]) == np.sign(log["kappa_ref"][k])
        key = "on" if est else "off"
        ref = mode_summary(log, REFERENCE_BAND)
        row[key] = {
            "failed": tr["failed"], "detected": detected, "false_alarm": bool(false_alarm),
            "latency_ms": ref["failed_crossing_latency_ms"],
            "latency_from": ref["failed_crossing_latency_from"],
            # the summary's: from the estimator's own band
            "latency_own_band_ms": sm["failed_crossing_latency_ms"],
            "peak_torque_Nm": sm["max_abs_torque_Nm"], "first_fault_code": sm["first_fault_code"],
            "true_mode_final": tr["true_mode_final"],
            "mode_estimate_final": sm["mode_estimate_final"], "belief": tr["belief"],
            "min_abs_kappa": sm["min_abs_kappa"],
        }
        if est:
            row["log"] = {c: log[c] for c in ("t", "kappa", "kappa_ref", "mode_est", "mode_conf")}
            row["band"] = band
    # the hardware answer: an encoder on distal joint 1 (the mode read, no estimator)
    res = simulate(case_scenario(case, False, passive_sensor=True, **settings))
    sm, ref = res.summary, mode_summary(res.log, REFERENCE_BAND)
    row["sensor"] = {"detected": sm["failed_crossing_detected"],
                     "latency_ms": ref["failed_crossing_latency_ms"],
                     "latency_from": ref["failed_crossing_latency_from"],
                     "first_fault_code": sm["first_fault_code"]}
    # what fault 12 alone sees: the following-error fault out of the way
    for key, est, sens in (("wide_estimator", True, False), ("wide_sensor", False, True)):
        s = case_scenario(case, est, passive_sensor=sens,
                          following_error_max=WIDE_FOLLOWING_ERROR, **settings)
        res = simulate(s)
        sm, ref = res.summary, mode_summary(res.log, REFERENCE_BAND)
        row[key] = {"first_fault_code": sm["first_fault_code"],
                    "latency_ms": ref["failed_crossing_latency_ms"],
                    "latency_from": ref["failed_crossing_latency_from"]}
    # the same without the certain rule (margin 1): how far the reference leads a robot that is
    # still certain, unstopped
    s = case_scenario(case, False, following_error_max=WIDE_FOLLOWING_ERROR, **settings)
    row["certain_lead"] = certain_lead(simulate(s).log, s.estimator["certain_kappa"])
    return row


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """True kappa, reference kappa, estimated mode and confidence over time, per scenario."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(rows)
    fig, axes = plt.subplots(n // 2, 2, figsize=(12, 2.4 * (n // 2)), sharex=True, squeeze=False)
    for ax, r in zip(axes.T.flat, rows):
        L = r["log"]
        ax.plot(L["t"], L["kappa"], "k", label="true kappa (plant)")
        ax.plot(L["t"], L["kappa_ref"], "k:", label="reference kappa")
        ax.step(L["t"], 0.8 * L["mode_est"], "C0", where="post", label="mode estimate x 0.8")
        ax.plot(L["t"], L["mode_conf"], "C1", alpha=0.7, label="confidence")
        ax.axhspan(-REFERENCE_BAND, REFERENCE_BAND, color="0.95")
        ax.axhspan(-r["band"], r["band"], color="0.88")
        ax.set_title(f"{r['cause']}: {r['version']}", fontsize=9)
        ax.set_ylim(-1.1, 1.1)
        ax.set_xlim(0.05, 0.45)
    axes[0, 0].legend(fontsize=7, loc="lower left")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def montecarlo_false_alarms(out: Path, samples: int, scenario: Path = MC_SCENARIO) -> dict[str, Any]:
    """Experiment 4's draws of model error on the nominal robust crossing with the estimator
    on: a false alarm is a failed-crossing fault on a run that crossed."""
    from .montecarlo import load_samples, sweep
    shutil.rmtree(out, ignore_errors=True)
    sweep([scenario], out, samples, progress=False)
    name = sc.load(scenario).name
    ss = load_samples(out, name, samples)
    crossed = [s for s in ss if s["crossed"]]
    alarms = [s for s in crossed if s["failed_crossing_detected"]]
    planned = int(np.sign(trajectory_file.read(sc.load(scenario).trajectory_file).col("kappa")[-1]))
    wrong_final = [s for s in crossed if s["mode_estimate_final"] not in (0, None, planned)]
    return {"samples": len(ss), "crossed": len(crossed), "false_alarms": len(alarms),
            "false_alarm_samples": [s["sample"] for s in alarms],
            "undecided_final": sum(1 for s in ss if s["mode_estimate_final"] == 0),
            "wrong_final_estimate": len(wrong_final)}


def _lat(d: dict[str, Any]) -> str:
    """Latency with where it runs from: b = the true pose's band exit, r = the reference's kappa = 0."""
    if d["latency_ms"] is None:
        return "-"
    return f"{d['latency_ms']:.3g} {'b' if d['latency_from'] == 'band exit' else 'r'}"


def _own(d: dict[str, Any], band: float) -> str:
    """The latency from the estimator's own band exit, when that band is not the reference one."""
    if d["latency_own_band_ms"] is None or band == REFERENCE_BAND:
        return ""
    return f" ({d['latency_own_band_ms']:.3g} from abs(kappa) < {band:g})"


def _f(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def section(out: Path, montecarlo_samples: int, mc_scenario: Path = MC_SCENARIO,
            **settings: Any) -> list[str]:
    """Run experiment 6 into out/ and return its report section (markdown lines); settings
    override the scenario's [estimator] keys (e.g. window)."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [evaluate(c, **settings) for c in CASES]
    est = case_scenario(CASES[0], True, **settings).estimator
    window = est["window"]
    plot(rows, out / "failed_crossings.png")
    band = rows[0]["band"]
    lines = ["## Experiment 6: failed crossings and the assembly-mode estimator", "",
             "Robust trajectory + multi-model CTC with the model error above, 17-bit encoders, one "
             f"sample of delay; estimator window {window} samples, fit_extra {est['fit_extra']}, "
             f"decision {est['decision']}, "
             "undecided for |kappa| < "
             f"{band:g}, reaction stop. *failed*: the plant's true mode is not the planned final one "
             "at the first fault (or at the end without one). *latency* (ms): from the true "
             f"|kappa| last leaving {REFERENCE_BAND:g} (the experiment's singularity band, whatever the "
             f"estimator's own) to the failed-crossing fault (b), or, for a pose that "
             f"never entered the band or is still in it at the fault, from the reference's kappa = 0 "
             "crossing (r; the certain rule: |kappa| never came near 0, so the mode is known, and "
             f"fault 12 trips once the reference is {est['certain_margin']:g} past 0 unless the "
             f"robot would reach 0 within {est['certain_horizon'] * 1e3:g} ms at its |kappa| rate). "
             "*false alarm*: that fault "
             "while the robot was in the reference's mode. Estimator off: the controller takes the "
             "DGM branch closest to the reference; its mode belief (just before a fault, else at the end) is "
             "shown. A detection (fault 12) stops the robot: its final mode is where it coasted to.", "",
             "| cause | version | failed (truth) | detected | latency (ms) | false alarm | "
             "first fault | peak demanded torque (N.m) | true final mode | estimate at fault/end | "
             "estimator off: first fault / belief / peak torque | passive-joint sensor: first fault "
             f"(latency) | following error limit {WIDE_FOLLOWING_ERROR:g} rad: estimator / sensor first "
             "fault (latency) | reference past kappa = 0 while the robot is certain (no fault 5/12) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a, b = r["on"], r["off"]
        lines.append(f"| {r['cause']} | {r['version']} | {_f(a['failed'])} | {_f(a['detected'])} | "
                     f"{_lat(a)}{_own(a, band)} | {_f(a['false_alarm'])} | {a['first_fault_code']} | "
                     f"{_f(a['peak_torque_Nm'])} | {a['true_mode_final']:+d} | "
                     f"{a['belief']:+d} | {b['first_fault_code']} / "
                     f"{b['belief']:+d} / {_f(b['peak_torque_Nm'])} | "
                     f"{r['sensor']['first_fault_code']} ({_lat(r['sensor'])}) | "
                     f"{r['wide_estimator']['first_fault_code']} ({_lat(r['wide_estimator'])}) / "
                     f"{r['wide_sensor']['first_fault_code']} ({_lat(r['wide_sensor'])}) | "
                     f"{r['certain_lead']:.3f} |")
    lines += ["", "Fault codes: 0 none, 5 following error, 12 failed crossing.", "",
              "![failed crossings](failed_crossings.png)", ""]
    if montecarlo_samples > 0:
        mc = montecarlo_false_alarms(out / "montecarlo", montecarlo_samples, mc_scenario)
        lines += [f"False alarms over the Monte Carlo of nominal crossings ({mc['samples']} samples; "
                  "`make demo` runs 50, `make montecarlo` the full 200, "
                  f"of experiment 4's model-error draws, scenario {mc_scenario.name}): "
                  f"{mc['false_alarms']} false alarm(s) among {mc['crossed']} runs that crossed; "
                  f"{mc['undecided_final']} run(s) ended undecided, {mc['wrong_final_estimate']} crossed run(s) "
                  f"ended with the wrong estimate.", ""]
        (out / "montecarlo_false_alarms.json").write_text(json.dumps(mc, indent=2) + "\n")
    # what any detector could do with the same information (imported here: it imports this module)
    from . import mode_detectability as md
    result = md.run(min(montecarlo_samples, md.MONTECARLO_MAX), mc_scenario, **settings)
    md.plot(result, out / "mode_detectability.png")
    bound = md.summary(result)
    (out / "mode_detectability.json").write_text(json.dumps(bound, indent=2) + "\n")
    lines += ["### The ideal-detector bound (co_sim/mode_detectability.py)", "", md.render(bound), "",
              "![mode detectability](mode_detectability.png)", ""]
    table = [{k: v for k, v in r.items() if k != "log"} for r in rows]
    (out / "failed_crossings.json").write_text(json.dumps(table, indent=2) + "\n")
    (out / "REPORT.md").write_text("\n".join(lines) + "\n")
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m co_sim.failed_crossings", description=__doc__)
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--montecarlo-samples", type=int, default=0)
    p.add_argument("--window", type=int, help="estimator window, samples (default: the scenario's)")
    p.add_argument("--fit-extra", type=int, choices=(0, 1, 2, 3),
                   help="estimator fit (default: the scenario's): 0 plain, 1 gain, 2 constant "
                        "acceleration, 3 calibrated torque offset")
    p.add_argument("--kappa-band", type=float,
                   help="the estimator's band (default: the scenario's); latencies still run from "
                        f"abs(kappa) < {REFERENCE_BAND:g}")
    p.add_argument("--certain-margin", type=float,
                   help="reference past kappa = 0 that trips fault 12 when the mode is certain")
    p.add_argument("--applied-torque", action=argparse.BooleanOptionalAction, default=None,
                   help="the estimator takes the measured applied torque (the plant's tauActed), "
                        "not its delayed commands (default: the scenario's)")
    p.add_argument("--decision", choices=("window", "sequential"),
                   help="the estimator's decision after the band (default: the scenario's): the full "
                        "window's fit, or a fit that grows sample by sample from the band exit")
    p.add_argument("--montecarlo-scenario", type=Path, default=MC_SCENARIO,
                   help=f"scenario of the false-alarm Monte Carlo (default {MC_SCENARIO.name})")
    a = p.parse_args(argv)
    over = {k: v for k, v in (("window", a.window), ("fit_extra", a.fit_extra),
                              ("kappa_band", a.kappa_band),
                              ("certain_margin", a.certain_margin),
                              ("applied_torque", a.applied_torque),
                              ("decision", a.decision)) if v is not None}
    section(a.out, a.montecarlo_samples, a.montecarlo_scenario, **over)
    print(f"wrote {a.out / 'REPORT.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
