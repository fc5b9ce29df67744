"""What a run leaves in its folder: result.csv, summary.json, PNG plots, crossing.gif."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import fivebar_params

from .log import Log, read_csv, summarize, write_csv, write_summary
from .plots import ANIMATION_FILE, animate, plot_all

DEFAULT_BOUNDS = {"max_tracking_error_mm": 2.0, "final_error_mm": 1.0}


def write_outputs(log: Log, summary: dict[str, Any], out_dir: str | Path,
                  params: fivebar_params.Params, tau_max: float, csv: bool = True,
                  gif: bool = True) -> Path:
    """Write the whole run folder; returns it."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if csv:
        write_csv(out / "result.csv", log)
    write_summary(out / "summary.json", summary)
    title = f"({summary.get('controller', '?')}, {summary.get('trajectory', '?')})"
    plot_all(log, out, tau_max, title)
    if gif:
        animate(log, out / ANIMATION_FILE, params.d, params.l1, title=title)
    return out


def plot_csv(csv_path: str | Path, out_dir: str | Path, params_file: str | None = None,
             tau_max: float | None = None, controller: str = "unknown",
             trajectory: str = "unknown", bounds: dict[str, float] | None = None) -> dict[str, Any]:
    """Summary + plots + animation of any log following the contract (e.g. a bench log)."""
    log = read_csv(csv_path)
    params = fivebar_params.load(params_file)
    summary = summarize(log, controller=controller, trajectory=trajectory,
                        bounds=bounds or DEFAULT_BOUNDS, extra={"source": str(csv_path)})
    write_outputs(log, summary, out_dir, params, tau_max if tau_max is not None else params.tau_max,
                  csv=False)
    return summary
