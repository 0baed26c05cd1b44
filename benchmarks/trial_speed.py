"""Speed and force figures of one V-C trial per method (Section V-C, issue: the dressing assistant).

Each method dresses the shoulder-limited user (user1-shoulder) with the V-C
sudden move, seed 0, one trial after the other in this process (one core),
three times after one warm-up trial (the first trial of a process also pays
for lazy imports); the fastest of the three counts, as in ``timeit`` (the
others measure what else the machine was doing). A trial's wall time counts
everything: building the world, loading the user model, the camera, the
dressing. The real-time factor is the physics time the trial simulated
(settling included) over wall seconds.
Last stdout line: one JSON object with ``realtime_factor`` (the slowest
method's), ``force_tracking_rmse_n`` (estimate vs true contact force over the
three trials' dressing windows), ``peak_force_n`` (method → peak estimated
force, without deadband, N) and per-method details.

    python benchmarks/trial_speed.py
"""

import json
import time

import numpy as np

from dressing.assistant import METHODS
from dressing.experiments.trial import run_trial


def main(scenario: str = "user1-shoulder", perturbation: str = "move_to_fixed", seed: int = 0,
         repeats: int = 3) -> None:
    run_trial(scenario, "no_high_priority", None, seed)
    rows, errors = {}, []
    for method in METHODS:
        walls = []
        for _ in range(repeats):
            start = time.perf_counter()
            result = run_trial(scenario, method, perturbation, seed)
            walls.append(time.perf_counter() - start)
        wall = min(walls)
        simulated = result.simulated_time
        window = result.dressing_window()
        errors.append(result.force_smoothed[window] - result.contact_force[window])
        rows[method] = {"success": bool(result.success), "simulated_s": simulated, "wall_s": wall,
                        "realtime_factor": simulated / wall, **result.metrics(),
                        "force_tracking_rmse_n": result.force_tracking_rmse()}
        print(f"{method:>17}: {'dressed' if result.success else 'NOT dressed'}, {simulated:.1f} s simulated in "
              f"{wall:.2f} s ({simulated / wall:.1f}x real time), peak {rows[method]['peak_force_n']:.1f} N, "
              f"RMSE {rows[method]['force_tracking_rmse_n']:.2f} N")
    error = np.concatenate(errors)
    figures = {
        "realtime_factor": min(row["realtime_factor"] for row in rows.values()),
        "force_tracking_rmse_n": float(np.sqrt(np.mean(np.sum(error**2, axis=1)))),
        "peak_force_n": {method: row["peak_force_n"] for method, row in rows.items()},
        "methods": rows,
    }
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
