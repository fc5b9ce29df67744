"""What a run leaves in its folder: result.csv, summary.json, PNG plots, crossing.gif."""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import fivebar_params

from .log import EXTRA_COLUMNS, Log, LogError, read_csv, summarize, write_csv, write_summary
from .plots import ANIMATION_FILE, animate, plot_all

DEFAULT_BOUNDS = {"max_tracking_error_mm": 2.0, "final_error_mm": 1.0}


def write_outputs(log: Log, summary: dict[str, Any], out_dir: str | Path,
                  params: fivebar_params.Params, tau_max: float, csv: bool = True,
                  gif: bool = True, progress: Callable[[str], None] | None = None) -> Path:
    """Write the whole run folder; returns it. progress(msg) announces each phase."""
    show = progress or (lambda msg: None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if csv:
        show("writing result.csv")
        write_csv(out / "result.csv", log)
    write_summary(out / "summary.json", summary)
    title = f"({summary.get('controller', '?')}, {summary.get('trajectory', '?')})"
    show("plotting")
    plot_all(log, out, tau_max, title)
    if gif:
        show(f"drawing {ANIMATION_FILE}")
        animate(log, out / ANIMATION_FILE, params.d, params.l1, title=title)
    return out


def plot_csv(csv_path: str | Path, out_dir: str | Path, params_file: str | None = None,
             tau_max: float | None = None, controller: str = "unknown",
             trajectory: str = "unknown", bounds: dict[str, float] | None = None) -> dict[str, Any]:
    """Summary + plots + animation of any log following the contract (e.g. a bench log)."""
    log = read_csv(csv_path)
    check_bench_log_complete(csv_path, log)
    params = fivebar_params.load(params_file)
    summary = summarize(log, controller=controller, trajectory=trajectory,
                        bounds=bounds or DEFAULT_BOUNDS, extra={"source": str(csv_path)})
    write_outputs(log, summary, out_dir, params, tau_max if tau_max is not None else params.tau_max,
                  csv=False)
    return summary


BENCH_TRAILER = "# result "   # the bench's last line: '# result completed|fault ...'


def check_bench_log_complete(path: str | Path, log: Log) -> None:
    """A bench log (no co-simulation columns) must end with the bench's trailer: without it
    the run was killed or is still running, and its numbers are not a result."""
    if any(c in log for c in EXTRA_COLUMNS):
        return    # a co-simulation result.csv (written whole, no trailer)
    path = Path(path)
    with path.open("rb") as f:
        f.seek(max(0, path.stat().st_size - 4096))
        tail = f.read().decode(errors="replace").splitlines()
    if path.suffix == ".partial" or not any(ln.startswith(BENCH_TRAILER) for ln in tail):
        raise LogError(f"{path}: incomplete bench log: no '{BENCH_TRAILER.strip()}' trailer "
                       f"(the run was killed or is still running); nothing plotted")
