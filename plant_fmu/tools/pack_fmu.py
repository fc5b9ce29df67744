"""Zip an FMU: modelDescription.xml, one binary, sources, documentation.

Reusable by every FMU built on plant_fmu/fmi/ (see plant_fmu/fmi/FmuHelpers.cmake)::

    python plant_fmu/tools/pack_fmu.py --out build/fmu/X.fmu --model-description md.xml \
        --binary libX.so --platform linux64 --identifier X [--source FILE ...] [--doc FILE ...] \
        [--source-as FILE PATH ...] [--extra-binary PLATFORM FILE ...] [--license NAME=FILE ...]

FMI 2.0 platform folder: linux64; FMI 3.0: x86_64-linux. Sources land flat in sources/
(with the FMI headers) or, with --source-as, at PATH inside sources/ (SUNDIALS' tree);
documentation files in documentation/ with index.html and licenses/ (the FMI headers'
licence and each --license; see fmu_docs.py). --extra-binary adds another platform's
binary (binaries/PLATFORM/<identifier>.dll on Windows platforms, .so elsewhere).
"""
from __future__ import annotations

import argparse
import re
import sys
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr


def binary_name(platform: str, identifier: str) -> str:
    """The binary's file name inside binaries/PLATFORM/ (FMI 2 win64, FMI 3 *-windows: .dll)."""
    windows = platform in ("win32", "win64") or platform.endswith("-windows")
    return f"{identifier}.{'dll' if windows else 'so'}"


def build_description(identifier: str, c_files: list[str]) -> str:
    """FMI 3 sources/buildDescription.xml: one C11 source file set, include path sources/."""
    files = "".join(f"\n      <SourceFile name={quoteattr(f)}/>" for f in c_files)
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier={quoteattr(identifier)}>\n'
            f'    <SourceFileSet language="C11">{files}\n    </SourceFileSet>\n'
            f'  </BuildConfiguration>\n</fmiBuildDescription>\n')


def with_source_files(xml: str, c_files: list[str]) -> str:
    """FMI 2 modelDescription.xml with <SourceFiles> in <CoSimulation> (its only child)."""
    block = ("<SourceFiles>" + "".join(f"<File name={quoteattr(f)}/>" for f in c_files)
             + "</SourceFiles>")
    m = re.search(r"<CoSimulation\b[^>]*?(/?)>", xml)
    if not m:
        raise SystemExit("pack_fmu: no <CoSimulation> element in the FMI 2 model description")
    if m.group(1):  # <CoSimulation .../> -> <CoSimulation ...>block</CoSimulation>
        return xml[:m.start()] + m.group(0)[:-2] + ">" + block + "</CoSimulation>" + xml[m.end():]
    return xml[:m.end()] + block + xml[m.end():]

try:
    from .fmu_docs import DocsError, documentation  # imported as plant_fmu.tools.pack_fmu
except ImportError:
    from fmu_docs import DocsError, documentation  # run as a script


def pack(out: Path, model_description: Path, binary: Path, platform: str, identifier: str,
         sources: list[Path], docs: list[Path], licenses: dict[str, Path] | None = None,
         sources_as: list[tuple[Path, str]] = (), extra_binaries: list[tuple[str, Path]] = ()) -> None:
    """Write the .fmu archive (deterministic member order)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".tmp")
    names = [s.name for s in sources] + [n for _, n in sources_as]
    c_files = sorted(n for n in names if n.endswith(".c"))
    xml = model_description.read_text(encoding="utf-8")
    fmi3 = re.search(r'fmiVersion="3', xml) is not None
    doc_files = documentation(xml, docs, licenses or {})
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        if fmi3 or not c_files:
            z.writestr("modelDescription.xml", xml)
        else:
            z.writestr("modelDescription.xml", with_source_files(xml, c_files))
        if fmi3 and c_files:
            z.writestr("sources/buildDescription.xml", build_description(identifier, c_files))
        z.write(binary, f"binaries/{platform}/{binary_name(platform, identifier)}")
        for plat, b in extra_binaries:
            z.write(b, f"binaries/{plat}/{binary_name(plat, identifier)}")
        seen: set[str] = set()
        for s, name in [(s, s.name) for s in sources] + [(Path(f), n) for f, n in sources_as]:
            if name in seen:
                raise SystemExit(f"pack_fmu: two sources named {name}")
            seen.add(name)
            z.write(s, f"sources/{name}")
        for name, data in doc_files.items():
            z.writestr(name, data)
    tmp.replace(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--model-description", required=True, type=Path)
    ap.add_argument("--binary", required=True, type=Path)
    ap.add_argument("--platform", required=True)
    ap.add_argument("--identifier", required=True)
    ap.add_argument("--source", action="append", default=[], type=Path)
    ap.add_argument("--doc", action="append", default=[], type=Path)
    ap.add_argument("--source-as", nargs=2, action="append", default=[], metavar=("FILE", "PATH"))
    ap.add_argument("--extra-binary", nargs=2, action="append", default=[],
                    metavar=("PLATFORM", "FILE"))
    ap.add_argument("--license", action="append", default=[], metavar="NAME=FILE",
                    help="third-party licence inside the binary -> documentation/licenses/NAME")
    a = ap.parse_args(argv)
    licenses: dict[str, Path] = {}
    for spec in a.license:
        name, sep, file = spec.partition("=")
        if not sep or not name or "/" in name:
            print(f"pack_fmu: --license {spec!r}: expected NAME=FILE", file=sys.stderr)
            return 2
        licenses[name] = Path(file)
    extra = [(p, Path(f)) for p, f in a.extra_binary]
    for f in [a.model_description, a.binary, *a.source, *a.doc, *(Path(f) for f, _ in a.source_as),
              *(f for _, f in extra), *licenses.values()]:
        if not f.is_file():
            print(f"pack_fmu: {f} does not exist", file=sys.stderr)
            return 2
    try:
        pack(a.out, a.model_description, a.binary, a.platform, a.identifier, a.source, a.doc,
             licenses, [(Path(f), n) for f, n in a.source_as], extra)
    except DocsError as e:
        print(f"pack_fmu: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
