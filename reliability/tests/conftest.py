"""Shared fixtures of the reliability tests: the built FMUs, extracted once per session."""
from __future__ import annotations

import csv
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from fmpy import extract

from reliability.tests.fmi_ops import FmuInfo, fmu_info

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
# RELIABILITY_FMU_DIR: another tree's FMUs (make test-asan runs the FMI fuzzing on build/asan/fmu)
FMU_DIR = Path(os.environ.get("RELIABILITY_FMU_DIR", BUILD / "fmu"))
FMUS = {"plant2": FMU_DIR / "FiveBar.fmu", "plant3": FMU_DIR / "FiveBar-fmi3.fmu",
        "controller": FMU_DIR / "FiveBarController.fmu",
        "controller3": FMU_DIR / "FiveBarController-fmi3.fmu"}


def examples(default: int) -> int:
    """Hypothesis example count: `default` in make test, RELIABILITY_EXAMPLES in make fuzz."""
    return int(os.environ.get("RELIABILITY_EXAMPLES", default))


def fixed_seed() -> bool:
    """Hypothesis runs reproducibly (derandomize) unless RELIABILITY_RANDOM=1 (make fuzz)."""
    return os.environ.get("RELIABILITY_RANDOM") != "1"


def trajectory_start(csv_path: Path) -> tuple[float, float]:
    """q1, q2 of the first sample of a trajectory CSV (the contract of ARCHITECTURE.md)."""
    with open(csv_path) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        first = next(rows)
    return float(first["q1"]), float(first["q2"])


@pytest.fixture(scope="session")
def fmus() -> Iterator[dict[str, FmuInfo]]:
    """Model information of the three FMUs, extracted into a temporary folder."""
    missing = [str(p) for p in FMUS.values() if not p.exists()]
    if missing:
        pytest.fail(f"missing FMUs {missing}: run `make build` first")
    tmp = Path(tempfile.mkdtemp(prefix="fivebar-rel-"))
    out = {}
    for key, path in FMUS.items():
        d = Path(extract(str(path), str(tmp / key)))
        start = {}
        if key.startswith("controller"):  # the recovery run measures the robot at rest at the start
            q1, q2 = trajectory_start(d / "resources" / "trajectory.csv")
            start = {"q[1]": q1, "q[2]": q2, "qd[1]": 0.0, "qd[2]": 0.0}
        out[key] = fmu_info(d, start)
    yield out
    shutil.rmtree(tmp, ignore_errors=True)
