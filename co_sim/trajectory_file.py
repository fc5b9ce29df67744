"""The trajectory CSV as the master needs it: start pose and span.

One Python reader serves every side (trajectory_csv: header, numbers, time order,
completeness); the controller library then validates the same file fully (IGM
consistency, fixed period) when it loads it.
"""
from __future__ import annotations

from trajectory_csv import COLUMNS, TrajectoryFileError
from trajectory_csv import TrajectoryCsv as TrajectoryFile
from trajectory_csv import read

__all__ = ["COLUMNS", "TrajectoryFile", "TrajectoryFileError", "read"]
