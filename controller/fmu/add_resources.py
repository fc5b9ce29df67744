"""Copy an FMU archive adding files under resources/ (the FMI layer's packer has no resources).
Usage: python controller/fmu/add_resources.py IN.fmu OUT.fmu FILE [FILE ...]"""
from __future__ import annotations

import sys
import zipfile
from pathlib import Path


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    src, dst, files = Path(argv[0]), Path(argv[1]), [Path(f) for f in argv[2:]]
    tmp = dst.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            zout.writestr(item, zin.read(item.filename))
        for f in files:
            zout.write(f, f"resources/{f.name}")
    tmp.replace(dst)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
