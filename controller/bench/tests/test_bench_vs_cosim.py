"""The fmu backend's closed loop equals co_sim's for the same scenario (same FMU, same C
controller, same sensor model: 17-bit encoders, difference velocity, one period of delay,
controller model off by +20 % inertia, -15 % payload, +30 % friction)."""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

import fivebar_params
from co_sim.log import read_csv
from co_sim.model_error import INERTIA_FIELDS, FRICTION_FIELDS, PAYLOAD_FIELDS, controller_params
from co_sim.scenario import ModelError

from .harness import PY, REPO, base_config, run_bench, write_toml

ERR = ModelError(inertia=0.2, payload=-0.15, friction=0.3)


def test_fmu_backend_equals_co_sim(crossing: Path, tmp_path: Path) -> None:
    write_toml(tmp_path / "scenario.toml", {
        "trajectory": {"file": str(crossing)},
        "controller": {"variant": "multimodel", "implementation": "binding", "wn": "60 rad/s",
                       "zeta": 1.0, "kappa_on": 0.25, "kappa_off": 0.2, "blend": True},
        "model_error": {"inertia": ERR.inertia, "payload": ERR.payload, "friction": ERR.friction},
        "sensor": {"encoder_counts": 131072, "delay_steps": 1, "velocity": "difference"},
        "simulation": {"period": "1 ms", "settle_time": "0.2 s"},
    })
    p = subprocess.run([PY, "-m", "co_sim", "run", str(tmp_path / "scenario.toml"), "--out",
                        str(tmp_path / "cosim")], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    ref = read_csv(tmp_path / "cosim" / "result.csv")

    model = controller_params(fivebar_params.load(), ERR)
    cfg = base_config("fmu", "free")
    cfg["controller"]["model"] = {f: float(getattr(model, f))
                                  for f in INERTIA_FIELDS + PAYLOAD_FIELDS + FRICTION_FIELDS}
    run = run_bench(write_toml(tmp_path / "sil.toml", cfg), crossing, tmp_path / "bench.csv")
    assert run.returncode == 0, run.stderr
    b = run.log()
    n = len(ref["t"])  # co_sim stops at the end of the settle time; the bench then ramps down
    assert len(b["t"]) > n
    assert np.allclose(b["t"][:n], ref["t"], atol=1e-12)
    # the same measurements (co_sim logs them as q*_meas), the same demands, the same plant
    for mine, theirs in (("q1", "q1_meas"), ("q2", "q2_meas")):
        assert np.max(np.abs(b[mine][:n] - ref[theirs])) < 1e-12, mine
    for c in ("tau1_demand", "tau2_demand", "q1_ref", "q2_ref", "model_weight"):
        assert np.max(np.abs(b[c][:n] - ref[c])) < 1e-9, c
    for c in ("x", "y"):
        assert np.max(np.abs(b[c][:n] - ref[c])) < 1e-8, c
    # both log the torque commanded this sample (co_sim adds what its delay line applies);
    # co_sim's last sample is the bench's first of the stop ramp
    for c in ("tau1", "tau2", "saturated", "fault_code"):
        assert np.max(np.abs(b[c][:n - 1] - ref[c][:n - 1])) < 1e-9, c
    assert np.all(np.abs(b["tau1"][n - 1:]) <= np.abs(ref["tau1"][n - 1]) + 1e-15)
