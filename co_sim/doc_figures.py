"""The docs' result figures come from a `make demo` run, never typed by hand.

`make demo` ends with `python -m co_sim figures --results results/cosim`: the numbers
of the run go into docs/figures/figures.json (committed) and every marked block

    <!-- generated:NAME begin ... -->
    ...
    <!-- generated:NAME end -->

of README.md, co_sim/README.md and trajectories/README.md is rewritten from them; the
images the READMEs show from docs/figures/ are copied from the run's results (``IMAGES``,
their source and sha256 recorded in figures.json). The tests check that each block is what
figures.json renders, that each image is the one copied from its demo result, and that
figures.json holds what the code produces today (the cheap experiments are run again).

To add an experiment to the table: append a ``Row`` to ``EXPERIMENTS`` (its key in
figures.json, how to collect its numbers from the demo's results folder, its table
cells, and, if it is cheap, how to run it again for the check).
"""
from __future__ import annotations

import json
import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .scenario import REPO_ROOT

FIGURES_FILE = REPO_ROOT / "docs" / "figures" / "figures.json"
DOCS = (REPO_ROOT / "README.md", REPO_ROOT / "co_sim" / "README.md", REPO_ROOT / "trajectories" / "README.md",
        REPO_ROOT / "controller" / "README.md")
IMAGE_DOCS = (REPO_ROOT / "README.md", *sorted(REPO_ROOT.glob("*/README.md")))   # may show docs/figures/*
MONTECARLO_FULL = REPO_ROOT / "results" / "montecarlo"    # `make montecarlo` (else the demo's small one)
SUMMARY_KEYS = ("crossed", "success", "max_tracking_error_mm", "max_abs_torque_Nm", "saturated_fraction")
UNBOUNDED_NM = 1e6     # a demand beyond this is reported as unbounded (numerically singular)


def _begin(name: str) -> str:
    return f"<!-- generated:{name} begin: `make demo` rewrites this block (co_sim/doc_figures.py) -->"


def _end(name: str) -> str:
    return f"<!-- generated:{name} end -->"


class FiguresError(ValueError):
    """A results folder or a doc that the figures cannot be taken from or written to."""


# --- cells -------------------------------------------------------------------------------
def _mm(v: float) -> str:
    return f"{v:.3g} mm"


def _nm(v: float) -> str:
    # beyond UNBOUNDED_NM the figure is round-off of a numerically singular model: not a number to quote
    return f"unbounded (> {UNBOUNDED_NM:.0e} N.m)" if v > UNBOUNDED_NM else f"{v:.3g} N.m"


def _pct(v: float) -> str:
    return f"{100 * v:.1f} %" if v > 0 else "0"


def _closed_loop_cells(exp: str, label: str) -> Callable[[dict[str, Any]], list[str]]:
    def cells(sm: dict[str, Any]) -> list[str]:
        ok = bool(sm["success"])
        crossed = ("yes (coasting)" if sm["saturated_fraction"] > 0 else "yes") if sm["crossed"] else "no"
        torque = _nm(sm["max_abs_torque_Nm"])
        return [exp, label, crossed, "**yes**" if ok else "no", _mm(sm["max_tracking_error_mm"]),
                f"**{torque}**" if ok else torque, _pct(sm["saturated_fraction"])]
    return cells


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise FiguresError(f"{path} is missing: run `make demo`") from None


def _summary_from(folder: str) -> Callable[[Path], dict[str, Any]]:
    def collect(results: Path) -> dict[str, Any]:
        sm = _read_json(results / folder / "summary.json")
        return {k: sm[k] for k in SUMMARY_KEYS}
    return collect


def _simulated(scenario: str) -> Callable[[Path], dict[str, Any]]:
    def rerun(_tmp: Path) -> dict[str, Any]:
        from . import scenario as sc
        from .master import simulate
        sm = simulate(sc.load(REPO_ROOT / "co_sim" / "scenarios" / f"{scenario}.toml")).summary
        return {k: sm[k] for k in SUMMARY_KEYS}
    return rerun


