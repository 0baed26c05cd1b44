"""The ``dressing`` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``dressing`` console script."""
    parser = argparse.ArgumentParser(prog="dressing", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    rep = commands.add_parser("reproduce", help="regenerate the paper's figures and statistics")
    rep.add_argument("--out", type=Path, default=Path("figures"), help="output folder (default: figures/)")
    rep.add_argument("--jobs", type=int, default=-1, help="parallel trials (default: all cores)")
    rep.add_argument("--quick", action="store_true", help="a small smoke version")
    args = parser.parse_args(argv)

    if args.command == "reproduce":
        from dressing.experiments.reproduce import reproduce

        written, missing = reproduce(args.out, jobs=args.jobs, quick=args.quick)
        for path in written:
            print(f"wrote {path}")
        for item in missing:
            print(f"not yet implemented: {item}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
