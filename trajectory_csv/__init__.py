"""The trajectory CSV contract (ARCHITECTURE.md), one reader and one writer for all Python.

The planner (trajectories), the co-simulation (co_sim) and the tests read through
``read``; the C twin is controller/src/trajectory.c (controller, its FMU, the bench).

A file is whole or refused. The planner writes, besides the duration, the number of
data rows (``# rows: N``) and the CRC-32 (zlib's) of every byte after the header line
(``# data_crc32: C``), and writes atomically (temporary file, then rename). A file
with either key must match both, and its span must match ``duration_s``. A file
without them (written by hand) is accepted only if its last row is at rest: every
velocity and acceleration column within REST_TOL of zero, so that no truncated file
can end in a stop commanded at speed.
"""
from .csvfile import (COLUMNS, MAX_BYTES, MAX_ROWS, REST_TOL, TrajectoryCsv, TrajectoryFileError,
                      parse, read, write)

__all__ = ["COLUMNS", "MAX_BYTES", "MAX_ROWS", "REST_TOL", "TrajectoryCsv", "TrajectoryFileError",
           "parse", "read", "write"]
