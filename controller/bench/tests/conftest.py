"""Fixtures of the bench runtime tests: the binary, the FMU, crossing trajectories."""
from __future__ import annotations

from pathlib import Path

import pytest

from .bench_trajectory import write_crossing
from .harness import BENCH, FMU, REPO


@pytest.fixture(scope="session", autouse=True)
def build_products() -> None:
    for path, how in ((BENCH, "make build"), (FMU, "make build")):
        if not path.exists():
            pytest.fail(f"{path} is missing: run `{how}`")


@pytest.fixture(scope="session")
def crossing(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The bench's own crossing trajectory (independent of the planner)."""
    return write_crossing(tmp_path_factory.mktemp("traj") / "crossing.csv")


@pytest.fixture(scope="session")
def robust() -> Path:
    """The planner's robust trajectory, when `make trajectories-default` has made it."""
    p = REPO / "build" / "trajectories" / "robust.csv"
    if not p.exists():
        pytest.skip(f"{p} not built (make trajectories-default)")
    return p