def _montecarlo(results: Path) -> dict[str, Any]:
    full = MONTECARLO_FULL / "montecarlo.json"
    agg = _read_json(full if full.is_file() else results / "montecarlo" / "montecarlo.json")
    return {"samples": agg["samples"], "scenarios": {
        name: {"success_rate": a["success_rate"], "crossed_rate": a["crossed_rate"],
               "saturated_rate": a["saturated_rate"],
               "max_error_mm": a["max_tracking_error_mm"]["max"],
               "max_torque_Nm": a["peak_torque_Nm"]["max"]} for name, a in agg["scenarios"].items()}}


def _montecarlo_cells(mc: dict[str, Any]) -> list[str]:
    a, b = mc["scenarios"]["criterion-full"], mc["scenarios"]["robust-multimodel"]
    rate = lambda v: f"{100 * v:.0f} %"  # noqa: E731
    return ["4", f"Monte Carlo, {mc['samples']} model-error draws per scenario (inertias and payload "
            "+-30 %, friction +-50 %)", f"2: {rate(a['crossed_rate'])} / 3: {rate(b['crossed_rate'])}",
            f"2: {rate(a['success_rate'])} / 3: **{rate(b['success_rate'])}**",
            f"3: max {_mm(b['max_error_mm'])}", f"3: max {_nm(b['max_torque_Nm'])}",
            f"2: {rate(a['saturated_rate'])} of runs / 3: {rate(b['saturated_rate'])} of runs"]


def _workspace_cells(w: dict[str, Any]) -> list[str]:
    return ["5", "workspace, one assembly mode vs both", "", "", "",
            f"{w['area_one_cm2']:.1f} vs {w['area_both_cm2']:.1f} cm² (x{w['gain']:.2f})", ""]


def _failed_crossings(results: Path) -> dict[str, Any]:
    folder = results / "failed_crossings"
    cases = _read_json(folder / "failed_crossings.json")
    mc = _read_json(folder / "montecarlo_false_alarms.json")
    on = [c["on"] for c in cases]
    failed = [c for c in on if c["failed"]]
    return {"cases": len(on), "failed": len(failed),
            "detected": sum(c["detected"] for c in failed),
            # a failure the supervisor stopped for another reason (following error, ...)
            "stopped_otherwise": sum(not c["detected"] and c["first_fault_code"] != 0 for c in failed),
            "latencies_ms": sorted(c["latency_ms"] for c in failed if c["detected"]),
            "false_alarms": sum(c["false_alarm"] for c in on),
            "mc_crossed": mc["crossed"], "mc_false_alarms": mc["false_alarms"],
            "estimator_band": cases[0]["band"],
            # the ideal-detector bound (co_sim/mode_detectability.py)
            "bound": _read_json(folder / "mode_detectability.json"),
            "rows": [{"cause": c["cause"], "version": c["version"], **{k: c["on"][k] for k in (
                "failed", "detected", "latency_ms", "latency_from", "latency_own_band_ms", "false_alarm",
                "first_fault_code")},
                "sensor": c["sensor"], "wide_estimator": c["wide_estimator"],
                "wide_sensor": c["wide_sensor"], "certain_lead": c["certain_lead"]} for c in cases]}


def _fault_cell(d: dict[str, Any]) -> str:
    """First fault code and the failed-crossing latency (b: from the band exit, r: from the
    reference's kappa = 0)."""
    if d["latency_ms"] is None:
        return str(d["first_fault_code"])
    return f"{d['first_fault_code']} ({d['latency_ms']:.0f} ms {'b' if d['latency_from'] == 'band exit' else 'r'})"


def render_failed_crossings(f: dict[str, Any]) -> str:
    from .failed_crossings import REFERENCE_BAND

    def own(r: dict[str, Any]) -> str:   # the latency from the estimator's own band exit
        if not r["detected"] or r["latency_own_band_ms"] is None or f["estimator_band"] == REFERENCE_BAND:
            return ""
        return f"; {r['latency_own_band_ms']:.0f} ms from abs(kappa) < {f['estimator_band']:g}"
    return _table(("cause", "version", "failed (truth)",
                   f"estimator (band {f['estimator_band']:g}): first fault (latency)", "false alarm",
                   "passive-joint sensor", "following error limit 1 rad: estimator / sensor",
                   "reference past kappa = 0, robot certain"),
                  [[r["cause"], r["version"], "yes" if r["failed"] else "no",
                    _fault_cell({**r, "latency_ms": r["latency_ms"] if r["detected"] else None}) + own(r),
                    "yes" if r["false_alarm"] else "no", _fault_cell(r["sensor"]),
                    f"{_fault_cell(r['wide_estimator'])} / {_fault_cell(r['wide_sensor'])}",
                    f"{r['certain_lead']:.3f}"]
                   for r in f["rows"]]
                  ) + (f"\n\nMonte Carlo of nominal crossings (`make demo`): {f['mc_false_alarms']} false "
                       f"alarm(s) among {f['mc_crossed']} crossings.")


