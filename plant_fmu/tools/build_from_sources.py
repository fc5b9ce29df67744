"""Compile an FMU's binary for one platform from the FMU's sources/ alone (a plain compiler call).

    python plant_fmu/tools/build_from_sources.py --fmu X.fmu --platform x86_64-windows \
        --out build/fmu/X/x86_64-windows/X.dll [--cc x86_64-w64-mingw32-gcc] [--work DIR]

The file list is the FMU's own: sources/buildDescription.xml (FMI 3) or <SourceFiles> in
modelDescription.xml (FMI 2); the include path is sources/. The command it runs (printed with
--verbose) is the one plant_fmu/README.md documents for a platform we do not ship.
"""
from __future__ import annotations

import argparse
import shlex
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

# platform -> (default compiler, extra flags); every target: C11, -O2, no FMA contraction
# (the same arithmetic on every platform), hidden symbols but the FMI functions; Linux: the
# glibc 2.17 symbol versions (sources/glibc_compat.h)
LINUX = ["-fPIC", "-fvisibility=hidden", "-include", "glibc_compat.h"]
TARGETS: dict[str, tuple[str, list[str]]] = {
    "linux64": ("gcc", LINUX),
    "x86_64-linux": ("gcc", LINUX),
    "aarch64-linux": ("aarch64-linux-gnu-gcc", LINUX),
    "win64": ("x86_64-w64-mingw32-gcc", ["-D__USE_MINGW_ANSI_STDIO=1", "-static-libgcc"]),
    "x86_64-windows": ("x86_64-w64-mingw32-gcc", ["-D__USE_MINGW_ANSI_STDIO=1", "-static-libgcc"]),
}


def source_files(unzipped: Path) -> tuple[list[str], list[str]]:
    """(source files relative to sources/, preprocessor definitions NAME[=VALUE])."""
    md = ET.parse(unzipped / "modelDescription.xml").getroot()
    if md.get("fmiVersion", "").startswith("3"):
        bd = ET.parse(unzipped / "sources" / "buildDescription.xml").getroot()
        fs = bd.find("BuildConfiguration/SourceFileSet")
        files = [f.get("name") for f in fs.findall("SourceFile")]
        defs = [d.get("name") + (f"={d.get('value')}" if d.get("value") is not None else "")
                for d in fs.findall("PreprocessorDefinition")]
        return files, defs
    files = [f.get("name") for f in md.findall("CoSimulation/SourceFiles/File")]
    return files, []


def compile_command(unzipped: Path, platform: str, out: Path, cc: str | None = None) -> list[str]:
    """The compiler call that builds the binary of `platform` from unzipped/sources/."""
    if platform not in TARGETS:
        raise SystemExit(f"build_from_sources: unknown platform {platform!r} "
                         f"(known: {', '.join(TARGETS)})")
    default_cc, flags = TARGETS[platform]
    files, defs = source_files(unzipped)
    if not files:
        raise SystemExit(f"build_from_sources: {unzipped} lists no source files")
    src = unzipped / "sources"
    return [cc or default_cc, "-std=c11", "-O2", "-ffp-contract=off", "-shared", *flags,
            f"-I{src}", *(f"-D{d}" for d in defs), *(str(src / f) for f in files),
            "-o", str(out), "-lm"]


def build(fmu: Path, platform: str, out: Path, cc: str | None = None, work: Path | None = None,
          verbose: bool = False) -> None:
    """Unzip the FMU (into work, or a temporary folder) and compile its binary to out."""
    with tempfile.TemporaryDirectory() as tmp:
        d = work or Path(tmp)
        if work and work.exists():
            shutil.rmtree(work)
        d.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        out.parent.mkdir(parents=True, exist_ok=True)
        cmd = compile_command(d, platform, out, cc)
        if verbose:
            print(shlex.join(cmd))
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"build_from_sources: {platform} build of {fmu} failed:\n"
                             f"{shlex.join(cmd)}\n{r.stderr}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", required=True, type=Path)
    ap.add_argument("--platform", required=True, choices=sorted(TARGETS))
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--cc", help="compiler (default: the platform's Debian cross compiler)")
    ap.add_argument("--work", type=Path, help="unpack here (kept) instead of a temporary folder")
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args(argv)
    if not a.fmu.is_file():
        print(f"build_from_sources: {a.fmu} does not exist", file=sys.stderr)
        return 2
    build(a.fmu, a.platform, a.out, a.cc, a.work, a.verbose)
    return 0


if __name__ == "__main__":
    sys.exit(main())
