"""Shared fixtures: the three default plans (planned once per session) and build products."""
from __future__ import annotations

from pathlib import Path

import pytest

import fivebar_params
import trajectories
from trajectories import config

REPO = Path(__file__).resolve().parents[2]


def require(path: Path, how: str) -> Path:
    """A build product the test needs: missing is a failure naming the command that makes it."""
    if not path.exists():
        pytest.fail(f"{path} is missing: run `{how}`")
    return path


@pytest.fixture(scope="session")
def params() -> fivebar_params.Params:
    return fivebar_params.load()


@pytest.fixture(scope="session")
def cfg() -> config.PlannerConfig:
    return config.load()


@pytest.fixture(scope="session")
def plans(cfg: config.PlannerConfig) -> dict[str, trajectories.Trajectory]:
    return {v: trajectories.plan(v, cfg) for v in trajectories.VARIANTS}
