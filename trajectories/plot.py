"""Plots of trajectory CSV files: path, kappa, joint angles, ideal torques."""
from __future__ import annotations

from pathlib import Path

import numpy as np

import fivebar_params

from . import model
from .trajectory import KAPPA_LHOPITAL, TrajectoryData, read_csv


def ideal_torque(data: TrajectoryData) -> np.ndarray:
    """tau of the file's samples with the robot parameters of its metadata (n, 2);
    NaN on a row with |kappa| < KAPPA_LHOPITAL."""
    rp = {k: v for k, v in data.metadata["robot_params"].items() if k != "source"}
    rp["working_mode"] = tuple(rp["working_mode"])
    p = fivebar_params.Params(**rp)
    c = data.columns
    X, Xd, Xdd = (np.column_stack([c[a], c[b]]) for a, b in (("x", "y"), ("xd", "yd"), ("xdd", "ydd")))
    with np.errstate(all="ignore"):
        tau = model.evaluate(model.build(p), X, Xd, Xdd)["tau"]
    # a row exactly on the singularity is 0/0 here (the file has no jerk for the limit)
    tau[np.abs(c["kappa"]) < KAPPA_LHOPITAL] = np.nan
    return tau


def plot_files(paths: list[Path], out: Path) -> Path:
    """One figure comparing the given trajectory files."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for path in paths:
        d = read_csv(path)
        c, name = d.columns, f"{Path(path).stem} ({d.metadata['variant']})"
        ax[0, 0].plot(c["x"], c["y"], label=name)
        ax[0, 1].plot(c["t"], c["kappa"], label=name)
        ax[1, 0].plot(c["t"], c["q1"], label=f"{name} q1")
        ax[1, 0].plot(c["t"], c["q2"], "--", label=f"{name} q2")
        tau = np.abs(ideal_torque(d))
        ax[1, 1].semilogy(c["t"], np.max(tau, axis=1), label=name)
        for tc in d.metadata["crossing_times_s"]:
            ax[0, 1].axvline(tc, color="0.7", lw=0.8)
    ax[0, 0].set(xlabel="x [m]", ylabel="y [m]", title="path of C", aspect="equal")
    ax[0, 1].set(xlabel="t [s]", ylabel="kappa", title="Type 2 measure (crossing times grey)")
    ax[0, 1].axhline(0, color="k", lw=0.5)
    ax[1, 0].set(xlabel="t [s]", ylabel="rad", title="actuated joints")
    ax[1, 1].set(xlabel="t [s]", ylabel="max_i |tau_i| [N m]", title="ideal inverse-dynamics torque",
                 ylim=(1e-3, None))
    for a in ax.ravel():
        a.grid(True, lw=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
