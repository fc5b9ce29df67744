"""Plots and animation of a run log (co-simulation result or bench log)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from .log import Log, tracking_error_mm  # noqa: E402

PLOT_FILES = ("joint_tracking.png", "cartesian_tracking.png", "torques.png", "kappa.png")
ANIMATION_FILE = "crossing.gif"


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [i, j] where mask is true."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        elif not m and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(mask) - 1))
    return out


def _shade_simplified(ax: plt.Axes, log: Log) -> None:
    """Shade the steps on the simplified model (dark) and on a blend of both (light)."""
    t, mw = log["t"], log["model_weight"]
    for mask, alpha, label in ((mw <= 0.0, 0.3, "simplified model"),
                               ((mw > 0.0) & (mw < 1.0), 0.12, "blend of both models")):
        for k, (i, j) in enumerate(_segments(mask)):
            ax.axvspan(t[i], t[j], color="tab:orange", alpha=alpha, lw=0,
                       label=label if k == 0 else None)


def _fixed_layout(fig: plt.Figure) -> None:
    """Fixed margins: tight_layout measures every tick label and took most of the time."""
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.09, top=0.91, hspace=0.22, wspace=0.28)


def plot_all(log: Log, out_dir: str | Path, tau_max: float, title: str = "") -> list[Path]:
    """Write the four PNG plots into out_dir; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = log["t"]
    paths = [out / f for f in PLOT_FILES]

    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for i, ax in zip((1, 2), axs[:2]):
        ax.plot(t, log[f"q{i}_ref"], "k--", lw=1, label=f"q{i} ref")
        ax.plot(t, log[f"q{i}"], lw=1.2, label=f"q{i}")
        ax.set_ylabel(f"q{i} (rad)")
        ax.legend(loc="upper right")
    axs[2].plot(t, 1e3 * (log["q1"] - log["q1_ref"]), label="q1 error")
    axs[2].plot(t, 1e3 * (log["q2"] - log["q2_ref"]), label="q2 error")
    axs[2].set_ylabel("error (mrad)")
    axs[2].set_xlabel("t (s)")
    axs[2].legend(loc="upper right")
    fig.suptitle(f"Joint tracking {title}")
    _fixed_layout(fig)
    fig.savefig(paths[0], dpi=90)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax1.plot(1e3 * log["x_ref"], 1e3 * log["y_ref"], "k--", lw=1, label="reference")
    ax1.plot(1e3 * log["x"], 1e3 * log["y"], lw=1.2, label="end-effector C")
    ax1.set_xlabel("x (mm)")
    ax1.set_ylabel("y (mm)")
    ax1.set_aspect("equal", adjustable="datalim")
    ax1.legend(loc="upper right")
    ax2.plot(t, tracking_error_mm(log), lw=1.2)
    _shade_simplified(ax2, log)
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("|C - C_ref| (mm)")
    fig.suptitle(f"Cartesian tracking {title}")
    _fixed_layout(fig)
    fig.savefig(paths[1], dpi=90)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for i in (1, 2):
        ax1.plot(t, log[f"tau{i}"], lw=1.2, label=f"tau{i} applied")
    ax1.axhline(tau_max, color="r", ls=":", label="drive limit")
    ax1.axhline(-tau_max, color="r", ls=":")
    ax1.set_ylabel("torque (N.m)")
    ax1.legend(loc="upper right")
    for i in (1, 2):
        ax2.semilogy(t, np.maximum(np.abs(log[f"tau{i}_demand"]), 1e-6), lw=1.2, label=f"|tau{i}| demanded")
    ax2.axhline(tau_max, color="r", ls=":", label="drive limit")
    _shade_simplified(ax2, log)
    ax2.set_ylabel("|demanded torque| (N.m)")
    ax2.set_xlabel("t (s)")
    ax2.legend(loc="upper right")
    fig.suptitle(f"Torques against limits {title}")
    _fixed_layout(fig)
    fig.savefig(paths[2], dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, log["kappa_ref"], "k--", lw=1, label="kappa ref")
    ax.plot(t, log["kappa"], lw=1.2, label="kappa")
    ax.axhline(0.0, color="grey", lw=0.5)
    _shade_simplified(ax, log)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("kappa = sin(phi2 - phi1)")
    ax.legend(loc="upper right")
    fig.suptitle(f"Type 2 measure and active model {title}")
    _fixed_layout(fig)
    fig.savefig(paths[3], dpi=90)
    plt.close(fig)
    return paths


def animate(log: Log, out_file: str | Path, d: float, l1: float, frames: int = 40,
            title: str = "") -> Path:
    """A GIF of the robot (links from q and C in the log) along the run."""
    t = log["t"]
    idx = np.unique(np.linspace(0, len(t) - 1, min(frames, len(t))).astype(int))
    A = np.array([[-d / 2, 0.0], [d / 2, 0.0]])
    B = [A[i][:, None] + l1 * np.vstack((np.cos(log[f"q{i + 1}"]), np.sin(log[f"q{i + 1}"])))
         for i in range(2)]
    C = np.vstack((log["x"], log["y"]))
    pts = np.hstack((A.T, B[0], B[1], C))
    lo, hi = pts.min(axis=1) - 0.01, pts.max(axis=1) + 0.01
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.plot(log["x_ref"], log["y_ref"], "k--", lw=0.8)
    (path_line,) = ax.plot([], [], "tab:blue", lw=1)
    (links,) = ax.plot([], [], "o-", color="tab:gray", lw=2.5, ms=4)
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes)
    ax.set_title(f"Crossing {title}", fontsize=9)

    def draw(k: int) -> tuple:
        i = idx[k]
        xs = [A[0, 0], B[0][0, i], C[0, i], B[1][0, i], A[1, 0]]
        ys = [A[0, 1], B[0][1, i], C[1, i], B[1][1, i], A[1, 1]]
        links.set_data(xs, ys)
        path_line.set_data(C[0, : i + 1], C[1, : i + 1])
        mode = "simplified" if log["model_weight"][i] < 1.0 else "full"
        label.set_text(f"t={t[i]:.3f} s  kappa={log['kappa'][i]:+.3f}  {mode}")
        return links, path_line, label

    anim = FuncAnimation(fig, draw, frames=len(idx), blit=False)
    out_file = Path(out_file)
    anim.save(out_file, writer=PillowWriter(fps=12), dpi=70)
    plt.close(fig)
    return out_file
