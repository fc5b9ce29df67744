"""Shared user-input handling (userinput): typo suggestions in every TOML loader, bounded
regular-file reading, and the one error path of the command lines."""
from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

import fivebar_params
from co_sim import scenario as sc
from trajectories import config as planner_config
from userinput import InputFileError, read_text, replace_atomically, run_main, suggest


def test_suggest_names_the_closest_known_key():
    assert suggest("wnn", ["wn", "zeta"]) == " (did you mean 'wn'?)"
    assert suggest("qqqq", ["wn", "zeta"]) == ""


def test_every_loader_suggests_the_known_key_for_a_typo(tmp_path):
    p = tmp_path / "params.toml"
    p.write_text(fivebar_params.DEFAULT_FILE.read_text().replace("l1 =", "l11 =", 1))
    with pytest.raises(fivebar_params.ParamsError, match=r"l11 \(did you mean 'l1'\?\)"):
        fivebar_params.load(p)
    c = tmp_path / "planner.toml"
    c.write_text(planner_config.DEFAULT_FILE.read_text().replace("duration =", "durration =", 1))
    with pytest.raises(planner_config.ConfigError, match=r"durration \(did you mean 'duration'\?\)"):
        planner_config.load(c)
    with pytest.raises(sc.ScenarioError, match=r"\[sensor\] delay_step \(did you mean 'delay_steps'\?\)"):
        sc.parse({"trajectory": {"variant": "robust"}, "controller": {"variant": "full"},
                  "sensor": {"delay_step": 1}}, "s.toml",
                 check_files=False)


def test_read_text_refuses_what_is_not_a_small_utf8_regular_file(tmp_path):
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * 101)
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"a = 1\n\xff\n")
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    for path, limit, what in ((tmp_path / "none.toml", 100, "does not exist"),
                              (tmp_path, 100, "is a directory"),
                              ("/dev/zero", 100, "not a regular file"),
                              (fifo, 100, "not a regular file"),   # refused, not waited on
                              (big, 100, "101 bytes, more than the 100"),
                              (bad, 100, "byte 6 is not UTF-8")):
        with pytest.raises(InputFileError, match=what):
            read_text(path, "config", limit)
    assert read_text(big, "config", 101) == "#" * 101


def test_run_main_one_line_exit_2_130_and_bugs_keep_their_traceback(capsys):
    def user_error() -> int:
        open("/nonexistent/dir/file")
        return 0

    def interrupted() -> int:
        raise KeyboardInterrupt

    def bug() -> int:
        raise KeyError("a bug")

    assert run_main(user_error, "prog") == 2
    err = capsys.readouterr().err
    assert err == "prog: error: /nonexistent/dir/file: No such file or directory\n"
    assert run_main(interrupted, "prog") == 130
    assert capsys.readouterr().err == "prog: interrupted\n"
    with pytest.raises(KeyError):
        run_main(bug, "prog")


class _SendsCtrlCWhenCollected:
    """A Ctrl-C that lands in a finalizer: Python drops an exception raised there."""
    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(100):    # bytecodes: the signal handler runs here, inside __del__
            pass


def test_a_ctrl_c_python_swallows_in_a_finalizer_still_interrupts_and_keeps_the_old_results(
        tmp_path, capfd):
    from co_sim.atomic import result_folder
    out = tmp_path / "run"
    out.mkdir()
    (out / "result.csv").write_text("old\n")

    def body() -> int:
        with result_folder(out) as tmp:
            (tmp / "result.csv").write_text("new\n")
            _SendsCtrlCWhenCollected()      # collected at once: the Ctrl-C is swallowed
            reached_the_end[0] = True
        return 0

    reached_the_end = [False]
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        code = run_main(body, "prog")
    finally:
        signal.signal(signal.SIGINT, previous)
    assert reached_the_end[0]               # the body did not see it: Python dropped it
    assert code == 130
    assert (out / "result.csv").read_text() == "old\n"
    err = capfd.readouterr().err
    assert err == "prog: interrupted\n", err    # no "Exception ignored ... Traceback"
    assert signal.getsignal(signal.SIGINT) is previous


def test_a_swallowed_ctrl_c_keeps_the_old_file_of_replace_atomically(tmp_path):
    target = tmp_path / "f.csv"
    target.write_text("old\n")

    def body() -> int:
        _SendsCtrlCWhenCollected()
        replace_atomically(target, b"new\n")
        return 0

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert run_main(body, "prog") == 130
    finally:
        signal.signal(signal.SIGINT, previous)
    assert target.read_text() == "old\n"
    assert not list(tmp_path.glob(".f.csv.*"))


@pytest.mark.parametrize("through_exec", [False, True])
def test_an_interrupted_command_always_ends_by_sigint_after_saying_so(through_exec, tmp_path):
    """Python 3.11 ends a process by SIGINT, unasked, once a KeyboardInterrupt has passed
    through an exec() of a string (as when a Ctrl-C lands while dataclasses build their
    methods at import), even one caught: the exit of an interrupted run was the status 130
    or the signal by chance. exit_process makes it always the signal (a shell's 130)."""
    import subprocess
    import sys
    interrupt = "os.kill(os.getpid(), signal.SIGINT); time.sleep(1)"
    body = f"exec({interrupt!r})" if through_exec else interrupt
    prog = tmp_path / "prog.py"
    prog.write_text(f"""import os, signal, sys, time
sys.path.insert(0, {str(Path(__file__).parents[1])!r})
from userinput import exit_process, run_main
def body():
    {body}
    return 0
exit_process(run_main(body, "prog"))
""")
    p = subprocess.run([sys.executable, "-m", "prog"], capture_output=True, text=True, timeout=60,
                       cwd=tmp_path,
                       preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert (p.returncode, p.stderr) == (-signal.SIGINT, "prog: interrupted\n")
