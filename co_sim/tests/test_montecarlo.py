"""Monte Carlo machinery: Dask, one file per sample, resume after an interruption."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from co_sim import atomic, model_error, montecarlo
from co_sim.scenario import REPO_ROOT

N = 14


def scenario(d: Path, traj: Path, name: str, variant: str, seed: int = 7) -> Path:
    p = d / f"{name}.toml"
    p.write_text(f"""name = "{name}"
[trajectory]
file = "{traj}"
[controller]
variant = "{variant}"
[sensor]
encoder_counts = 0
velocity = "plant"
[simulation]
settle_time = 0.05
[montecarlo]
samples = {N}
seed = {seed}
""")
    return p


def test_draws_are_reproducible_and_shared() -> None:
    r = {"inertia": 0.3, "payload": 0.2, "friction": 0.5}
    a, b = model_error.draw(r, 1, 5), model_error.draw(r, 1, 5)
    assert a == b and a != model_error.draw(r, 1, 6) and a != model_error.draw(r, 2, 5)
    errs = [model_error.draw(r, 1, i) for i in range(200)]
    assert max(abs(e.inertia) for e in errs) <= 0.3 and max(abs(e.friction) for e in errs) <= 0.5
    assert max(e.inertia for e in errs) > 0.25 and min(e.inertia for e in errs) < -0.25


def test_scenarios_must_agree_on_draws(tmp_path: Path, line_traj: Path) -> None:
    a = scenario(tmp_path, line_traj, "a", "multimodel")
    b = scenario(tmp_path, line_traj, "b", "full", seed=8)
    with pytest.raises(montecarlo.SweepError, match=r"\[montecarlo\] seed"):
        montecarlo.plan([a, b], tmp_path, None)


def test_sweep_resumes_after_interruption(tmp_path: Path, line_traj: Path, plant_fmu2: Path) -> None:
    scen = scenario(tmp_path, line_traj, "line-mm", "multimodel")
    out = tmp_path / "mc"
    cmd = [sys.executable, "-m", "co_sim", "montecarlo", str(scen), "--out", str(out),
           "--workers", "2", "--no-progress", "--log-samples"]
    proc = subprocess.Popen(cmd, cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            text=True, start_new_session=True)
    done_lines = 0
    assert proc.stdout is not None
    for line in proc.stdout:          # blocks on the sweep's own progress, no sleeping
        if line.startswith("sample done"):
            done_lines += 1
            if done_lines == 2:
                os.killpg(proc.pid, signal.SIGKILL)  # the hardest interruption: no cleanup at all
                break
    proc.wait(timeout=60)
    assert not out.exists()           # killed: nothing moved into place
    partial = atomic.partial_path(out)  # the unfinished sweep waits there to be resumed
    finished = sorted((partial / "line-mm").glob("sample_*.json"))
    assert 2 <= len(finished) < N, "the interruption came too late to test a resume"
    before = {f.name: f.stat().st_mtime_ns for f in finished}
    (partial / "line-mm" / "sample_00013.json").write_text('{"torn')   # a half-written file is redone

    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        r = subprocess.run(cmd[:-4] + ["--scheduler", c.scheduler_address, "--no-progress",
                                       "--log-samples"], cwd=REPO_ROOT, capture_output=True,
                           text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = [(ln.split()[2], int(ln.split()[3])) for ln in r.stdout.splitlines()
             if ln.startswith("sample done")]
    agg = json.loads((out / "montecarlo.json").read_text())
    assert not partial.exists()       # moved into place
    finished = [out / "line-mm" / f.name for f in finished]
    redone = {i for _, i in lines}
    assert redone == set(range(N)) - {int(f.stem.split("_")[1]) for f in finished} | {13}
    for f in finished:                # finished samples were not run again
        if f.name != "sample_00013.json":
            assert f.stat().st_mtime_ns == before[f.name]    # renames keep the mtime
    files = sorted((out / "line-mm").glob("sample_*.json"))
    assert len(files) == N
    samples = [json.loads(f.read_text()) for f in files]
    assert [s["sample"] for s in samples] == list(range(N))
    assert len({s["model_error"]["inertia"] for s in samples}) == N
    a = agg["scenarios"]["line-mm"]
    assert a["success_rate"] == pytest.approx(sum(s["success"] for s in samples) / N)
    assert a["peak_torque_Nm"]["max"] == pytest.approx(max(s["max_abs_torque_Nm"] for s in samples))
    for f in ("montecarlo.json", "montecarlo.md", "montecarlo.png"):
        assert (out / f).stat().st_size > 100


def test_resume_with_other_inputs_is_refused(tmp_path: Path, line_traj: Path, plant_fmu2: Path) -> None:
    traj = tmp_path / "line.csv"
    traj.write_text(line_traj.read_text())
    scen = scenario(tmp_path, traj, "line-mm", "multimodel")
    out = tmp_path / "mc"
    montecarlo.sweep([scen], out, samples=1, workers=1, progress=False)
    assert (out / "line-mm" / "sweep.json").exists()
    traj.write_text(traj.read_text() + "# edited\n")     # same name, other content
    with pytest.raises(montecarlo.SweepError, match=r"changed: trajectory"):
        montecarlo.sweep([scen], out, samples=2, workers=1, progress=False)
    assert not (out / "line-mm" / "sample_00001.json").exists()
    (out / "line-mm" / "sweep.json").unlink()               # samples of unknown origin
    with pytest.raises(montecarlo.SweepError, match=r"no sweep.json"):
        montecarlo.sweep([scen], out, samples=2, workers=1, progress=False)


def test_batch_in_a_warm_worker_equals_samples_run_alone(tmp_path: Path, line_traj: Path,
                                                         plant_fmu2: Path) -> None:
    """A batch (the scenario loaded once, the FMU libraries loaded by the first sample and
    reused) writes the same summaries as each sample run alone in a fresh process."""
    scen = str(scenario(tmp_path, line_traj, "line-mm", "multimodel"))
    ranges = {"inertia": 0.3, "payload": 0.3, "friction": 0.3}
    idx = [0, 5, 3]
    montecarlo.run_batch(scen, idx, ranges, 7, [str(tmp_path / f"b{i}.json") for i in idx])
    timing = {"wall_time_s", "loop_time_s", "real_time_factor", "loop_real_time_factor"}
    for i in idx[1:]:
        code = ("import sys; from co_sim import montecarlo; montecarlo.run_sample(sys.argv[1], int(sys.argv[2]), "
                f"{ranges!r}, 7, sys.argv[3])")
        subprocess.run([sys.executable, "-c", code, scen, str(i), str(tmp_path / f"a{i}.json")], cwd=REPO_ROOT,
                       check=True, timeout=120)
        a, b = (json.loads((tmp_path / f"{k}{i}.json").read_text()) for k in "ab")
        assert set(a) == set(b) and {k: v for k, v in a.items() if k not in timing} == \
            {k: v for k, v in b.items() if k not in timing}, f"sample {i}"
    assert json.loads((tmp_path / "b5.json").read_text()) != json.loads((tmp_path / "b3.json").read_text())


def _same_size_edit(path: Path) -> None:
    """Change the leading digit of a middle row's y (~0.08 m), same size and mtime."""
    st = path.stat()
    lines = path.read_text().split("\n")
    row = lines[len(lines) // 2].split(",")
    i = next(k for k, ch in enumerate(row[2]) if ch in "123456789")
    row[2] = row[2][:i] + ("1" if row[2][i] != "1" else "2") + row[2][i + 1:]
    lines[len(lines) // 2] = ",".join(row)
    path.write_text("\n".join(lines))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert path.stat().st_size == st.st_size and path.stat().st_mtime_ns == st.st_mtime_ns


def test_trajectory_cache_rereads_an_edited_file_and_keeps_files_apart(tmp_path: Path) -> None:
    """The per-worker trajectory cache serves a file's data only while its text is unchanged:
    an edit of the same size and modification time is seen; two files never share data."""
    import numpy as np

    from co_sim import trajectory_file
    from co_sim.tests.conftest import line_trajectory

    a = line_trajectory(tmp_path / "a.csv")
    b = line_trajectory(tmp_path / "b.csv", end=(0.02, 0.05))
    ta, _ = trajectory_file.read_cached(a)
    assert trajectory_file.read_cached(a)[0] is ta          # unchanged: served from the cache
    tb, _ = trajectory_file.read_cached(b)
    assert tb.path == b and np.array_equal(tb.data, trajectory_file.read(b).data)
    assert not np.array_equal(tb.data, ta.data)
    _same_size_edit(a)
    ta2, _ = trajectory_file.read_cached(a)
    assert ta2 is not ta and np.array_equal(ta2.data, trajectory_file.read(a).data)
    assert not np.array_equal(ta2.data, ta.data)
    with pytest.raises(ValueError):                          # shared: nobody may change it
        ta2.data[0, 0] = 1.0


def test_controller_trajectory_cache_follows_text_and_geometry(tmp_path: Path) -> None:
    """The C trajectory kept per worker is checked again after an edit (the edited x no longer
    matches q: refused) and for another geometry (refused: q is not its IGM)."""
    from controller import binding
    from co_sim import master, trajectory_file
    from co_sim.tests.conftest import line_trajectory
    import fivebar_params

    p = fivebar_params.load()
    a = line_trajectory(tmp_path / "a.csv")
    _, text = trajectory_file.read_cached(a)
    t1 = master._controller_trajectory(binding, a, text, p, 1e-6)
    assert master._controller_trajectory(binding, a, text, p.with_changes(m1=2 * p.m1), 1e-6) is t1
    assert t1.rows().tobytes() == binding.Trajectory.load(a, p, tol=1e-6).rows().tobytes()
    with pytest.raises(binding.ControllerError, match="IGM"):
        master._controller_trajectory(binding, a, text, p.with_changes(l1=1.01 * p.l1), 1e-6)
    _same_size_edit(a)
    _, text2 = trajectory_file.read_cached(a)
    with pytest.raises(binding.ControllerError, match=str(a)):
        master._controller_trajectory(binding, a, text2, p, 1e-6)


def test_cached_set_up_gives_the_same_summaries(tmp_path: Path, line_traj: Path, plant_fmu2: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    """Samples run with the per-worker trajectory caches equal, field by field (timings
    aside), the same samples with every trajectory read and checked afresh."""
    from co_sim import trajectory_file

    scen = str(scenario(tmp_path, line_traj, "line-mm", "multimodel"))
    ranges = {"inertia": 0.3, "payload": 0.3, "friction": 0.3}
    idx = [0, 4, 9]
    timing = {"wall_time_s", "loop_time_s", "real_time_factor", "loop_real_time_factor"}
    montecarlo.run_batch(scen, idx, ranges, 7, [str(tmp_path / f"c{i}.json") for i in idx])
    monkeypatch.setattr(trajectory_file, "read_cached", lambda p: (trajectory_file.read(p), None))
    montecarlo.run_batch(scen, idx, ranges, 7, [str(tmp_path / f"u{i}.json") for i in idx])
    for i in idx:
        c, u = (json.loads((tmp_path / f"{k}{i}.json").read_text()) for k in "cu")
        assert {k: v for k, v in c.items() if k not in timing} == \
            {k: v for k, v in u.items() if k not in timing}, f"sample {i}"
