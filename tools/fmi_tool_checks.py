"""Run the built FMUs and the SSP in third-party FMI tools built OUTSIDE the repository and
print the results as the Markdown table of plant_fmu/README.md ("Known limits per tool").

    .venv/bin/python tools/fmi_tool_checks.py [--fmusim EXE] [--fmucheck EXE] [--omsimulator EXE]
        [--ssp FILE.ssp ...]

A tool not given is reported as not run. fmpy (a project dependency) always runs. The plant's
inputs fext.x, fext.y and output tauActed are checked through fmusim's --input-file (inputs
sampled on the communication grid). The reference of every comparison is fmpy's run of the
same FMU (fmpy.simulate_fmu) or, for the SSP, `co_sim ssp-run` (co_sim.ssp.run_ssp) and the
co-simulation with delay_steps = 0. The
SSPs are by default the one co_sim/tests/test_ssp.py runs (plant + controller on the
straight line through kappa = 0 of co_sim/tests/conftest.py, line_trajectory) and the one
`make ssp-cosim` ships, build/ssp/FiveBarSystem.ssp (robust trajectory), when it is built.
"""
from __future__ import annotations

import argparse
import io
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
FMUS = ROOT / "build" / "fmu"
PLANTS = ["FiveBar.fmu", "FiveBar-fmi3.fmu"]
CONTROLLERS = ["FiveBarController.fmu", "FiveBarController-fmi3.fmu"]
# the free crossing of plant_fmu/tests/conftest.py (kappa changes sign within 0.5 s)
FREE = {"qd0[1]": 1.0, "qd0[2]": -1.0, "friction.fv": 0.0, "friction.fc": 0.0}
STOP, DT = 0.5, 1e-3
PLANT_INPUTS = ("tau[1]", "tau[2]", "fext.x", "fext.y")


def fmpy_kappa(fmu: Path) -> np.ndarray:
    from fmpy import simulate_fmu
    return simulate_fmu(str(fmu), stop_time=STOP, output_interval=DT, output=["kappa"],
                        start_values=FREE)["kappa"]


def check_fmpy() -> list[tuple[str, str, str]]:
    from fmpy.validation import validate_fmu
    rows = []
    for f in PLANTS + CONTROLLERS:
        problems = validate_fmu(str(FMUS / f))
        rows.append(("fmpy", f"validate_fmu {f}", "valid" if not problems else "; ".join(problems)))
    k = fmpy_kappa(FMUS / PLANTS[0])
    rows.append(("fmpy", f"simulate_fmu {PLANTS[0]}, free crossing 0.5 s",
                 f"kappa {k[0]:.4f} -> {k[-1]:.4f} (sign change: {np.sign(k[0]) != np.sign(k[-1])})"))
    return rows


def check_fmusim(exe: Path, work: Path) -> list[tuple[str, str, str]]:
    rows = []
    for f in PLANTS:
        for extra in ([], ["--set-stop-time"], ["--event-mode-used"] if "fmi3" in f else None):
            if extra is None:
                continue
            out = work / f"fmusim-{f}-{len(extra)}.csv"
            cmd = [str(exe), "--interface-type", "cs", "--stop-time", str(STOP),
                   "--output-interval", str(DT), "--output-file", str(out), *extra]
            for k, v in FREE.items():
                cmd += ["--start-value", k, str(v)]
            r = subprocess.run(cmd + [str(FMUS / f)], capture_output=True, text=True, timeout=600)
            what = f"{f} cs {' '.join(extra) or '(defaults)'}, free crossing"
            if r.returncode != 0 or not out.exists():
                rows.append(("fmusim", what, f"FAILED exit {r.returncode}: {r.stderr.strip()[-200:]}"))
                continue
            got = np.genfromtxt(out, delimiter=",", names=True)["kappa"]
            diff = np.max(np.abs(got - fmpy_kappa(FMUS / f)))
            rows.append(("fmusim", what, f"runs; kappa = fmpy's to {diff:.1e}"))
        rows += check_fmusim_inputs(exe, FMUS / f, work)
    for f in CONTROLLERS:
        out = work / f"fmusim-{f}.csv"
        r = subprocess.run([str(exe), "--interface-type", "cs", "--stop-time", str(STOP),
                            "--output-interval", str(DT), "--output-file", str(out), str(FMUS / f)],
                           capture_output=True, text=True, timeout=600)
        rows.append(("fmusim", f"{f} cs (inputs left at 0)",
                     "runs" if r.returncode == 0 else f"FAILED exit {r.returncode}"))
        rows.append(("fmusim", f"{f} cs, crossingState (Enumeration) at the start pose, estimator on",
                     check_crossing_state(exe, FMUS / f, work)))
    return rows


