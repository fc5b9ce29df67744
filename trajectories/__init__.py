"""CasADi trajectory planner for Type 2 singularity crossings of the five-bar.

    traj = trajectories.plan("robust")          # or "naive", "criterion"
    traj.write_csv("robust.csv")                # the CSV contract, 1 kHz default
    data = trajectories.read_csv("robust.csv")  # columns + metadata

See trajectories/README.md for the formulation and the command line.
"""
from .config import ConfigError, PlannerConfig
from .config import load as load_config
from .planner import VARIANTS, PlanningError, SolverFailure, plan
from .trajectory import COLUMNS, Trajectory, TrajectoryData, TrajectoryFileError, read_csv

__all__ = ["plan", "read_csv", "load_config", "PlannerConfig", "Trajectory", "TrajectoryData",
           "PlanningError", "SolverFailure", "ConfigError", "TrajectoryFileError", "VARIANTS",
           "COLUMNS"]
