"""Zip an FMU: modelDescription.xml, one binary, sources, documentation.

Reusable by every FMU built on plant_fmu/fmi/ (see plant_fmu/fmi/FmuHelpers.cmake)::

    python plant_fmu/tools/pack_fmu.py --out build/fmu/X.fmu --model-description md.xml \
        --binary libX.so --platform linux64 --identifier X [--source FILE ...] [--doc FILE ...] \
        [--license NAME=FILE ...]

FMI 2.0 platform folder: linux64; FMI 3.0: x86_64-linux. Sources land flat in sources/
(with the FMI headers), documentation files in documentation/ with index.html and
licenses/ (the FMI headers' licence and each --license; see fmu_docs.py).
"""
from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path

try:
    from .fmu_docs import DocsError, documentation  # imported as plant_fmu.tools.pack_fmu
except ImportError:
    from fmu_docs import DocsError, documentation  # run as a script


def pack(out: Path, model_description: Path, binary: Path, platform: str, identifier: str,
         sources: list[Path], docs: list[Path], licenses: dict[str, Path] | None = None) -> None:
    """Write the .fmu archive (deterministic member order)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".tmp")
    doc_files = documentation(model_description.read_text(encoding="utf-8"), docs, licenses or {})
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(model_description, "modelDescription.xml")
        z.write(binary, f"binaries/{platform}/{identifier}.so")
        seen: set[str] = set()
        for s in sources:
            if s.name in seen:
                raise SystemExit(f"pack_fmu: two sources named {s.name}")
            seen.add(s.name)
            z.write(s, f"sources/{s.name}")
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
    for f in [a.model_description, a.binary, *a.source, *a.doc, *licenses.values()]:
        if not f.is_file():
            print(f"pack_fmu: {f} does not exist", file=sys.stderr)
            return 2
    try:
        pack(a.out, a.model_description, a.binary, a.platform, a.identifier, a.source, a.doc,
             licenses)
    except DocsError as e:
        print(f"pack_fmu: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
