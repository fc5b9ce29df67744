"""Results you can trust (issue 13): a result folder is whole or absent, one run at a time,
and every user mistake is one line and exit 2 (Ctrl-C: SIGINT), never a traceback."""
from __future__ import annotations

import fcntl
import hashlib
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from co_sim import atomic
from co_sim.__main__ import main
from co_sim.plots import PLOT_FILES
from co_sim.scenario import REPO_ROOT

ROBUST = REPO_ROOT / "co_sim" / "scenarios" / "robust-multimodel.toml"
RUN_FILES = ("result.csv", "summary.json", *PLOT_FILES)
MARKER = "previous-run.marker"


def _digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def previous(tmp_path_factory, planner_trajectories) -> Path:
    """A finished run folder, marked, to be protected by every later run."""
    d = tmp_path_factory.mktemp("previous") / "run"
    assert main(["run", str(ROBUST), "--out", str(d), "--quiet"]) == 0
    (d / MARKER).write_text("old\n")
    return d


def _fresh_copy(previous: Path, tmp_path: Path) -> tuple[Path, dict[str, str]]:
    out = tmp_path / "run"
    shutil.copytree(previous, out)
    return out, _digest(out)


def _old_or_new(out: Path, old: dict[str, str]) -> str:
    """'old' when out is exactly the previous folder, 'new' when it is a whole new run."""
    assert out.is_dir(), f"{out} vanished"
    now = _digest(out)
    if MARKER in now:
        assert now == old, f"{out}: previous results changed: a mix of old and new"
        return "old"
    missing = [f for f in RUN_FILES if f not in now]
    assert not missing, f"{out}: new results lack {missing}"
    return "new"


def _no_leftovers(parent: Path) -> None:
    left = [p.name for p in parent.iterdir() if p.name.endswith((".partial", ".old"))]
    assert not left, f"left beside the results: {left}"


