"""Run the dissertation's case studies: ``reproduce.py NAME [NAME ...] | all | list``.

A study is a module ``<package>.studies.<NAME>`` with ``main(out_dir)``; its
results go to ``<out>/<NAME>/``.
"""
from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path

from discovery import discover

NOT_STUDIES = {"output"}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("names", nargs="*", default=["all"], help="study names, 'all' or 'list'")
    parser.add_argument("--out", default="out", help="output folder (default: out)")
    args = parser.parse_args(argv)
    studies = discover("studies", NOT_STUDIES)
    if args.names == ["list"]:
        print("\n".join(sorted(studies)))
        return 0
    names = sorted(studies) if args.names == ["all"] else args.names
    unknown = [n for n in names if n not in studies]
    if unknown:
        print(f"unknown study {unknown}; available: {sorted(studies)}", file=sys.stderr)
        return 2
    for name in names:
        t0 = time.perf_counter()
        out_dir = Path(args.out) / name
        importlib.import_module(studies[name]).main(out_dir)
        print(f"{name}: wrote {out_dir} in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
