"""Bounded reading of a user's file, and atomic replacement of an output file."""
from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from .cli import check_interrupted

# A parameter, scenario or config file is a few kB: 1 MiB is generous, and bounds
# what a wrong path (a log, a binary) can make us allocate.
CONFIG_MAX_BYTES = 1 << 20


class InputFileError(ValueError):
    """A user's file that cannot be read as text (names the file and the cause)."""


def read_text(path: str | Path, what: str = "file", max_bytes: int = CONFIG_MAX_BYTES) -> str:
    """The UTF-8 text of a regular file of at most max_bytes; InputFileError otherwise."""
    path = Path(path)
    try:
        # O_NONBLOCK: a FIFO opens at once (then refused below) instead of blocking for a writer
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if stat.S_ISDIR(st.st_mode):   # os.open opens a folder without an error
                raise IsADirectoryError
            if not stat.S_ISREG(st.st_mode):
                raise InputFileError(f"{what} {path}: not a regular file")
            if st.st_size > max_bytes:
                raise InputFileError(f"{what} {path}: {st.st_size} bytes, more than the "
                                     f"{max_bytes} this reader accepts")
            data = f.read(max_bytes + 1)  # the file may grow after fstat
    except FileNotFoundError:
        raise InputFileError(f"{what} {path} does not exist") from None
    except IsADirectoryError:
        raise InputFileError(f"{what} {path}: is a directory, not a file") from None
    except OSError as e:
        raise InputFileError(f"{what} {path}: cannot read: {e.strerror or e}") from None
    if len(data) > max_bytes:
        raise InputFileError(f"{what} {path}: more than {max_bytes} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputFileError(f"{what} {path}: byte {e.start} is not UTF-8 text "
                             f"({data[e.start:e.start + 1]!r})") from None


def replace_atomically(path: str | Path, data: bytes) -> Path:
    """Write data to a temporary file beside path, fsync it, then rename it over path:
    a reader sees the old file or the whole new one, never a part."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        check_interrupted()     # a Ctrl-C Python swallowed still keeps the old file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
