"""The FMUs' binaries for every shipped platform: which ones, what they need to load (glibc 2.17,
no DLL beyond Windows' own), and that each computes the native crossings (platform_driver.c
built for the platform; win64 under wine, aarch64 under qemu-user). Also the source FMU:
compiled from sources/ alone, it reproduces the shipped binary."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import zipfile
from pathlib import Path
from urllib.parse import quote

import numpy as np
import pytest
from fmpy.build import build_platform_binary

from plant_fmu.tests.conftest import BUILD, FMU2, FMU3, ROOT
from plant_fmu.tools.build_from_sources import build as build_from_sources

CONTROLLER2 = BUILD / "fmu" / "FiveBarController.fmu"
CONTROLLER3 = BUILD / "fmu" / "FiveBarController-fmi3.fmu"
PLATFORMS = {2: ["linux64", "win64"], 3: ["x86_64-linux", "x86_64-windows", "aarch64-linux"]}
FMUS = {FMU2: ("FiveBar", 2), FMU3: ("FiveBar", 3), CONTROLLER2: ("FiveBarController", 2),
        CONTROLLER3: ("FiveBarController", 3)}
DRIVER = {"native": BUILD / "bin" / "platform_driver",
          "x86_64-windows": BUILD / "bin" / "x86_64-windows" / "platform_driver.exe",
          "aarch64-linux": BUILD / "bin" / "aarch64-linux" / "platform_driver"}
WINE = shutil.which("wine64") or "/usr/lib/wine/wine64"
EMULATOR_TIMEOUT = 900  # s; wine's first start creates its prefix (slow on a loaded machine)


def binary_name(platform: str, identifier: str) -> str:
    return f"{identifier}.dll" if "win" in platform else f"{identifier}.so"


def extract_binary(fmu: Path, platform: str, dest: Path) -> Path:
    identifier, _ = FMUS[fmu]
    name = f"binaries/{platform}/{binary_name(platform, identifier)}"
    with zipfile.ZipFile(fmu) as z:
        z.extract(name, dest)
    return dest / name


def glibc_versions(so: Path) -> set[tuple[int, ...]]:
    """The GLIBC_x.y versions the dynamic symbol table of `so` requires (objdump -T)."""
    head = so.read_bytes()[:20]
    objdump = "aarch64-linux-gnu-objdump" if head[18] == 0xB7 else "objdump"  # e_machine AArch64
    text = subprocess.run([objdump, "-T", str(so)], capture_output=True, text=True,
                          check=True).stdout
    return {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)\)?\s", text)}


@pytest.mark.parametrize("fmu", list(FMUS), ids=lambda p: p.name)
def test_fmu_ships_every_platform(fmu):
    identifier, version = FMUS[fmu]
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
    for p in PLATFORMS[version]:
        assert f"binaries/{p}/{binary_name(p, identifier)}" in names, (fmu.name, p)


@pytest.mark.parametrize("fmu", list(FMUS), ids=lambda p: p.name)
def test_linux_binaries_need_at_most_glibc_2_17(fmu, tmp_path):
    """manylinux2014 baseline: no versioned glibc symbol above GLIBC_2.17 in any Linux binary."""
    _, version = FMUS[fmu]
    for p in PLATFORMS[version]:
        if "linux" not in p:
            continue
        versions = glibc_versions(extract_binary(fmu, p, tmp_path))
        assert versions, f"{fmu.name} {p}: objdump -T found no GLIBC symbol versions"
        assert max(versions) <= (2, 17), (fmu.name, p, sorted(versions)[-3:])


@pytest.mark.parametrize("fmu", list(FMUS), ids=lambda p: p.name)
def test_windows_binaries_export_fmi_and_need_only_system_dlls(fmu, tmp_path):
    identifier, version = FMUS[fmu]
    for p in PLATFORMS[version]:
        if "win" not in p:
            continue
        dll = extract_binary(fmu, p, tmp_path)
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(dll)], capture_output=True,
                              text=True, check=True).stdout
        dlls = {d.lower() for d in re.findall(r"DLL Name: (\S+)", dump)}
        assert dlls <= {"kernel32.dll", "msvcrt.dll"}, (fmu.name, p, dlls)  # SUNDIALS inside
        table = dump[dump.index("[Ordinal/Name Pointer] Table"):]
        exported = set(re.findall(r"\]\s+(fmi\w+)", table))
        assert all(n.startswith(f"fmi{version}") for n in exported), exported
        assert {f"fmi{version}DoStep", f"fmi{version}FreeInstance"} <= exported, (fmu.name, p)


def run_driver(platform: str, version: int, binary: Path, scenario: str,
               *extra: str) -> np.ndarray:
    """platform_driver's trajectory (t q1 q2 qd1 qd2 kappa [tau1 tau2] per row) for one binary."""
    drv = DRIVER[platform]
    assert drv.exists(), f"{drv} is missing: run `make build`"
    env = dict(os.environ)
    cmd = [str(drv), str(version), str(binary), scenario, *extra]
    if platform == "x86_64-windows":
        prefix = BUILD / "wine"
        prefix.mkdir(exist_ok=True)
        env.update(WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
        cmd = [WINE, *cmd]
    elif platform == "aarch64-linux":
        cmd = ["qemu-aarch64", "-L", "/usr/aarch64-linux-gnu", *cmd]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=EMULATOR_TIMEOUT)
    assert r.returncode == 0, f"{platform} driver failed ({r.returncode}): {r.stderr[-2000:]}"
    return np.loadtxt(r.stdout.splitlines())


