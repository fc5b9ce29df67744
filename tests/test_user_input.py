"""Shared user-input handling (userinput): typo suggestions in every TOML loader, bounded
regular-file reading, and the one error path of the command lines."""
from __future__ import annotations

import os

import pytest

import fivebar_params
from co_sim import scenario as sc
from trajectories import config as planner_config
from userinput import InputFileError, read_text, run_main, suggest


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
