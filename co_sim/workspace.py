"""Experiment 5: the workspace gain, from the planner's workspace map (trajectories.workspace)."""
from __future__ import annotations

import json
from pathlib import Path

import fivebar_params


def workspace_figure(out_png: Path) -> tuple[Path, str]:
    """Draw the planner's workspace map into out_png; returns it and a markdown summary."""
    from trajectories import config as planner_config
    from trajectories.workspace import workspace_map

    res = workspace_map(fivebar_params.load(), planner_config.load())
    res.plot(out_png)
    out_png.with_name("workspace.json").write_text(json.dumps({    # for the docs' figures
        "kappa_margin": res.kappa_margin, "area_one_cm2": res.area_one * 1e4,
        "area_both_cm2": res.area_both * 1e4, "gain": res.area_both / res.area_one}, indent=2) + "\n")
    text = (f"Reachable area of C (planner's clearances, |kappa| >= {res.kappa_margin:g} away from "
            f"a crossing): one assembly mode {res.area_one * 1e4:.2f} cm^2, both assembly modes "
            f"(crossing allowed) {res.area_both * 1e4:.2f} cm^2: gain x{res.area_both / res.area_one:.2f}.")
    return out_png, text
