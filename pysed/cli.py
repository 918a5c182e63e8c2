"""The ``pysed`` command line."""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    p = argparse.ArgumentParser(prog="pysed", description="grain-resolved sediment transport")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="settle a small bed, shear it, print what was measured", add_help=False)
    sub.add_parser("version", help="print the version")
    args, rest = p.parse_known_args(argv)
    if args.command == "demo":
        from . import demo
        return demo.main(rest)
    if args.command == "version":
        from . import __version__
        print(__version__)
        return 0
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
