"""The one error path of a command line: a user's mistake is one line and exit 2.

A user's mistake is any ValueError (every input checker of the project raises a
subclass that names the value and its origin), an OSError (a folder given as a
file, an unwritable --out, a full disk...), a decoding error or bad TOML. Ctrl-C ends
the process by SIGINT (status 130 in a shell) without a traceback. Anything else is a bug and keeps its traceback.

Python drops an exception raised inside a finalizer (a weakref callback, a __del__):
a Ctrl-C that lands there would be printed as "Exception ignored" and the run would go
on as if nothing had happened. So a Ctrl-C is also recorded: ``check_interrupted()``
raises it again at the points that must not be passed after one (before results are
moved into place), and run_main reports it even when the body returned.
"""
from __future__ import annotations

import signal
import sys
import tomllib
from collections.abc import Callable

EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130

USER_ERRORS = (ValueError, OSError, tomllib.TOMLDecodeError)


def user_message(e: BaseException) -> str:
    """One line naming the file (when the error knows it) and the cause."""
    if isinstance(e, OSError):
        names = [str(n) for n in (e.filename, e.filename2) if n is not None]
        cause = e.strerror or str(e)
        return f"{' -> '.join(names)}: {cause}" if names else cause
    if isinstance(e, UnicodeDecodeError):
        return f"input is not UTF-8 text at byte {e.start}"
    return " ".join(str(e).split("\n")) or type(e).__name__


_interrupted = False


def _on_sigint(signum: int, frame: object) -> None:
    global _interrupted
    _interrupted = True
    raise KeyboardInterrupt


def _drop_recorded_interrupt(u: sys.UnraisableHookArgs) -> None:
    """A Ctrl-C swallowed in a finalizer is not printed: it is recorded, and acted on."""
    if not (_interrupted and issubclass(u.exc_type, KeyboardInterrupt)):
        sys.__unraisablehook__(u)


def check_interrupted() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C came, even one Python swallowed in a finalizer."""
    if _interrupted:
        raise KeyboardInterrupt


def run_main(body: Callable[[], int], prog: str) -> int:
    """body()'s exit status; a user's mistake printed as 'prog: error: ...' -> 2, Ctrl-C -> 130."""
    global _interrupted
    _interrupted = False
    # an ignored SIGINT (a background job) stays ignored
    own_sigint = signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if own_sigint:
        signal.signal(signal.SIGINT, _on_sigint)
        sys.unraisablehook = _drop_recorded_interrupt
    try:
        code = body()
        check_interrupted()
        return code
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except USER_ERRORS as e:
        print(f"{prog}: error: {user_message(e)}", file=sys.stderr)
        return EXIT_USER_ERROR
    finally:
        if own_sigint:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            sys.unraisablehook = sys.__unraisablehook__


def exit_process(code: int) -> None:
    """sys.exit(code), Ctrl-C ignored from here: a late one must not interrupt the
    interpreter's clean-up (atexit handlers) with a traceback once the work is done.

    An interrupted run (EXIT_INTERRUPTED) ends by SIGINT after that clean-up, as a program
    that handled Ctrl-C should (a shell's $? is 130 either way; a calling script sees the
    interrupt and stops too). Python 3.11 does this on its own, unasked, once a
    KeyboardInterrupt has passed through an exec() of a string (dataclasses and namedtuple
    create their methods so, at import) even if it was caught: the exit would be a signal
    or the status 130 by chance. A KeyboardInterrupt left to the interpreter, printed by no
    one (run_main has said "interrupted"), makes it always the signal."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if code == EXIT_INTERRUPTED:
        sys.excepthook = lambda *exc: None
        raise KeyboardInterrupt
    sys.exit(code)
