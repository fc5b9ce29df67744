"""Workspace map: area of C reachable in one assembly mode versus both.

With the working modes fixed, each point C has one configuration (IGM), so the
assembly mode is a function of C: sign(kappa). A robot that cannot cross Type 2
singularities lives in the connected region of its start pose where
sign(kappa) is constant and |kappa| >= kappa_margin; one that can cross reaches
the connected region of all poses. Both respect the planner's clearances (Type 1,
B1 = B2). Areas are counted on a grid of the given resolution.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from fivebar_params import Params

from . import model
from .config import PlannerConfig


@dataclass
class WorkspaceMap:
    """Grid masks and areas (m^2) of the two reachable regions."""

    x: np.ndarray
    y: np.ndarray
    kappa: np.ndarray           # NaN outside the clearances
    one: np.ndarray             # bool mask: reachable without crossing
    both: np.ndarray            # bool mask: reachable with crossings
    area_one: float
    area_both: float
    mode: int                   # assembly mode of the start pose
    kappa_margin: float
    start: tuple[float, float]

    def plot(self, path: str | Path) -> Path:
        """PNG of kappa over the workspace with the two regions outlined."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(6.5, 5.5))
        ext = [self.x[0], self.x[-1], self.y[0], self.y[-1]]
        im = ax.imshow(self.kappa, origin="lower", extent=ext, cmap="coolwarm", vmin=-1, vmax=1)
        fig.colorbar(im, ax=ax, label="kappa = sin(phi2 - phi1)")
        ax.contour(self.x, self.y, self.both.astype(float), [0.5], colors="k")
        ax.contour(self.x, self.y, self.one.astype(float), [0.5], colors="g", linestyles="--")
        ax.plot(*self.start, "k*", ms=10)
        ax.set_title(f"one mode ({self.mode:+d}, |kappa| >= {self.kappa_margin:g}, green): "
                     f"{self.area_one * 1e4:.1f} cm^2\nboth modes (black): "
                     f"{self.area_both * 1e4:.1f} cm^2, gain x{self.area_both / self.area_one:.2f}",
                     fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path


def workspace_map(params: Params, cfg: PlannerConfig, resolution: float = 5e-4,
                  kappa_margin: float | None = None) -> WorkspaceMap:
    """Reachable areas from cfg.start (clearances and, by default, margin cfg.kappa_margin)."""
    if not resolution > 0:
        raise ValueError(f"resolution = {resolution!r} m must be > 0")
    margin = cfg.kappa_margin if kappa_margin is None else kappa_margin
    if not 0 <= margin < 1:
        raise ValueError(f"kappa_margin = {margin!r} must be in [0, 1)")
    r = params.l1 + params.l2          # reach from each base joint
    x = np.arange(-r - params.d / 2, r + params.d / 2 + resolution / 2, resolution)
    y = np.arange(-r, r + resolution / 2, resolution)
    X, Y = np.meshgrid(x, y)
    pts = np.vstack([X.ravel(), Y.ravel()])
    with np.errstate(all="ignore"):
        g = model.build(params).geometry.map(pts.shape[1])(pts)
    e = {k: np.asarray(v).T for k, v in zip(("kappa", "type1", "elbow_gap", "acos_arg"), g)}
    ok = (np.all(np.abs(e["acos_arg"]) < 1, axis=1) & (np.abs(e["type1"]).min(axis=1) >= cfg.type1_min)
          & (e["elbow_gap"][:, 0] >= cfg.elbow_gap_min))
    kappa = np.where(ok, e["kappa"][:, 0], np.nan).reshape(X.shape)
    ij = (int(round((cfg.start[1] - y[0]) / resolution)), int(round((cfg.start[0] - x[0]) / resolution)))
    if not ok.reshape(X.shape)[ij]:
        raise ValueError(f"endpoints.start = {cfg.start} is outside the clearances of the map")
    mode = 1 if kappa[ij] > 0 else -1

    def component(mask: np.ndarray) -> np.ndarray:
        lab, _ = ndimage.label(mask)
        return lab == lab[ij] if lab[ij] else np.zeros_like(mask)

    with np.errstate(invalid="ignore"):
        one = component(mode * kappa >= max(margin, 1e-12))
    both = component(ok.reshape(X.shape))
    cell = resolution**2
    return WorkspaceMap(x, y, kappa, one, both, float(one.sum() * cell), float(both.sum() * cell),
                        mode, margin, tuple(cfg.start))