def _fmusim_with_inputs(exe: Path, fmu: Path, work: Path, inputs: dict[str, np.ndarray],
                        outputs: list[str]) -> tuple[np.ndarray | None, np.ndarray, str]:
    """fmusim (--input-file) and fmpy.simulate_fmu on the same inputs, sampled on the
    communication grid (so both tools' interpolation gives the samples at the grid points):
    (fmusim's result or None, fmpy's, fmusim's error)."""
    from fmpy import simulate_fmu
    t = np.arange(int(round(0.1 / DT)) + 1) * DT
    inputs = {n: inputs.get(n, 0.0 * t) for n in PLANT_INPUTS}  # every input: no tool warns
    u = np.rec.fromarrays([t] + [inputs[n] for n in inputs], names=["time", *inputs])
    csv = work / f"inputs-{fmu.name}-{outputs[0]}.csv"
    csv.write_text("time," + ",".join(inputs) + "\n" + "".join(
        ",".join(repr(float(x)) for x in row) + "\n" for row in u))
    out = work / f"fmusim-{csv.name}"
    cmd = [str(exe), "--interface-type", "cs", "--stop-time", repr(float(t[-1])), "--output-interval",
           str(DT), "--input-file", str(csv), "--output-file", str(out)]
    for n in outputs:
        cmd += ["--output-variable", n]
    r = subprocess.run(cmd + [str(fmu)], capture_output=True, text=True, timeout=600)
    ref = simulate_fmu(str(fmu), stop_time=t[-1], output_interval=DT, input=u, output=outputs)
    if r.returncode != 0 or not out.exists():
        return None, ref, f"FAILED exit {r.returncode}: {(r.stdout + r.stderr).strip()[-200:]}"
    return np.genfromtxt(out, delimiter=",", names=True, deletechars=""), ref, ""


def check_fmusim_inputs(exe: Path, fmu: Path, work: Path) -> list[tuple[str, str, str]]:
    """The newer plant variables through fmusim's input file: the force fext.x, fext.y at C
    (its effect on q against fmpy's run) and tauActed (the saturated torque of the previous
    grid point, 0 at the start, against that and fmpy's reading)."""
    t = np.arange(int(round(0.1 / DT)) + 1) * DT
    rows = []
    got, ref, err = _fmusim_with_inputs(exe, fmu, work, {"fext.x": 5.0 * np.sin(40.0 * t),
                                                          "fext.y": -3.0 + 0.0 * t}, ["q[1]", "q[2]"])
    what = f"{fmu.name} cs --input-file fext.x, fext.y (0.1 s)"
    if got is None:
        rows.append(("fmusim", what, err))
    else:
        _, free, _ = _fmusim_with_inputs(exe, fmu, work, {}, ["q[1]"])  # no force
        rows.append(("fmusim", what, f"q = fmpy's to {max(np.max(np.abs(got[n] - ref[n])) for n in ('q[1]', 'q[2]')):.1e} "
                     f"(the force moves q[1] by {np.max(np.abs(ref['q[1]'] - free['q[1]'])):.1e} rad)"))
    tau_max = 1.5  # drive.tauMax's start value
    tau = {"tau[1]": 3.0 * np.cos(60.0 * t), "tau[2]": 0.2 * np.sin(90.0 * t)}
    got, ref, err = _fmusim_with_inputs(exe, fmu, work, tau, ["tauActed[1]", "tauActed[2]"])
    what = f"{fmu.name} cs --input-file tau[1], tau[2] (0.1 s, axis 1 beyond drive.tauMax), tauActed"
    if got is None:
        rows.append(("fmusim", what, err))
    else:
        want = [np.r_[0.0, np.clip(tau[f"tau[{i}]"][:-1], -tau_max, tau_max)] for i in (1, 2)]
        dev = max(np.max(np.abs(got[f"tauActed[{i}]"] - want[i - 1])) for i in (1, 2))
        vs_fmpy = max(np.max(np.abs(got[f"tauActed[{i}]"] - ref[f"tauActed[{i}]"])) for i in (1, 2))
        rows.append(("fmusim", what, f"tauActed = the saturated input of the previous point (0 at the "
                     f"start) to {dev:.1e}, = fmpy's to {vs_fmpy:.1e}"))
    return rows