def render_detectability(bound: dict[str, Any]) -> str:
    from .mode_detectability import render
    return render(bound)


def _failed_crossings_cells(f: dict[str, Any]) -> list[str]:
    lat = ", ".join(f"{v:.0f}" for v in f["latencies_ms"]) or "-"
    return ["6", f"failed crossings: 4 causes x (barely crosses, falls back), robust + multi-model "
            f"CTC with the assembly-mode estimator", f"{f['cases'] - f['failed']} of {f['cases']}", "",
            "", f"failures detected as such: {f['detected']} of {f['failed']} (latency {lat} ms), "
            f"{f['stopped_otherwise']} more stopped by another fault; false alarms: "
            f"{f['false_alarms']} of {f['cases']} cases, {f['mc_false_alarms']} of {f['mc_crossed']} "
            "Monte Carlo crossings", ""]


@dataclass(frozen=True)
class Row:
    """One experiment of the README's table."""

    key: str                                        # its entry in figures.json
    collect: Callable[[Path], Any]                  # numbers from a demo's results folder
    cells: Callable[[Any], list[str]]               # the table row from those numbers
    rerun: Callable[[Path], Any] | None = None      # the numbers again, for the check (None: too slow)


EXPERIMENTS: list[Row] = [
    Row("experiment_1", _summary_from("naive"), _closed_loop_cells("1", "naive + full CTC"),
        _simulated("naive")),
    Row("experiment_2", _summary_from("criterion-full"), _closed_loop_cells("2", "criterion + full CTC"),
        _simulated("criterion-full")),
    Row("experiment_3", _summary_from("robust-multimodel"),
        _closed_loop_cells("3", "robust + multi-model CTC"), _simulated("robust-multimodel")),
    Row("experiment_4", _montecarlo, _montecarlo_cells),
    Row("experiment_5", lambda r: _read_json(r / "workspace.json"), _workspace_cells),
    Row("experiment_6", _failed_crossings, _failed_crossings_cells),
]
EXPERIMENTS_HEADER = ("experiment", "trajectory + controller", "crossed", "success",
                      "max tracking error", "peak demanded torque", "steps saturated")


def _band_collect(results: Path) -> list[dict[str, Any]]:
    return [{k: r[k] for k in ("kappa_off", "kappa_on", *SUMMARY_KEYS)}
            for r in _read_json(results / "band_study.json")]


def _band_rerun(tmp: Path) -> list[dict[str, Any]]:
    from .report import band_study
    band_study(tmp)
    return _band_collect(tmp)


BAND = Row("band_study", _band_collect, lambda rows: [], _band_rerun)


PLANNER_VARIANTS = ("naive", "criterion", "robust")


def _planner_collect(_results: Path) -> dict[str, Any]:
    """The planner's own report (metadata of the trajectories the demo used)."""
    import trajectory_csv
    from .scenario import TRAJECTORY_DIR
    out = {}
    for v in PLANNER_VARIANTS:
        r = trajectory_csv.read(TRAJECTORY_DIR / f"{v}.csv").meta["report"]
        c = r["crossings"][0]
        out[v] = {"peak_abs_tau_Nm": r["peak_abs_tau_Nm"], "dense_grid_s": r["dense_grid_s"],
                  "speed_m_s": c["speed_m_s"], "criterion_residual": c["criterion_residual"],
                  "diverges": c["tau_by_continuity_Nm"] is None, "band": r["band"],
                  "band_max_abs_tau_deg_Nm": r["band_max_abs_tau_deg_Nm"]}
    return out


