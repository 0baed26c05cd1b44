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
    rec = commands.add_parser("record", help="record a simulated user's random arm postures (Section IV-A)",
                              description="Record a simulated user moving the arm at random, as the skeleton "
                                          "camera sees it, to a dressing-postures .npz file. With --all, record "
                                          "every dataset the experiments use (data/README.md).")
    rec.add_argument("--user", help="user1, user2, user3 or user4")
    rec.add_argument("--scenario", "--condition", dest="condition",
                     help="the limitation: healthy, elbow, shoulder or elbow+shoulder")
    rec.add_argument("--samples", type=int, help="number of postures")
    rec.add_argument("--seed", type=int, help="random seed (same seed, same recording)")
    rec.add_argument("-o", "--out", type=Path,
                     help="output .npz file; with --all, the output folder (default: data/)")
    rec.add_argument("--all", action="store_true", help="record every dataset of data/ with its fixed seed")
    args = parser.parse_args(argv)

    if args.command == "reproduce":
        from dressing.experiments.reproduce import reproduce

        written, missing = reproduce(args.out, jobs=args.jobs, quick=args.quick)
        for path in written:
            print(f"wrote {path}")
        for item in missing:
            print(f"not yet implemented: {item}")
    elif args.command == "record":
        from dressing.postures import DATA_DIR, record_datasets, record_postures, save_postures

        if args.all:
            for path in record_datasets(args.out or DATA_DIR, progress=True):
                print(f"wrote {path}")
            return 0
        needed = {"--user": args.user, "--scenario": args.condition, "--samples": args.samples,
                  "--seed": args.seed, "-o": args.out}
        missing_options = [name for name, value in needed.items() if value is None]
        if missing_options:
            rec.error(f"missing {', '.join(missing_options)} (or use --all)")
        try:
            recording = record_postures(args.user, args.condition, args.samples, args.seed)
            path = save_postures(args.out, recording)
        except ValueError as err:
            rec.error(str(err))
        print(f"wrote {path}: {len(recording)} postures of {recording.metadata['scenario']}, seed {args.seed}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
