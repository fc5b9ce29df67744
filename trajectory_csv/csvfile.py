"""Read and write the trajectory CSV, proving completeness (see the package docstring)."""
from __future__ import annotations

import io
import json
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from userinput import InputFileError, read_text, replace_atomically

COLUMNS = ("t", "x", "y", "xd", "yd", "xdd", "ydd", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "kappa")
HEADER = ",".join(COLUMNS)
# Bounds checked before anything is allocated (the C reader has the same: FBC_TRAJ_MAX_*).
MAX_ROWS = 1_000_000          # 1000 s at 1 kHz
MAX_BYTES = 512 * MAX_ROWS    # a row is ~ 350 bytes at 17 digits
# A file without rows/checksum must end at rest: |velocity|, |acceleration| <= REST_TOL (SI).
REST_TOL = 1e-6
REST_COLUMNS = ("xd", "yd", "xdd", "ydd", "qd1", "qd2", "qdd1", "qdd2")
KEY_ROWS, KEY_CRC, KEY_DURATION = "rows", "data_crc32", "duration_s"


class TrajectoryFileError(ValueError):
    """A trajectory file that breaks the CSV contract (names the file, line and value)."""


@dataclass(frozen=True)
class TrajectoryCsv:
    """A trajectory file read back: the rows (n, 14) in COLUMNS order and the metadata."""

    path: Path
    data: np.ndarray
    meta: dict[str, Any]    # '# key: json' (planner) or '# key = value' (by hand) lines

    def col(self, name: str) -> np.ndarray:
        return self.data[:, COLUMNS.index(name)]

    @property
    def t_first(self) -> float:
        return float(self.data[0, 0])

    @property
    def t_last(self) -> float:
        return float(self.data[-1, 0])


def data_crc32(data_text: bytes) -> int:
    """The checksum of the data section (every byte after the header line)."""
    return zlib.crc32(data_text) & 0xFFFFFFFF


def write(path: str | Path, meta: dict[str, Any], data: np.ndarray) -> Path:
    """Write the CSV atomically with rows + data_crc32 metadata (meta values as JSON)."""
    data = np.asarray(data, float)
    if data.ndim != 2 or data.shape[1] != len(COLUMNS):
        raise ValueError(f"trajectory data has shape {data.shape}, expected (n, {len(COLUMNS)})")
    if data.shape[0] > MAX_ROWS:
        raise ValueError(f"trajectory of {data.shape[0]} rows: more than {MAX_ROWS}")
    buf = io.StringIO()
    np.savetxt(buf, data, delimiter=",", fmt="%.17g")
    body = buf.getvalue().encode()
    meta = {k: v for k, v in meta.items() if k not in (KEY_ROWS, KEY_CRC)}
    meta[KEY_ROWS], meta[KEY_CRC] = int(data.shape[0]), data_crc32(body)
    head = "".join(f"# {k}: {json.dumps(v, sort_keys=True)}\n" for k, v in meta.items())
    return replace_atomically(path, (head + HEADER + "\n").encode() + body)


def _meta_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def read(path: str | Path) -> TrajectoryCsv:
    """Read and check a trajectory CSV; TrajectoryFileError names file, line and cause."""
    path = Path(path)
    try:
        text = read_text(path, "trajectory file", MAX_BYTES)
    except InputFileError as e:
        raise TrajectoryFileError(str(e)) from None
    return parse(path, text)