def _residual(v: float) -> str:
    """The criterion's normalised residual; below 1e-9 it is the solver's round-off: met."""
    return "< 1e-9 (met)" if abs(v) < 1e-9 else f"{v:.2g}"


def render_planner(p: dict[str, Any]) -> str:
    rows = []
    for v in sorted(p, key=PLANNER_VARIANTS.index):    # figures.json's keys are sorted
        r = p[v]
        peak = f"{r['peak_abs_tau_Nm']:.3g} N m"
        rows.append([v, f"diverges ({peak} on a {r['dense_grid_s'] * 1e3:.3g} ms grid)" if r["diverges"] else peak,
                     f"{r['speed_m_s']:.2f} m/s", _residual(r["criterion_residual"]),
                     "diverges" if r["diverges"] else f"{r['band_max_abs_tau_deg_Nm']:.2g} N m"])
    band = next(iter(p.values()))["band"]
    return _table(("variant", "peak ideal torque", "crossing speed", "criterion residual",
                   f"max \\|J^T w_p\\| in \\|kappa\\| < {band:g}"), rows)


PLANNER = Row("planner", _planner_collect, lambda p: [], _planner_collect)


def _ideal_collect(results: Path) -> dict[str, Any]:
    return _read_json(results / "ideal_torques.json")


def render_ideal(d: dict[str, Any]) -> str:
    """Experiment 1's fit of the planner's ideal torques, tau = a + b kappa + c / kappa."""
    rows = [[v, f"{r['c_Nm']:.2g} N.m", f"{r['peak_Nm']:.2g} N.m", f"{r['kappa_limit']:.2g}"]
            for v, r in sorted(d["trajectories"].items(), key=lambda i: PLANNER_VARIANTS.index(i[0]))]
    return _table(("trajectory", f"c of the fit over \\|kappa\\| < {d['fit_band']:g}",
                   "peak at the 1 ms samples", f"\\|kappa\\| below which c/\\|kappa\\| > {d['tau_max_Nm']:g} N.m"),
                  rows)


def _ideal_rerun(tmp: Path) -> dict[str, Any]:
    import fivebar_params
    from . import scenario as sc
    from .report import ideal_torque_figures, plot_ideal_torques
    params = fivebar_params.load()
    return ideal_torque_figures(plot_ideal_torques(sc.TRAJECTORY_DIR, params, tmp / "ideal_torques.png"), params)


IDEAL = Row("ideal_torques", _ideal_collect, lambda d: [], _ideal_rerun)


def render_workspace(w: dict[str, Any]) -> str:
    return (f"Reachable area of C: {w['area_one_cm2']:.1f} cm² in one assembly mode (|kappa| >= "
            f"{w['kappa_margin']:g}), {w['area_both_cm2']:.1f} cm² with both, x{w['gain']:.2f} "
            "(experiment 5).")


def _plant_collect(results: Path) -> dict[str, Any]:
    """The plant demo's free and torque-driven crossings (`make demo`'s results/plant, beside
    results/cosim): loop residual, energy drift of the free (conservative) one, kappa range."""
    import numpy as np
    folder = results.parent / "plant"
    out = {}
    for name in ("free_crossing", "torque_crossing"):
        path = folder / f"{name}.csv"
        if not path.is_file():
            raise FiguresError(f"{path} is missing: run `make demo`")
        d = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
        e = d["energy.total"]
        out[name] = {"max_abs_residual_m": float(np.max(np.abs(d["constraint.residual"]))),
                     "kappa_min": float(d["kappa"].min()), "kappa_max": float(d["kappa"].max()),
                     "duration_s": float(d["time"][-1]),
                     "energy_drift": float(np.max(np.abs(e - e[0])) / abs(e[0])) if e[0] else None}
    return out


def render_plant(p: dict[str, Any]) -> str:
    f, t = p["free_crossing"], p["torque_crossing"]
    return (f"The plant's own runs (`make demo`, `results/plant/`): coasting freely for {f['duration_s']:g} s "
            f"(no torque, no friction) kappa swings between {f['kappa_max']:+.2f} and {f['kappa_min']:+.2f} "
            f"(both assembly modes) with the loop residual at most {f['max_abs_residual_m']:.1g} m and "
            f"the energy constant to {f['energy_drift']:.1g} of itself; driven by a constant torque "
            f"from rest (kappa {t['kappa_max']:+.2f} to {t['kappa_min']:+.2f}) the residual stays "
            f"at most {t['max_abs_residual_m']:.1g} m.")