def controller_start_pose(fmu: Path) -> dict[str, float]:
    """q[1], q[2] of the first row of the controller FMU's own resources/trajectory.csv."""
    with zipfile.ZipFile(fmu) as z:
        lines = [ln for ln in z.read("resources/trajectory.csv").decode().splitlines()
                 if ln and not ln.startswith("#")]
    first = dict(zip(lines[0].split(","), map(float, lines[1].split(","))))
    return {"q[1]": first["q1"], "q[2]": first["q2"]}


def check_crossing_state(exe: Path, fmu: Path, work: Path) -> str:
    """The Enumeration output as fmusim reads it (FMI 3: fmi3GetInt64) against fmpy's reading,
    with the default band (the start pose is outside: approaching, 0) and a band of 0.99 (it
    is inside: in band, 1)."""
    from fmpy import simulate_fmu
    seen = []
    for band in (0.15, 0.99):
        start = {**controller_start_pose(fmu), "modeEstimator": True, "modeKappaBand": band}
        out = work / f"fmusim-{fmu.name}-band{band}.csv"
        cmd = [str(exe), "--interface-type", "cs", "--stop-time", "0.02", "--output-interval",
               str(DT), "--output-variable", "crossingState", "--output-file", str(out)]
        for k, v in start.items():
            cmd += ["--start-value", k, "true" if v is True else repr(v)]
        r = subprocess.run(cmd + [str(fmu)], capture_output=True, text=True, timeout=600)
        if r.returncode != 0 or not out.exists() or r.stdout.strip() or r.stderr.strip():
            return f"FAILED exit {r.returncode}: {(r.stdout + r.stderr).strip()[-200:]}"
        got = np.genfromtxt(out, delimiter=",", names=True)["crossingState"]
        ref = simulate_fmu(str(fmu), stop_time=0.02, output_interval=DT, output=["crossingState"],
                           start_values=start)["crossingState"]
        if len(got) != len(ref) or np.any(got != ref):
            return f"FAILED: band {band}: fmusim {got.tolist()} != fmpy {ref.tolist()}"
        seen.append(f"{sorted(set(int(x) for x in got[1:]))} with modeKappaBand = {band}")
    return "schema-valid, = fmpy's: " + ", ".join(seen)


def check_fmucheck(exe: Path, work: Path) -> list[tuple[str, str, str]]:
    rows = []
    for f in [PLANTS[0], CONTROLLERS[0]]:  # the Compliance Checker reads FMI 2 only
        r = subprocess.run([str(exe), "-h", str(DT), "-s", str(STOP), "-o",
                            str(work / f"fmucheck-{f}.csv"), str(FMUS / f)],
                           capture_output=True, text=True, timeout=600)
        log = r.stdout + r.stderr
        errs = re.search(r"(\d+) Error\(s\)", log)
        warns = re.search(r"(\d+) Warning\(s\)", log)
        summary = (f"exit {r.returncode}, {errs.group(1) if errs else '?'} error(s), "
                   f"{warns.group(1) if warns else '?'} warning(s)")
        firsts = [ln.strip() for ln in log.splitlines() if "[ERROR]" in ln or "[WARNING]" in ln]
        rows.append(("FMU Compliance Checker", f"{f}, 0.5 s at 1 ms",
                     summary + (": " + " / ".join(firsts[:3]) if firsts else "")))
    return rows