def parse(path: str | Path, text: str) -> TrajectoryCsv:
    """Check the text of a trajectory CSV read from path (named in the errors) as read does."""
    path = Path(path)
    raw = text.encode()
    lines = text.split("\n")
    meta: dict[str, Any] = {}
    header_no = 0
    offset = 0                      # byte offset of the line being read
    for no, ln in enumerate(lines, start=1):
        s = ln.strip()
        offset += len(ln.encode()) + 1
        if not s:
            continue
        if s.startswith("#"):
            body = s[1:]
            cut = [i for i in (body.find(":"), body.find("=")) if i >= 0]
            if cut:
                key = body[:min(cut)].strip()
                if key:
                    meta[key] = _meta_value(body[min(cut) + 1:].strip())
            continue
        if tuple(h.strip() for h in s.split(",")) != COLUMNS:
            raise TrajectoryFileError(f"{path}:{no}: header {s[:80]!r} is not {HEADER}")
        header_no = no
        break
    if not header_no:
        raise TrajectoryFileError(f"{path}: no header line {HEADER}")
    numbered = [(no, ln) for no, ln in enumerate(lines[header_no:], start=header_no + 1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if len(numbered) > MAX_ROWS:
        raise TrajectoryFileError(f"{path}: {len(numbered)} rows, more than {MAX_ROWS}")
    data = _parse_rows(path, numbered)
    if len(data) < 2:
        raise TrajectoryFileError(f"{path}: {len(data)} data row(s): a trajectory needs at least 2")
    finite = np.all(np.isfinite(data), axis=1)
    if not np.all(finite):
        raise TrajectoryFileError(f"{path}:{numbered[int(np.argmin(finite))][0]}: "
                                  f"non-finite value in a data row")
    if np.any(np.diff(data[:, 0]) <= 0):
        raise TrajectoryFileError(f"{path}: t is not strictly increasing")
    tf = TrajectoryCsv(path=path, data=data, meta=meta)
    _check_complete(tf, raw[min(offset, len(raw)):])
    return tf


def _parse_rows(path: Path, numbered: list[tuple[int, str]]) -> np.ndarray:
    if not numbered:
        return np.empty((0, len(COLUMNS)))
    try:
        data = np.loadtxt([ln for _, ln in numbered], delimiter=",", ndmin=2)
        if data.size == 0:
            return np.empty((0, len(COLUMNS)))
        if data.shape[1] == len(COLUMNS):
            return data
    except ValueError:
        pass
    for no, ln in numbered:   # find the line to name
        try:
            ok = len([float(v) for v in ln.split(",")]) == len(COLUMNS)
        except ValueError:
            ok = False
        if not ok:
            raise TrajectoryFileError(f"{path}:{no}: bad data row: expected {len(COLUMNS)} numbers")
    raise TrajectoryFileError(f"{path}: bad data rows")


def _check_complete(tf: TrajectoryCsv, data_bytes: bytes) -> None:
    """Rows + checksum (+ duration) when the file carries them; else the file must end at rest."""
    path, meta, n = tf.path, tf.meta, len(tf.data)
    if KEY_ROWS in meta or KEY_CRC in meta:
        for key in (KEY_ROWS, KEY_CRC):
            if not isinstance(meta.get(key), int):
                raise TrajectoryFileError(f"{path}: metadata {key} = {meta.get(key)!r}: an integer "
                                          f"is expected beside {KEY_ROWS if key == KEY_CRC else KEY_CRC}")
        if meta[KEY_ROWS] != n:
            raise TrajectoryFileError(f"{path}: incomplete: metadata rows = {meta[KEY_ROWS]}, "
                                      f"found {n} data rows")
        crc = data_crc32(data_bytes)
        if meta[KEY_CRC] != crc:
            raise TrajectoryFileError(f"{path}: data checksum mismatch: metadata data_crc32 = "
                                      f"{meta[KEY_CRC]}, data gives {crc} (file altered or damaged)")
    else:
        last = tf.data[-1]
        moving = {c: float(last[COLUMNS.index(c)]) for c in REST_COLUMNS
                  if abs(last[COLUMNS.index(c)]) > REST_TOL}
        if moving:
            raise TrajectoryFileError(
                f"{path}: no rows/data_crc32 metadata and the last row (t = {last[0]:g} s) is not at "
                f"rest (|value| <= {REST_TOL:g}): {', '.join(f'{k} = {v:.3g}' for k, v in moving.items())}"
                f"; a truncated file? (a file written by hand must end at rest)")
    if KEY_DURATION in meta:
        dur = meta[KEY_DURATION]
        span = float(tf.data[-1, 0] - tf.data[0, 0])
        period = float(np.median(np.diff(tf.data[:, 0])))
        if not isinstance(dur, (int, float)) or not (dur - period * (1 + 1e-6) < span
                                                      <= dur + 1e-9 * max(1.0, abs(dur))):
            raise TrajectoryFileError(f"{path}: incomplete: metadata duration_s = {dur!r}, rows span "
                                      f"{span:.9g} s (period {period:.3g} s)")
