"""Benchmark of the trajectory update (Section IV-C, eqs 7, 8): time of one target query.

Usage::

    python benchmarks/trajectory_update.py

A :class:`dressing.trajectory.TrajectoryUpdater` is built on a 10,000-point
grid of synthetic arm postures (fixed shoulder, random upper-arm and forearm
directions, 0.30 m and 0.27 m) with random densities in [0, 1]; the query cost
depends on the number of grid points, not on what they hold. The gripper is
placed 0 to 0.2 m from a random point of a random grid arm, as after a push,
and :meth:`~dressing.trajectory.TrajectoryUpdater.select` is timed over 5,000
queries, alternating the forearm and upper-arm phases. Figures are printed;
the last stdout line is one JSON object with keys ``query_median_us`` and
``query_p99_us`` (and the share of each result status).
"""

from __future__ import annotations

import json
import time
from collections import Counter

import numpy as np

from dressing.trajectory import TrajectoryUpdater

GRID_POINTS = 10_000
QUERIES = 5_000


def synthetic_grid(rng: np.random.Generator, m: int) -> np.ndarray:
    """(m, 9) arm postures [hand, elbow, shoulder], m, around a fixed shoulder."""
    shoulder = np.broadcast_to(np.array([0.75, -0.45, 0.25]), (m, 3))
    upper = rng.standard_normal((m, 3))
    elbow = shoulder + 0.30 * upper / np.linalg.norm(upper, axis=1, keepdims=True)
    fore = rng.standard_normal((m, 3))
    hand = elbow + 0.27 * fore / np.linalg.norm(fore, axis=1, keepdims=True)
    return np.hstack([hand, elbow, shoulder])


def main() -> None:
    rng = np.random.default_rng(7)
    postures = synthetic_grid(rng, GRID_POINTS)
    start = time.perf_counter()
    updater = TrajectoryUpdater(rng.uniform(0.0, 1.0, GRID_POINTS), postures)
    build_ms = 1000 * (time.perf_counter() - start)

    arms = postures[rng.integers(0, GRID_POINTS, QUERIES)]
    along = rng.uniform(0.0, 1.0, (QUERIES, 1))
    on_forearm = arms[:, 0:3] + 2 * along * (arms[:, 3:6] - arms[:, 0:3])
    on_upper_arm = arms[:, 3:6] + (2 * along - 1) * (arms[:, 6:9] - arms[:, 3:6])
    on_arm = np.where(along < 0.5, on_forearm, on_upper_arm)
    offsets = rng.standard_normal((QUERIES, 3))
    offsets *= rng.uniform(0.0, 0.2, (QUERIES, 1)) / np.linalg.norm(offsets, axis=1, keepdims=True)
    grippers = on_arm + offsets

    times = np.empty(QUERIES)
    statuses: Counter[str] = Counter()
    for i, gripper in enumerate(grippers):
        phase = "forearm" if i % 2 == 0 else "upper_arm"
        start = time.perf_counter()
        choice = updater.select(gripper, phase)
        times[i] = time.perf_counter() - start
        statuses[choice.status] += 1

    median_us = float(np.median(times) * 1e6)
    p99_us = float(np.percentile(times, 99) * 1e6)
    print(f"grid: {GRID_POINTS} postures; construction {build_ms:.1f} ms")
    print(f"select over {QUERIES} queries: median {median_us:.0f} us, p99 {p99_us:.0f} us")
    print("statuses: " + ", ".join(f"{name} {count}" for name, count in sorted(statuses.items())))
    result = {"query_median_us": round(median_us, 1), "query_p99_us": round(p99_us, 1)}
    result.update({f"share_{name}": round(count / QUERIES, 4) for name, count in sorted(statuses.items())})
    print(json.dumps(result))


if __name__ == "__main__":
    main()
