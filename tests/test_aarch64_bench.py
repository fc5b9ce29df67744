"""fivebar-bench for aarch64 Linux (build/bin/aarch64-linux/fivebar-bench, tools/cross/) runs
the software-in-the-loop crossing under qemu-user and logs what the native bench logs.

The bench's fmu backend loads binaries/linux64/<id>.so of an FMI 2 FMU (FMI 2 names no aarch64
platform folder), so the aarch64 run gets a copy of FiveBar.fmu whose linux64 binary is the
aarch64 build of the FMU's own sources/ (plant_fmu/tools/build_from_sources.py)."""
from __future__ import annotations

import os
import subprocess
import zipfile
from pathlib import Path

import numpy as np

from co_sim.log import read_csv
from controller.bench.tests.bench_trajectory import write_crossing
from controller.bench.tests.harness import BENCH, base_config, crossed, write_toml
from plant_fmu.tools.build_from_sources import build as build_from_sources

ROOT = Path(__file__).resolve().parents[1]
FMU2 = ROOT / "build" / "fmu" / "FiveBar.fmu"
BENCH_A64 = ROOT / "build" / "bin" / "aarch64-linux" / "fivebar-bench"
SYSROOT = ROOT / "build" / "arm64" / "sysroot"
TIMEOUT = 900  # s, under qemu on a loaded machine


def with_linux64_binary(fmu: Path, so: Path, out: Path) -> Path:
    """A copy of fmu whose binaries/linux64/FiveBar.so is `so`."""
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = so.read_bytes() if item.filename == "binaries/linux64/FiveBar.so" \
                else zin.read(item.filename)
            zout.writestr(item, data)
    return out


def run(bench: list[str], fmu: Path, trajectory: Path, tmp: Path, name: str) -> dict:
    cfg = base_config("fmu", "free")
    cfg["fmu"]["path"] = str(fmu)
    config = write_toml(tmp / f"{name}.toml", cfg)
    log = tmp / f"{name}.csv"
    p = subprocess.run([*bench, "--config", str(config), "--trajectory", str(trajectory),
                        "--log", str(log)], capture_output=True, text=True, timeout=TIMEOUT,
                       env=dict(os.environ))
    assert p.returncode == 0, f"{name} bench failed ({p.returncode}): {p.stderr[-2000:]}"
    return read_csv(log)


def test_aarch64_bench_logs_the_native_sil_crossing(tmp_path):
    assert BENCH_A64.exists(), f"{BENCH_A64} is missing: run `make build`"
    so = tmp_path / "aarch64" / "FiveBar.so"
    build_from_sources(FMU2, "aarch64-linux", so)
    fmu_a64 = with_linux64_binary(FMU2, so, tmp_path / "FiveBar-aarch64.fmu")
    trajectory = write_crossing(tmp_path / "crossing.csv")
    libs = f"{SYSROOT}/usr/lib/aarch64-linux-gnu:{SYSROOT}/lib/aarch64-linux-gnu"
    native = run([str(BENCH)], FMU2, trajectory, tmp_path, "native")
    a64 = run(["qemu-aarch64", "-L", "/usr/aarch64-linux-gnu", "-E", f"LD_LIBRARY_PATH={libs}",
               str(BENCH_A64)], fmu_a64, trajectory, tmp_path, "aarch64")
    assert crossed(native), "the SIL crossing must cross kappa = 0"
    assert len(a64["t"]) == len(native["t"])
    np.testing.assert_array_equal(a64["t"], native["t"])
    for c in ("q1", "q2"):
        np.testing.assert_allclose(a64[c], native[c], rtol=0, atol=1e-9, err_msg=c)
    np.testing.assert_array_equal(a64["fault_code"], native["fault_code"])