PLANT = Row("plant_crossings", _plant_collect, lambda p: [])


# docs/figures/NAME <- the demo's results file it is copied from (relative to results/cosim;
# Monte Carlo from `make montecarlo`'s results when present, like experiment 4's numbers)
IMAGES = {"workspace.png": "workspace.png",
          "robust_torques.png": "robust-multimodel/torques.png",
          "robust_kappa.png": "robust-multimodel/kappa.png",
          "robust_crossing.gif": "robust-multimodel/crossing.gif",
          "montecarlo.png": "montecarlo/montecarlo.png",
          "mode_detectability.png": "failed_crossings/mode_detectability.png"}
IMAGE_REF = re.compile(r"docs/figures/([\w.-]+\.(?:png|gif))")


def image_source(results: Path, name: str) -> Path:
    """The results file docs/figures/name is copied from."""
    if name == "montecarlo.png" and (MONTECARLO_FULL / name).is_file():
        return MONTECARLO_FULL / name
    return results / IMAGES[name]


def copy_images(results: Path, dest: Path) -> dict[str, dict[str, str]]:
    """Each IMAGES entry copied from the demo's results into dest; returns name -> its source
    and sha256 (for figures.json). A source the demo's REPORT.md does not show is refused: the
    docs show only what the demo produced."""
    import hashlib
    from userinput import replace_atomically
    report = results / "REPORT.md"
    shown = report.read_text() if report.is_file() else ""
    out = {}
    for name in sorted(IMAGES):
        src = image_source(results, name)
        if src.parent != MONTECARLO_FULL and f"]({IMAGES[name]})" not in shown:
            raise FiguresError(f"{report}: does not show {IMAGES[name]} (the source of docs/figures/"
                               f"{name}): run `make demo`")
        try:
            data = src.read_bytes()
        except FileNotFoundError:
            raise FiguresError(f"{src} is missing (the source of docs/figures/{name}): run `make demo`") from None
        replace_atomically(dest / name, data)
        try:
            shown_src = str(src.relative_to(REPO_ROOT))
        except ValueError:
            shown_src = str(src)
        out[name] = {"source": shown_src, "sha256": hashlib.sha256(data).hexdigest()}
    return out


def image_problems(docs: tuple[Path, ...] = IMAGE_DOCS, figures_file: Path = FIGURES_FILE) -> list[str]:
    """Images the docs reference from docs/figures that the figures step does not write from
    a demo result, or that differ from the file it wrote ('' list: all agree)."""
    import hashlib
    recorded = json.loads(figures_file.read_text()).get("images", {})
    folder = figures_file.parent
    bad, referenced = [], set()
    for doc in docs:
        for name in IMAGE_REF.findall(doc.read_text()):
            referenced.add(name)
            if name not in IMAGES:
                bad.append(f"{doc}: docs/figures/{name} is not written by the figures step (IMAGES)")
            elif not (folder / name).is_file():
                bad.append(f"{doc}: docs/figures/{name} is missing: run `make demo`")
    for name in sorted(IMAGES):
        rec = recorded.get(name)
        if rec is None or not rec["source"].endswith(IMAGES[name]):
            bad.append(f"{figures_file.name}: no record of docs/figures/{name} copied from {IMAGES[name]}")
        elif (folder / name).is_file() and hashlib.sha256((folder / name).read_bytes()).hexdigest() != rec["sha256"]:
            bad.append(f"docs/figures/{name} is not the file the figures step copied from {rec['source']}")
    stale = {p.name for p in folder.iterdir() if p.suffix in (".png", ".gif")} - referenced
    bad += [f"docs/figures/{n} is referenced by no doc" for n in sorted(stale)]
    return bad


