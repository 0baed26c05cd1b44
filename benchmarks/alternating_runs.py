"""Whole trials of each method, this tree against a baseline checkout, run in alternation on one machine.

Each round runs one child process per tree, one after the other, so the two
see the same load; each child imports ``dressing`` from its own tree (via
``PYTHONPATH``), warms up on one trial, then times two whole V-C trials of
each method, setup included, and keeps the faster. The speed-up of a method
is the baseline's median over rounds divided by this tree's: a ratio measured
in the same run, so the machine's drift cancels.

Usage::

    git worktree add /tmp/baseline c8df1db
    python benchmarks/alternating_runs.py --baseline /tmp/baseline --rounds 4

Last stdout line: one JSON object with ``rounds``, ``baseline_s`` and
``this_tree_s`` (median wall time of a trial per method, s) and ``speedup``
(per method).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

METHODS = ("proposed", "no_high_priority", "no_online_update", "tracking")
"""The methods both trees know, timed on the V-C trial (``user1-shoulder``, ``move_to_fixed``, seed 0)."""

THIS_TREE = Path(__file__).resolve().parents[1]


def time_trials() -> dict[str, float]:
    """The faster of two whole trials of each method, s, after a warm-up trial (run in a child)."""
    from dressing.experiments.trial import run_trial

    run_trial("user1-shoulder", "no_high_priority", None, 0)
    best = {}
    for method in METHODS:
        walls = []
        for _ in range(2):
            start = time.perf_counter()
            run_trial("user1-shoulder", method, "move_to_fixed", 0)
            walls.append(time.perf_counter() - start)
        best[method] = min(walls)
    return best


def run_child(tree: Path) -> dict[str, float]:
    """:func:`time_trials` in a fresh process importing ``dressing`` from ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, __file__, "--child"], env=env, cwd=tree, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        sys.exit(f"alternating_runs: the child for {tree} failed:\n{done.stderr.strip()}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="a checkout of the baseline commit (e.g. a git worktree)")
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(time_trials()))
        return
    if args.baseline is None or not (args.baseline / "dressing").is_dir():
        parser.error(f"--baseline must be a checkout holding dressing/, got {args.baseline}")
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1, got {args.rounds}")
    trees = {"baseline": args.baseline.resolve(), "this_tree": THIS_TREE}
    runs: dict[str, list[dict[str, float]]] = {name: [] for name in trees}
    for k in range(args.rounds):
        for name, tree in trees.items():
            runs[name].append(run_child(tree))
            print(f"round {k + 1} {name}: " + ", ".join(f"{m} {s:.3f} s" for m, s in runs[name][-1].items()))
    median = {name: {m: statistics.median(r[m] for r in rs) for m in METHODS} for name, rs in runs.items()}
    speedup = {m: median["baseline"][m] / median["this_tree"][m] for m in METHODS}
    for m in METHODS:
        per_round = [b[m] / t[m] for b, t in zip(runs["baseline"], runs["this_tree"])]
        print(
            f"{m:18s} baseline {median['baseline'][m]:.3f} s  this tree {median['this_tree'][m]:.3f} s  "
            f"speed-up {speedup[m]:.2f}x  (per round {', '.join(f'{x:.2f}' for x in per_round)})"
        )
    print(
        json.dumps(
            {
                "rounds": args.rounds,
                "baseline_s": {m: round(v, 4) for m, v in median["baseline"].items()},
                "this_tree_s": {m: round(v, 4) for m, v in median["this_tree"].items()},
                "speedup": {m: round(v, 3) for m, v in speedup.items()},
            }
        )
    )


if __name__ == "__main__":
    main()
