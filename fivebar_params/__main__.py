"""python -m fivebar_params c-header OUT.h [--params FILE]: write the C header."""
import argparse
import sys
from pathlib import Path

from . import DEFAULT_FILE, ParamsError, c_header, load


def main() -> int:
    ap = argparse.ArgumentParser(prog="python -m fivebar_params")
    sub = ap.add_subparsers(dest="cmd", required=True)
    h = sub.add_parser("c-header", help="write the parameter set as a C header")
    h.add_argument("out", type=Path)
    h.add_argument("--params", type=Path, default=DEFAULT_FILE)
    args = ap.parse_args()
    try:
        p = load(args.params)
    except ParamsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    text = c_header(p, args.params.name)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if not args.out.exists() or args.out.read_text() != text:  # keep mtime: no needless rebuilds
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