def _table(header: tuple[str, ...], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def render_band(rows: list[dict[str, Any]]) -> str:
    return _table(("kappa_off / kappa_on", "success", "max tracking error", "peak demanded torque",
                   "steps saturated"),
                  [[f"{r['kappa_off']:.2f} / {r['kappa_on']:.2f}", "**yes**" if r["success"] else "no",
                    _mm(r["max_tracking_error_mm"]), _nm(r["max_abs_torque_Nm"]),
                    _pct(r["saturated_fraction"])] for r in rows])


def render_blocks(figs: dict[str, Any]) -> dict[str, str]:
    """Block name -> its markdown, from figures.json's content."""
    rows = [row.cells(figs[row.key]) for row in EXPERIMENTS if row.key in figs]
    return {"experiments": _table(EXPERIMENTS_HEADER, rows), "band-study": render_band(figs[BAND.key]),
            "planner": render_planner(figs[PLANNER.key]), "ideal-torques": render_ideal(figs[IDEAL.key]),
            "workspace": render_workspace(figs["experiment_5"]), "plant-crossings": render_plant(figs[PLANT.key]),
            "failed-crossings": render_failed_crossings(figs["experiment_6"]),
            "mode-detectability": render_detectability(figs["experiment_6"]["bound"])}


def collect(results: Path) -> dict[str, Any]:
    """Every number of the blocks, from a demo's results folder."""
    figs = {row.key: row.collect(results) for row in (*EXPERIMENTS, BAND, PLANNER, IDEAL, PLANT)}
    figs["source"] = "make demo (results/cosim, results/plant); experiment 4 from results/montecarlo when present"
    return figs


_BLOCK = re.compile(r"<!-- generated:(?P<name>[\w-]+) begin[^\n]*-->\n(?:(?P<body>.*?)\n)?"
                    r"<!-- generated:(?P=name) end -->", re.S)


def blocks_in(text: str) -> dict[str, str]:
    return {m["name"]: m["body"] or "" for m in _BLOCK.finditer(text)}


def rewrite(text: str, blocks: dict[str, str], origin: str) -> str:
    """text with each marked block replaced; an unknown block name is an error."""
    def sub(m: re.Match[str]) -> str:
        if m["name"] not in blocks:
            raise FiguresError(f"{origin}: unknown generated block {m['name']!r} (known: {', '.join(blocks)})")
        return f"{_begin(m['name'])}\n{blocks[m['name']]}\n{_end(m['name'])}"
    return _BLOCK.sub(sub, text)


def check(docs: tuple[Path, ...] = DOCS, figures_file: Path = FIGURES_FILE) -> list[str]:
    """Blocks of the docs that differ from what figures.json renders ('' list: all agree)."""
    blocks = render_blocks(json.loads(figures_file.read_text()))
    bad = []
    for doc in docs:
        found = blocks_in(doc.read_text())
        if not found:
            bad.append(f"{doc}: no generated block")
        for name, body in found.items():
            if body != blocks.get(name):
                bad.append(f"{doc}: block {name!r} differs from {figures_file.name} (a figure typed "
                           f"by hand? run `make demo`)")
    return bad


def update(results: Path, docs: tuple[Path, ...] = DOCS, figures_file: Path = FIGURES_FILE) -> list[Path]:
    """figures.json from the results, then every doc's blocks from it; returns what was written."""
    from userinput import replace_atomically
    figs = collect(results)
    figs["images"] = copy_images(results, figures_file.parent)
    replace_atomically(figures_file, (json.dumps(figs, indent=2, sort_keys=True) + "\n").encode())
    blocks = render_blocks(figs)
    for doc in docs:
        text = doc.read_text()
        replace_atomically(doc, rewrite(text, blocks, str(doc)).encode())
    return [figures_file, *(figures_file.parent / n for n in sorted(IMAGES)), *docs]


def rerun_differences(figures_file: Path = FIGURES_FILE) -> list[str]:
    """Rows whose committed cells differ from the code's output today (cheap rows only)."""
    figs = json.loads(figures_file.read_text())
    bad = []
    with tempfile.TemporaryDirectory() as tmp:
        for row in (*EXPERIMENTS, BAND, PLANNER, IDEAL):
            if row.rerun is None:
                continue
            now = row.rerun(Path(tmp))
            render = {BAND.key: render_band, PLANNER.key: render_planner, IDEAL.key: render_ideal}
            cells = render.get(row.key, row.cells)
            if cells(now) != cells(figs[row.key]):
                bad.append(f"{row.key}: committed {cells(figs[row.key])} but the code gives {cells(now)}")
    return bad
