"""Cost of one full control tick: eq 2 force estimate + Kalman filter + deadband + eq 1 solve.

The robot's state (τ, τ_model, J, pose) is read once from the simulated Baxter
at a few configurations and passed as numpy arrays, so only the controller
side is timed. A push of 10 N keeps the force task at rank 1. Last stdout line:
one JSON object.

    python benchmarks/control_tick.py
"""

import json
import time

import numpy as np

from dressing.control import HierarchicalController
from dressing.experiments.force_validation import random_configurations
from dressing.force import ForceEstimator
from dressing.sim.baxter import Baxter
from dressing.sim.scene import Scene


def main(repeats: int = 20000) -> None:
    with Scene() as scene:
        robot = Baxter(scene)
        states = []
        for q in random_configurations(robot, 8, np.random.default_rng(0)):
            robot.reset_arm("right", q)
            J = robot.jacobian("right")
            push = np.array([6.0, -8.0, 3.0])
            g = robot.gravity_torques("right")
            position, orientation = robot.gripper_pose("right")
            states.append((g - J[:3].T @ push, g, J, position, orientation, position + [0.0, 0.2, 0.0]))
    estimator, controller = ForceEstimator(), HierarchicalController()
    times = np.empty(repeats)
    for i in range(repeats):
        tau, g, J, position, orientation, target = states[i % len(states)]
        start = time.perf_counter()
        reading = estimator.update(tau, g, J)
        controller.step(reading.deadbanded, J, position, orientation, target, orientation)
        times[i] = time.perf_counter() - start
    figures = {
        "tick_median_us": float(np.median(times) * 1e6),
        "tick_p99_us": float(np.percentile(times, 99) * 1e6),
        "jc_rank_last_tick": controller.last_info.jc_rank,
    }
    for key, value in figures.items():
        print(f"{key:>18}: {value:.4g}")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
