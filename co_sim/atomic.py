"""A result folder is whole or absent: built aside, moved into place at the end.

``result_folder(out)`` locks ``out`` (a second run into the same folder is refused
while the first one runs), yields a temporary folder beside it, and when the body
returns, swaps it into place (the previous results are removed only then). On any
exception or Ctrl-C the previous results stay as they were. A resumable build (the
Monte Carlo) keeps its partial folder, ``.NAME.partial``, for the next run to finish.
"""
from __future__ import annotations

import errno
import fcntl
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from userinput import check_interrupted


class ResultsBusyError(OSError):
    """Another run holds the lock of the result folder."""


def lock_path(out: Path) -> Path:
    return out.parent / f".{out.name}.lock"


def partial_path(out: Path) -> Path:
    """Where a resumable build of out waits to be finished."""
    return out.parent / f".{out.name}.partial"


@contextmanager
def _locked(out: Path) -> Iterator[None]:
    path = lock_path(out)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno not in (errno.EWOULDBLOCK, errno.EACCES):
                raise
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
            raise ResultsBusyError(errno.EBUSY, f"another run (pid {holder}) is writing into "
                                   f"this folder; refused", str(out)) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)    # releases the lock (the file stays: removing it would race)


def _swap_into_place(tmp: Path, out: Path) -> None:
    """tmp becomes out, the old out is removed; Ctrl-C is held off until both are done
    (a Ctrl-C meanwhile is raised after: the new results are then whole and in place).
    A Ctrl-C that came before, even one Python swallowed, keeps the old results."""
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        check_interrupted()
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.rename(out, old / out.name)
        os.rename(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


@contextmanager
def result_folder(out: str | Path, resumable: bool = False) -> Iterator[Path]:
    """Lock out, yield a folder to build the results in, move it into place on success."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "exists and is not a folder", str(out))
    out.parent.mkdir(parents=True, exist_ok=True)
    with _locked(out):
        if resumable:
            tmp = partial_path(out)
            if not tmp.exists():
                if out.is_dir():
                    shutil.copytree(out, tmp)   # a finished sweep grows from its samples
                else:
                    tmp.mkdir()
        else:
            tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent))
            tmp.chmod(0o755)
        try:
            yield tmp
        except BaseException:
            if not resumable:
                shutil.rmtree(tmp, ignore_errors=True)
            raise
        _swap_into_place(tmp, out)