CASES = [(2, "win64", "x86_64-windows"), (3, "x86_64-windows", "x86_64-windows"),
         (3, "aarch64-linux", "aarch64-linux")]


@pytest.mark.parametrize("scenario", ["free", "torque"])
@pytest.mark.parametrize("version,platform,runner", CASES, ids=[f"fmi{v}-{p}" for v, p, _ in CASES])
def test_platform_binary_computes_the_native_crossing(version, platform, runner, scenario,
                                                      tmp_path):
    fmu = FMU2 if version == 2 else FMU3
    native = run_driver("native", version, extract_binary(fmu, PLATFORMS[version][0], tmp_path),
                        scenario)
    other = run_driver(runner, version, extract_binary(fmu, platform, tmp_path), scenario)
    kappa = native[:, 5]
    assert kappa.max() > 0.1 and kappa.min() < -0.1, "the scenario must cross kappa = 0"
    assert other.shape == native.shape
    np.testing.assert_array_equal(other[:, 0], native[:, 0])
    np.testing.assert_allclose(other[:, 1:3], native[:, 1:3], rtol=0, atol=1e-9)  # q, rad


def resources_argument(version: int, runner: str, resources: Path) -> str:
    """The controller's resource location as that platform's importer passes it (FMI 2: a file:
    URI; FMI 3: a path ending in a separator), percent-encoded for the driver's argv."""
    posix = quote(resources.as_posix())
    if runner == "x86_64-windows":  # wine maps Z: to /
        return (f"file:///Z:{posix}/" if version == 2
                else "Z:" + posix.replace("/", "%5C") + "%5C")
    return f"file://{posix}/" if version == 2 else posix + "/"


@pytest.mark.parametrize("version,platform,runner", CASES, ids=[f"fmi{v}-{p}" for v, p, _ in CASES])
def test_plant_and_controller_loop_on_each_platform(version, platform, runner, tmp_path):
    """The controller FMU's binary of the platform drives the plant's, reading its default
    trajectory from a resources folder with a non-ASCII name: the native loop to 1e-9 rad."""
    plant = FMU2 if version == 2 else FMU3
    ctrl = CONTROLLER2 if version == 2 else CONTROLLER3
    resources = tmp_path / "Fünfgelenk ü" / "resources"
    with zipfile.ZipFile(ctrl) as z:
        z.extract("resources/trajectory.csv", resources.parent)
    lines = [ln for ln in (resources / "trajectory.csv").read_text().splitlines()
             if ln and not ln.startswith("#")]
    row = dict(zip(lines[0].split(","), lines[1].split(",")))
    runs = {}
    for name, plat in (("native", PLATFORMS[version][0]), (runner, platform)):
        d = tmp_path / plat
        runs[name] = run_driver(name, version, extract_binary(plant, plat, d), "loop",
                                str(extract_binary(ctrl, plat, d)),
                                resources_argument(version, name, resources), row["q1"], row["q2"])
    native, other = runs["native"], runs[runner]
    assert np.abs(native[:, 1:3] - native[0, 1:3]).max() > 0.1, "the loop must move the robot"
    assert other.shape == native.shape
    np.testing.assert_allclose(other[:, 1:3], native[:, 1:3], rtol=0, atol=1e-9)  # q, rad


@pytest.mark.parametrize("how", ["fmpy", "plain"])
@pytest.mark.parametrize("version", [2, 3])
def test_source_fmu_compiles_and_reproduces_the_shipped_binary(version, how, tmp_path):
    """sources/ alone (SourceFiles / buildDescription.xml) builds a binary that gives the shipped
    one's free crossing to 1e-12 rad: with fmpy's build_platform_binary (CMake) or with the plain
    compiler call of plant_fmu/tools/build_from_sources.py (the README's recipe)."""
    fmu = FMU2 if version == 2 else FMU3
    native_platform = PLATFORMS[version][0]
    shipped = run_driver("native", version, extract_binary(fmu, native_platform, tmp_path / "s"),
                         "free")
    unzipped = tmp_path / "u"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipped)
    shutil.rmtree(unzipped / "binaries")
    so = unzipped / "binaries" / native_platform / "FiveBar.so"
    if how == "fmpy":
        (tmp_path / "b").mkdir()
        build_platform_binary(unzipped, tmp_path / "b")
    else:
        build_from_sources(fmu, native_platform, so, work=tmp_path / "w")
    assert so.is_file(), f"{how} build made no {so}"
    rebuilt = run_driver("native", version, so, "free")
    np.testing.assert_allclose(rebuilt[:, 1:3], shipped[:, 1:3], rtol=0, atol=1e-12)


def test_sources_hold_sundials_licence_and_config_headers():
    with zipfile.ZipFile(FMU3) as z:
        names = set(z.namelist())
        licence = z.read("sources/sundials_src/LICENSE").decode()
        bd = z.read("sources/buildDescription.xml").decode()
    assert "BSD 3-Clause" in licence or "Redistribution and use" in licence
    assert {"sources/sundials/sundials_config.h", "sources/sundials/sundials_export.h",
            "sources/ida/ida.h", "sources/sundials_src/ida.c"} <= names
    for c in (n for n in names if n.startswith("sources/") and n.endswith(".c")):
        assert f'name="{c[len("sources/"):]}"' in bd, c
    assert ROOT.joinpath("plant_fmu", "sundials", "fetch_sources.sh").is_file()