@pytest.mark.parametrize("phase", ["simulate", "write_csv", "write_summary", "plot_all"])
def test_ctrl_c_in_each_phase_leaves_the_previous_results(previous, tmp_path, monkeypatch, phase,
                                                          capsys):
    out, old = _fresh_copy(previous, tmp_path)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    target = "co_sim.master" if phase == "simulate" else "co_sim.outputs"
    monkeypatch.setattr(f"{target}.{phase}", interrupted)
    assert main(["run", str(ROBUST), "--out", str(out), "--quiet"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert _old_or_new(out, old) == "old"
    _no_leftovers(tmp_path)


@pytest.mark.slow
def test_sigint_at_several_instants_gives_old_or_new_never_a_mix(previous, tmp_path):
    seen = set()
    # instants counted from the run's first progress line (the program is up: a Ctrl-C in the
    # interpreter's own start-up is not the program's to handle), through simulating, writing,
    # plotting and moving into place; the last one never comes, the run finishes
    for k, delay in enumerate((0.0, 0.05, 0.3, 0.8, 1.3, None)):
        d = tmp_path / f"i{k}"
        d.mkdir()
        out, old = _fresh_copy(previous, d)
        # SIGINT at its default in the child, as a terminal gives it: a test run started in the
        # background (`make test &`) has it ignored, and an ignored SIGINT is inherited
        p = subprocess.Popen([sys.executable, "-m", "co_sim", "run", str(ROBUST), "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        assert p.stderr is not None
        first = p.stderr.readline()          # "[ 0.00 s] scenario ..."
        if delay is not None:
            time.sleep(delay)
            p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        err = first + err
        # interrupted: ended by SIGINT (a shell's 130), having said so
        assert p.returncode in (0, -signal.SIGINT), err
        assert (p.returncode == -signal.SIGINT) == ("co_sim: interrupted" in err), err
        assert "Traceback" not in err, err
        seen.add(_old_or_new(out, old))
        _no_leftovers(d)
    assert "new" in seen     # the last one finishes
    assert "old" in seen     # and an early Ctrl-C left the previous results


def test_a_second_run_into_the_same_folder_is_refused(previous, tmp_path, capsys):
    out, old = _fresh_copy(previous, tmp_path)
    with open(atomic.lock_path(out), "a+") as held:      # another run holds the folder
        fcntl.flock(held.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert main(["run", str(ROBUST), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "another run" in err and str(out) in err and len(err.strip().splitlines()) == 1
    assert _old_or_new(out, old) == "old"
    assert main(["run", str(ROBUST), "--out", str(out), "--quiet"]) == 0    # lock released
    assert _old_or_new(out, old) == "new"


def test_two_concurrent_runs_one_is_refused(previous, tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "co_sim", "run", str(ROBUST), "--out", str(out), "--quiet"]
    # the first draws the GIF too: it holds the folder for seconds after taking the lock
    first = subprocess.Popen(cmd + ["--gif"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and first.poll() is None:   # wait until it holds the lock
        lock = atomic.lock_path(out)
        if lock.exists() and lock.read_text().strip() == str(first.pid):
            break
        time.sleep(0.05)
    second = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    first.communicate(timeout=120)
    if second.returncode == 0:        # the first had finished already: nothing to prove
        pytest.fail("the first run ended before the second started; make the test wait longer")
    assert second.returncode == 2 and "another run" in second.stderr, second.stderr
    assert first.returncode == 0
    assert all((out / f).is_file() for f in (*RUN_FILES, "crossing.gif"))


def test_a_bench_log_without_its_trailer_is_incomplete(previous, tmp_path, capsys):
    from co_sim.log import COLUMNS, read_csv
    log = read_csv(previous / "result.csv")
    lines = [",".join(COLUMNS)] + [",".join(repr(float(log[c][i])) for c in COLUMNS)
                                   for i in range(len(log["t"]))]
    body = "\n".join(lines) + "\n"
    whole = tmp_path / "bench.csv"
    whole.write_text(body + "# fivebar-bench backend=fmu\n# result completed fault_code=0 fault=none\n")
    killed = tmp_path / "killed.csv"
    killed.write_text(body)
    assert main(["plot", str(whole), "--out", str(tmp_path / "p1")]) == 0
    assert main(["plot", str(killed), "--out", str(tmp_path / "p2")]) == 2
    assert "incomplete bench log" in capsys.readouterr().err
    assert not (tmp_path / "p2").exists()


def _scenario(tmp_path: Path, **replace: str) -> Path:
    text = ROBUST.read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    p = tmp_path / f"s{len(list(tmp_path.glob('s*.toml')))}.toml"
    p.write_text(text)
    return p


def _one_line_exit_2(argv: list[str], capsys, *words: str) -> None:
    assert main(argv + (["--quiet"] if argv[0] == "run" else [])) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err


def test_user_mistakes_are_one_line_and_exit_2(previous, tmp_path, capsys):
    header_only = tmp_path / "h.csv"
    header_only.write_text("t,x,y,xd,yd,xdd,ydd,q1,q2,qd1,qd2,qdd1,qdd2,kappa\n")
    robust_line = 'variant = "robust"'
    cases = {
        "header-only trajectory": (["run", str(_scenario(tmp_path, **{robust_line: f'file = "{header_only}"'})),
                                    "--out", str(tmp_path / "o")], ["h.csv", "0 data row"]),
        "/dev/zero trajectory": (["run", str(_scenario(tmp_path, **{robust_line: 'file = "/dev/zero"'})),
                                  "--out", str(tmp_path / "o")], ["/dev/zero", "not a regular file"]),
        "folder as scenario": (["run", str(tmp_path), "--out", str(tmp_path / "o")],
                               [str(tmp_path), "directory"]),
        "file as --out": (["run", str(ROBUST), "--out", str(header_only)], [str(header_only), "not a folder"]),
        "unwritable --out": (["run", str(ROBUST), "--out", "/proc/co_sim_out/run"], ["/proc/co_sim_out"]),
        "folder as --params": (["plot", str(previous / "result.csv"), "--out", str(tmp_path / "o"),
                                "--params", str(tmp_path)], [str(tmp_path), "directory"]),
    }
    cases["/dev/zero as log"] = (["plot", "/dev/zero", "--out", str(tmp_path / "o")],
                                 ["/dev/zero", "not a regular file"])
    bad_utf8 = tmp_path / "u.toml"
    bad_utf8.write_bytes(ROBUST.read_bytes().replace(b"robust", b"rob\xffust", 1))
    cases["invalid UTF-8"] = (["run", str(bad_utf8), "--out", str(tmp_path / "o")], ["u.toml", "UTF-8"])
    bad_params = tmp_path / "p.toml"
    bad_params.write_text("[geometry]\nl1 = -1\n")
    cases["bad [plant] params"] = (["run", str(_scenario(tmp_path, **{"[sensor]": f'[plant]\nparams = "{bad_params}"\n\n[sensor]'})),
                                    "--out", str(tmp_path / "o")], ["p.toml"])
    typo = _scenario(tmp_path, **{"[controller]": "[controller]\nwnn = 1.0"})
    cases["typo"] = (["run", str(typo), "--out", str(tmp_path / "o")], ["wnn", "did you mean"])
    for what, (argv, words) in cases.items():
        _one_line_exit_2(argv, capsys, *words)
        assert not (tmp_path / "o").exists(), what


def test_the_planner_refuses_a_period_that_would_not_fit(tmp_path, capsys):
    from trajectories.__main__ import main as plan_main
    assert plan_main(["plan", "--variant", "naive", "--out", str(tmp_path / "n.csv"),
                      "--period", "1e-9", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "more than" in err, err
    assert not (tmp_path / "n.csv").exists()
