"""Monte Carlo over the controller's model errors, in parallel with Dask.

Sample i of a sweep draws its model error from (seed, i) alone, so every
scenario of the sweep sees the same errors and any sample can be redone on its
own. Each finished sample is one JSON file DIR/<scenario>/sample_<i>.json,
written atomically: an interrupted sweep, run again, skips the files present
and runs only what is missing. DIR/<scenario>/sweep.json records the inputs'
fingerprint (scenario, trajectory, FMUs, controller library, parameters, draws):
resuming with other inputs is refused rather than mixing results.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import scenario as scenario_mod  # noqa: E402
from .model_error import draw  # noqa: E402

RANGE_KEYS = ("inertia", "payload", "friction")


class SweepError(ValueError):
    """A sweep that cannot be run as asked."""


def sample_file(out_dir: Path, name: str, index: int) -> Path:
    return out_dir / name / f"sample_{index:05d}.json"


def _sha(path: str | Path | None) -> str:
    if path is None or not Path(path).is_file():
        return "missing"
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def fingerprint(s: scenario_mod.Scenario, ranges: dict[str, float], seed: int) -> dict[str, Any]:
    """What a sample's result depends on, as file hashes and draw settings."""
    from fivebar_params import DEFAULT_FILE

    from .master import CONTROLLER_FMUS, PLANT_FMU
    try:
        from controller.binding import LIB_PATH
    except ImportError:
        LIB_PATH = None
    impl = s.controller["implementation"]
    return {"scenario": _sha(s.source), "trajectory": _sha(s.trajectory_file),
            "plant_fmu": _sha(PLANT_FMU[s.plant["fmi_version"]]),
            "controller": _sha(CONTROLLER_FMUS[s.plant["fmi_version"]] if impl == "fmu" else LIB_PATH),
            "params": _sha(s.plant["params"] or DEFAULT_FILE),
            "ranges": dict(ranges), "seed": seed}


def check_fingerprints(out_dir: Path, scens: Sequence[scenario_mod.Scenario],
                       fps: Sequence[dict[str, Any]]) -> None:
    """Refuse to resume a sweep whose finished samples were made with other inputs (all
    scenarios checked first), then record the inputs of the new ones."""
    files = [out_dir / s.name / "sweep.json" for s in scens]
    for f, fp in zip(files, fps):
        if not f.exists() and any(f.parent.glob("sample_*.json")):
            raise SweepError(f"{f.parent}: holds samples but no sweep.json: their inputs are unknown; "
                             "use another --out or remove that folder")
        if f.exists():
            old = json.loads(f.read_text())
            changed = sorted(k for k in set(old) | set(fp) if old.get(k) != fp.get(k))
            if changed:
                raise SweepError(f"{f.parent}: its finished samples were made with other inputs "
                                 f"(changed: {', '.join(changed)}); use another --out or remove "
                                 "that folder")
    for f, fp in zip(files, fps):
        if not f.exists():
            f.parent.mkdir(parents=True, exist_ok=True)
            f.write_text(json.dumps(fp, indent=2, sort_keys=True) + "\n")


def run_sample(scenario_path: str, index: int, ranges: dict[str, float], seed: int,
               out_file: str) -> dict[str, Any]:
    """Run sample `index` of a scenario and write its summary atomically (a Dask task)."""
    return _run_loaded(scenario_mod.load(scenario_path), index, ranges, seed, out_file)


def _run_loaded(s: scenario_mod.Scenario, index: int, ranges: dict[str, float], seed: int,
                out_file: str) -> dict[str, Any]:
    from .master import simulate  # imported in the worker

    err = draw(ranges, seed, index)
    summary = simulate(s.with_model_error(err)).summary
    summary["sample"] = index
    summary["seed"] = seed
    out = Path(out_file)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(f".tmp{os.getpid()}")
    tmp.write_text(json.dumps(summary, sort_keys=True) + "\n")
    os.replace(tmp, out)
    return summary


def run_batch(scenario_path: str, indices: list[int], ranges: dict[str, float], seed: int,
              out_files: list[str]) -> list[int]:
    """Run several samples of one scenario in one Dask task (each written as it finishes):
    fewer, longer tasks keep the scheduler's per-task work off the cores the workers need."""
    s = scenario_mod.load(scenario_path)  # once per batch
    for index, out_file in zip(indices, out_files):
        _run_loaded(s, index, ranges, seed, out_file)
    return indices


