"""Shared fixtures of the controller's Python tests."""
from __future__ import annotations

import sys
from pathlib import Path

import shutil

import numpy as np
import pytest
from fmpy import extract

sys.path.insert(0, str(Path(__file__).parent))  # the helper module plant.py

import fivebar_params  # noqa: E402
from controller import binding  # noqa: E402


CONTROLLER_FMUS = {2: binding.REPO / "build" / "fmu" / "FiveBarController.fmu",
                   3: binding.REPO / "build" / "fmu" / "FiveBarController-fmi3.fmu"}


@pytest.fixture(scope="module")
def controller_fmus_unzipped():
    """Both controller FMUs extracted, by FMI version (removed after the module)."""
    for p in CONTROLLER_FMUS.values():
        if not p.exists():
            pytest.fail(f"{p} missing: run `make build`")
    dirs = {v: Path(extract(str(p))) for v, p in CONTROLLER_FMUS.items()}
    yield dirs
    for d in dirs.values():
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def params() -> fivebar_params.Params:
    return fivebar_params.load()


def quintic_rows(params, Ca, Cb, T: float, dt: float = 1e-3) -> np.ndarray:
    """Rows of a rest-to-rest degree-5 motion of C from Ca to Cb in T seconds (through the IGM)."""
    Ca, Cb = np.asarray(Ca, float), np.asarray(Cb, float)
    rows = []
    for k in range(int(round(T / dt)) + 1):
        s = k * dt / T
        u = s**3 * (10 - 15 * s + 6 * s * s)
        ud = (30 * s * s - 60 * s**3 + 30 * s**4) / T
        udd = (60 * s - 180 * s * s + 120 * s**3) / T**2
        C, Cd, Cdd = Ca + u * (Cb - Ca), ud * (Cb - Ca), udd * (Cb - Ca)
        p, pd, pdd = binding.state_from_cartesian(C, Cd, Cdd, params)
        rows.append([k * dt, *C, *Cd, *Cdd, p[0], p[1], pd[0], pd[1], pdd[0], pdd[1],
                     np.sin(p[3] - p[2])])
    return np.array(rows)