def check_omsimulator(exe: Path, ssp: Path | None, work: Path) -> list[tuple[str, str, str]]:
    """OMSimulator on one SSP (None: the line-trajectory one of test_ssp.py)."""
    from co_sim import scenario as sc
    from co_sim.master import simulate
    from co_sim.ssp import SspError, build_ssp, run_omsimulator, run_ssp
    from co_sim.tests.conftest import line_trajectory
    work.mkdir(parents=True, exist_ok=True)
    label = ("the line-trajectory SSP of test_ssp.py" if ssp is None else
             str(ssp.resolve().relative_to(ROOT)) if ssp.resolve().is_relative_to(ROOT) else str(ssp))
    if ssp is None:
        ssp = build_ssp(work / "FiveBarSystem.ssp", line_trajectory(work / "line.csv"))
    traj = work / "ssp-trajectory.csv"  # the one the SSP's controller FMU carries
    with zipfile.ZipFile(ssp) as z, zipfile.ZipFile(io.BytesIO(z.read(
            "resources/FiveBarController.fmu"))) as fmu:
        traj.write_bytes(fmu.read("resources/trajectory.csv"))
    try:
        oms, log = run_omsimulator(exe, ssp, work / "oms")
    except SspError as e:
        return [("OMSimulator", f"{ssp.name} as shipped", f"FAILED: {str(e)[:300]}")]
    ours = run_ssp(ssp)
    k_oms, k_ours = oms["plant.kappa"], ours["plant.kappa"]
    n = min(len(k_oms), len(k_ours))
    s = sc.parse({"trajectory": {"file": str(traj)}, "controller": {"variant": "multimodel"},
                  "sensor": {"encoder_counts": 0, "velocity": "plant", "delay_steps": 0}},
                 str(work / "zero-delay.toml"))
    k0 = simulate(s).log["kappa"]
    warnings = re.search(r"(\d+) warnings", log)
    m = min(len(k_oms), len(k0))
    return [("OMSimulator", f"{label} as packed (oms-ma, 1 ms, {oms['time'][-1]:g} s)",
             f"runs, {'an algebraic loop' if 'Alg. loop' in log else 'no algebraic loop'}, "
             f"{warnings.group(0) if warnings else '? warnings'} (schema files not installed "
             "with the executable, 'deprecated content' notice); kappa = co-simulation with delay_steps = 0 to "
             f"{np.max(np.abs(k_oms[:m] - k0[:m])):.1e}; against co_sim ssp-run (Jacobi, one "
             f"period of delay) {abs(k_oms[-1] - k_ours[-1]):.1e} at the end, "
             f"{np.max(np.abs(k_oms[:n] - k_ours[:n])):.1e} at most on the way")]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmusim", type=Path)
    ap.add_argument("--fmucheck", type=Path)
    ap.add_argument("--omsimulator", type=Path)
    ap.add_argument("--ssp", type=Path, action="append",
                    help="default: the line-trajectory SSP of test_ssp.py and, when built, "
                         "build/ssp/FiveBarSystem.ssp")
    a = ap.parse_args(argv)
    rows = check_fmpy()
    with tempfile.TemporaryDirectory(prefix="fmi-tools-") as tmp:
        work = Path(tmp)
        rows += check_fmusim(a.fmusim, work) if a.fmusim else [("fmusim", "-", "not run")]
        rows += (check_fmucheck(a.fmucheck, work) if a.fmucheck
                 else [("FMU Compliance Checker", "-", "not run")])
        shipped = ROOT / "build" / "ssp" / "FiveBarSystem.ssp"
        ssps = a.ssp or [None] + ([shipped] if shipped.exists() else [])
        for k, ssp in enumerate(ssps):
            rows += (check_omsimulator(a.omsimulator, ssp, work / f"ssp{k}") if a.omsimulator
                     else [("OMSimulator", "-", "not run")][:1 - k])
    print("| tool | what was run | result |\n|---|---|---|")
    for tool, what, result in rows:
        print(f"| {tool} | {what} | {result} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