# The local cluster's periodic work, off the cores the samples need: the event-loop tick
# (20 ms by default, in every process), work stealing (balancing that queued, equal-sized
# batches hardly need) and the dashboard's system monitor. Measured (co_sim.bench
# --montecarlo-only, BENCHMARKS.md): 35-50 % less client + scheduler CPU per sample.
CLUSTER_CONFIG = {"distributed.admin.tick.interval": "500ms", "distributed.scheduler.work-stealing": False,
                  "distributed.admin.system-monitor.interval": "2s"}


def local_cluster(workers: int) -> Any:
    """A Dask LocalCluster of single-threaded worker processes with CLUSTER_CONFIG."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(CLUSTER_CONFIG):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)


def batch_size(tasks: int, workers: int) -> int:
    """Samples per Dask task: about 8 tasks per worker (load balance), at most 16 samples."""
    return max(1, min(16, tasks // (8 * max(1, workers))))


def _done(path: Path) -> bool:
    """A finished sample: its file exists and parses (a torn file is redone)."""
    try:
        json.loads(path.read_text())
        return True
    except (OSError, ValueError):
        return False


def plan(scenario_paths: Sequence[str | Path], out_dir: Path, samples: int | None
         ) -> tuple[list[scenario_mod.Scenario], dict[str, float], int, int]:
    """Validate the scenarios (all before any run) and agree on ranges, seed and count."""
    scens = [scenario_mod.load(p) for p in scenario_paths]
    if not scens:
        raise SweepError("a sweep needs at least one scenario")
    names = [s.name for s in scens]
    if len(set(names)) != len(names):
        raise SweepError(f"scenario names must differ (they name the result folders): {names}")
    mc0 = scens[0].montecarlo
    for s in scens[1:]:
        for k in (*RANGE_KEYS, "seed"):
            if s.montecarlo[k] != mc0[k]:
                raise SweepError(f"{s.source}: [montecarlo] {k} = {s.montecarlo[k]} differs from "
                                 f"{scens[0].source} ({mc0[k]}): the samples would not share errors")
    n = samples if samples is not None else int(mc0["samples"])
    if n < 1:
        raise SweepError(f"--samples = {n} must be >= 1")
    return scens, {k: mc0[k] for k in RANGE_KEYS}, int(mc0["seed"]), n


def sweep(scenario_paths: Sequence[str | Path], out_dir: str | Path, samples: int | None = None,
          workers: int = 2, scheduler: str | None = None, progress: bool = True,
          on_sample: Callable[[str, int], None] | None = None) -> dict[str, Any]:
    """Run (or finish) a sweep; returns the aggregate written to DIR/montecarlo.json."""
    from distributed import Client, as_completed

    out = Path(out_dir)
    scens, ranges, seed, n = plan(scenario_paths, out, samples)
    check_fingerprints(out, scens, [fingerprint(s, ranges, seed) for s in scens])
    todo = [(s, i) for s in scens for i in range(n) if not _done(sample_file(out, s.name, i))]
    skipped = len(scens) * n - len(todo)
    print(f"montecarlo: {len(scens)} scenario(s) x {n} samples: {skipped} already done, "
          f"{len(todo)} to run", flush=True)
    if todo:
        cluster = None
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = local_cluster(workers)
            client = Client(cluster)
        try:
            size = batch_size(len(todo), workers)
            futures = {}
            for s in scens:
                mine = [i for t, i in todo if t is s]
                for k in range(0, len(mine), size):
                    idx = mine[k:k + size]
                    fut = client.submit(run_batch, str(Path(s.source).resolve()), idx, ranges, seed,
                                        [str(sample_file(out, s.name, i)) for i in idx], pure=False)
                    futures[fut] = (s.name, idx)
            bar = None
            if progress:
                from tqdm import tqdm
                bar = tqdm(total=len(todo), desc="montecarlo", unit="run", file=sys.stderr)
            for fut in as_completed(futures):
                name, idx = futures[fut]
                try:
                    fut.result()
                except Exception as e:  # the finished samples stay on disk: a rerun resumes
                    raise SweepError(f"a sample among {idx[0]}..{idx[-1]} of {name} failed: "
                                     f"{type(e).__name__}: {e}") from e
                for i in idx:
                    if on_sample:
                        on_sample(name, i)
                if bar:
                    bar.update(len(idx))
            if bar:
                bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return aggregate(out, [s.name for s in scens], n)


def load_samples(out_dir: Path, name: str, n: int) -> list[dict[str, Any]]:
    files = [sample_file(out_dir, name, i) for i in range(n)]
    missing = [f for f in files if not _done(f)]
    if missing:
        raise SweepError(f"{len(missing)} sample(s) of {name} missing in {out_dir}, e.g. {missing[0]}")
    return [json.loads(f.read_text()) for f in files]


def _stats(values: np.ndarray) -> dict[str, float]:
    v = values[np.isfinite(values)]
    if len(v) == 0:
        return {"median": float("nan"), "p95": float("nan"), "max": float("nan")}
    return {"median": float(np.median(v)), "p95": float(np.percentile(v, 95)), "max": float(np.max(v))}


def aggregate(out_dir: str | Path, names: Sequence[str], n: int) -> dict[str, Any]:
    """Success rates and distributions per scenario; writes montecarlo.{json,md,png}."""
    out = Path(out_dir)
    agg: dict[str, Any] = {"samples": n, "scenarios": {}}
    series: dict[str, dict[str, Any]] = {}
    for name in names:
        ss = load_samples(out, name, n)
        num = lambda key: np.array([np.nan if s[key] is None else s[key] for s in ss], float)  # noqa: E731
        torque, err = num("max_abs_torque_Nm"), num("max_tracking_error_mm")
        series[name] = {"torque": torque, "error": err,
                        "tau_max": float(ss[0]["controller_settings"]["tau_max"])}
        agg["scenarios"][name] = {
            "success_rate": float(np.mean([s["success"] for s in ss])),
            "crossed_rate": float(np.mean([s["crossed"] for s in ss])),
            "saturated_rate": float(np.mean([s["saturated_fraction"] > 0 for s in ss])),
            "fault_rate": float(np.mean([s["first_fault_code"] != 0 for s in ss])),
            "peak_torque_Nm": _stats(torque),
            "max_tracking_error_mm": _stats(err),
            "controller": ss[0]["controller"],
            "trajectory": ss[0]["trajectory"],
        }
    (out / "montecarlo.json").write_text(json.dumps(agg, indent=2, sort_keys=True) + "\n")
    (out / "montecarlo.md").write_text(table_markdown(agg))
    _plot(series, out / "montecarlo.png", n)
    return agg


def table_markdown(agg: dict[str, Any]) -> str:
    """The sweep's table (markdown)."""
    lines = [f"Monte Carlo over model errors, {agg['samples']} samples per scenario.", "",
             "| scenario | controller | trajectory | success | crossed | saturated | fault | "
             "peak torque median / p95 / max (N.m) | max tracking error median / p95 / max (mm) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, a in agg["scenarios"].items():
        t, e = a["peak_torque_Nm"], a["max_tracking_error_mm"]
        lines.append(f"| {name} | {a['controller']} | {a['trajectory']} | {a['success_rate']:.1%} | "
                     f"{a['crossed_rate']:.1%} | {a['saturated_rate']:.1%} | {a['fault_rate']:.1%} | "
                     f"{t['median']:.3g} / {t['p95']:.3g} / {t['max']:.3g} | "
                     f"{e['median']:.3g} / {e['p95']:.3g} / {e['max']:.3g} |")
    return "\n".join(lines) + "\n"


def _plot(series: dict[str, dict[str, Any]], path: Path, n: int) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for name, s in series.items():
        for ax, key in ((ax1, "torque"), (ax2, "error")):
            v = np.sort(s[key][np.isfinite(s[key])])
            if len(v):
                ax.step(v, np.arange(1, len(v) + 1) / n, where="post", label=name)
    for tm in sorted({s["tau_max"] for s in series.values()}):
        ax1.axvline(tm, color="r", ls=":", label=f"drive limit {tm:g} N.m")
    ax1.set_xscale("log")
    ax1.set_xlabel("peak demanded torque (N.m)")
    ax2.set_xscale("log")
    ax2.set_xlabel("max tracking error (mm)")
    for ax in (ax1, ax2):
        ax.set_ylabel("fraction of samples <= x")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best")
    fig.suptitle(f"Monte Carlo over model errors ({n} samples)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
