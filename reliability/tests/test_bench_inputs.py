"""Bad FMU files given to the bench runtime's FMU loader (the regressions of the libFuzzer
findings, end to end): refused before anything runs, with the reason, never a crash."""
from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from controller.bench.tests.bench_trajectory import write_crossing
from controller.bench.tests.harness import FMU, base_config, run_bench, write_toml

EXIT_BACKEND = 3


def _fmu(path: Path, entries: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        for name, data in entries.items():
            z.writestr(zipfile.ZipInfo(name), data)
    return path


def _run(tmp: Path, fmu: Path):
    cfg = base_config("fmu", "free")
    cfg["fmu"]["path"] = str(fmu)
    traj = write_crossing(tmp / "c.csv")
    return run_bench(write_toml(tmp / "c.toml", cfg), traj, tmp / "log.csv")


def _model_description() -> bytes:
    with zipfile.ZipFile(FMU) as z:
        return z.read("modelDescription.xml")


def test_model_identifier_with_a_path_is_refused(tmp_path: Path) -> None:
    """modelIdentifier names binaries/linux64/<id>.so: "../../x" would load a library outside the FMU."""
    md = _model_description().replace(b'modelIdentifier="FiveBar"', b'modelIdentifier="../../../tmp/x"')
    assert b"../../../tmp/x" in md
    run = _run(tmp_path, _fmu(tmp_path / "trav.fmu", {"modelDescription.xml": md}))
    assert run.returncode == EXIT_BACKEND, run.stderr
    assert 'modelIdentifier = "../../../tmp/x" is not a C identifier' in run.stderr


@pytest.mark.parametrize("entries", [
    {"": b"x"},                                  # an entry without a name
    {"../../escape.txt": b"x", "/abs.txt": b"y"},  # names leaving the folder
    {"dir/": b""},
])
def test_odd_zip_entries_never_crash(tmp_path: Path, entries: dict[str, bytes]) -> None:
    run = _run(tmp_path, _fmu(tmp_path / "odd.fmu", {**entries, "modelDescription.xml": _model_description()}))
    assert run.returncode == EXIT_BACKEND, run.stderr  # no binary inside: refused at dlopen
    assert "FMU" in run.stderr and not (tmp_path.parent / "escape.txt").exists()


def test_not_a_zip_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "garbage.fmu"
    p.write_bytes(b"PK\x03\x04 not really")
    run = _run(tmp_path, p)
    assert run.returncode == EXIT_BACKEND and "cannot open as a zip" in run.stderr, run.stderr
