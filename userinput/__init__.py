"""What every command line shares for a user's input: bounded file reading, one error path.

- ``read_text``: a regular file, at most a stated number of bytes, UTF-8; any failure
  is an ``InputFileError`` naming the file and the cause (never a MemoryError, a read
  of ``/dev/zero`` that never ends, or a UnicodeDecodeError without a file name).
- ``run_main``: the one error path of a ``main()``: a user's mistake is one line on
  stderr and exit 2 (130 for Ctrl-C); only a bug shows a traceback.
- ``suggest``: "did you mean" for a mistyped key.
"""
from .cli import (EXIT_INTERRUPTED, EXIT_USER_ERROR, check_interrupted, exit_process, run_main,
                  user_message)
from .files import InputFileError, read_text, replace_atomically
from .suggest import suggest

__all__ = ["read_text", "replace_atomically", "InputFileError", "run_main", "user_message",
           "suggest", "exit_process", "check_interrupted", "EXIT_USER_ERROR", "EXIT_INTERRUPTED"]
