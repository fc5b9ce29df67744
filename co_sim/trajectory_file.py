"""The trajectory CSV as the master needs it: start pose and span.

One Python reader serves every side (trajectory_csv: header, numbers, time order,
completeness); the controller library then validates the same file fully (IGM
consistency, fixed period) when it loads it.

read_cached: a Monte Carlo worker runs the same trajectory for every sample, so the
checked result is kept per process. The file is still read (bounded) at every call, and
the kept result is served only when the text read now equals, byte for byte, the text
it was checked from under the same path: an edited file is checked again, another
file is never served another's data.
"""
from __future__ import annotations

from collections import OrderedDict
from pathlib import Path

from trajectory_csv import COLUMNS, MAX_BYTES, TrajectoryFileError, parse
from trajectory_csv import TrajectoryCsv as TrajectoryFile
from trajectory_csv import read
from userinput import InputFileError, read_text

__all__ = ["COLUMNS", "TrajectoryFile", "TrajectoryFileError", "read", "read_cached"]

CACHE_PATHS = 8  # trajectories kept per process (a sweep uses a few)
_cache: OrderedDict[str, tuple[str, TrajectoryFile]] = OrderedDict()


def read_cached(path: str | Path) -> tuple[TrajectoryFile, str]:
    """As read(path), with the file's text; checked again only when that text changed.
    The kept data array is read-only (shared by every caller)."""
    key = str(path)
    try:
        text = read_text(path, "trajectory file", MAX_BYTES)
    except InputFileError as e:
        raise TrajectoryFileError(str(e)) from None
    hit = _cache.get(key)
    if hit is not None and hit[0] == text:
        _cache.move_to_end(key)
        return hit[1], text
    tf = parse(path, text)
    tf.data.flags.writeable = False
    _cache[key] = (text, tf)
    _cache.move_to_end(key)
    while len(_cache) > CACHE_PATHS:
        _cache.popitem(last=False)
    return tf, text
