"""Validation of the eq 2 force estimate on the simulated Baxter (Section III-B).

Measurements shared by ``benchmarks/force_accuracy.py``, the tests and
notebook 02. Known forces are applied at the right gripper through the physics
(:class:`dressing.sim.push.GripperPush`); the estimator runs in the control
tick of the trials (:class:`dressing.tick.ArmControl`) at the control rate
(:class:`dressing.control_loop.ControlLoop`), with the controller's own model
of the arm (:class:`dressing.model.ArmModel`) for g(q), the inverse dynamics
and the Jacobian, as on the real robot.
"""

from __future__ import annotations

import time

import numpy as np

from dressing.control import ControllerConfig
from dressing.control_loop import ControlLoop, Observer
from dressing.force import ForceEstimator, ForceEstimatorConfig
from dressing.interface import SEA_TORQUE_NOISE_STD
from dressing.model import ArmModel
from dressing.sim.baxter import Baxter, BaxterConfig
from dressing.sim.push import GripperPush, step_force
from dressing.sim.scene import Scene
from dressing.tick import ArmControl

NOISELESS = BaxterConfig(torque_noise_std=0.0)
"""The simulated Baxter without torque-sensor noise: eq 2's error is then the model's alone."""

LOOP = ControlLoop()
"""The control clock the checks run at."""


def _estimating_arm(
    robot: Baxter,
    config: ForceEstimatorConfig | None = None,
    controller: ControllerConfig | None = None,
    high_priority: bool = True,
) -> ArmControl:
    """The right arm's control tick with a fresh estimator (the trials' :class:`ArmControl`)."""
    estimator = ForceEstimator(config, LOOP.rate_hz)
    return ArmControl(robot, "right", ArmModel("right"), controller, estimator, high_priority=high_priority)


class _ReadAfterStep(Observer):
    """An observer that reads the arm's estimate after each tick's physics; the scene time and the reading."""

    def __init__(self, scene: Scene, arm: ArmControl):
        self.scene, self.arm, self.times, self.readings = scene, arm, [], []

    def after_step(self, tick: int, record) -> None:
        self.times.append(self.scene.time)
        self.readings.append(self.arm.sense().force)


def _hold_still() -> None:
    """The checks' control tick while a known force acts: no command (the arm holds its last one)."""


def random_configurations(robot: Baxter, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` random right-arm configurations within 10 % of the limits, σ_min(Jv) ≥ 0.1 m."""
    lower, upper = robot.joint_limits("right")
    margin = 0.1 * (upper - lower)
    model, found = ArmModel("right"), []
    while len(found) < n:
        q = rng.uniform(lower + margin, upper - margin)
        if np.linalg.svd(model.kinematics(q).jacobian[:3], compute_uv=False)[-1] >= 0.1:
            found.append(q)
    return np.array(found)


def static_errors(configs: np.ndarray, rng: np.random.Generator, settle: float = 2.0) -> np.ndarray:
    """Error (N) of the raw estimate of a random 0-30 N force at each configuration (7,), no torque noise.

    The arm holds still (a zero command) while the force is applied from the
    start; the compliant joints give way until they balance it (up to a few
    decimetres in the arm's softest directions). The estimate is read every
    tick and its error taken after ``settle`` s, the arm at rest.
    """
    errors = []
    with Scene() as scene:
        robot = Baxter(scene, NOISELESS)
        current = {"force": np.zeros(3)}
        GripperPush(robot, lambda t: current["force"])
        for q in configs:
            robot.reset_arm("right", q)
            direction = rng.normal(size=3)
            current["force"] = rng.uniform(0.0, 30.0) * direction / np.linalg.norm(direction)
            log = _ReadAfterStep(scene, _estimating_arm(robot))
            LOOP.run(scene, _hold_still, LOOP.ticks(settle), [log])
            errors.append(np.linalg.norm(log.readings[-1].raw - current["force"]))
    return np.array(errors)


def noisy_filter_figures(configs: np.ndarray, seed: int) -> tuple[float, float]:
    """Smoothed-estimate RMSE (N) of a constant 10 N force and 90 % rise time (ms) after its step.

    With the default simulated torque noise; medians over ``configs`` (n, 7).
    """
    rmses, rises = [], []
    with Scene() as scene:
        robot = Baxter(scene, BaxterConfig(torque_noise_std=SEA_TORQUE_NOISE_STD), seed=seed)
        current = {"push": step_force(0.0, [1, 0, 0], 0.0)}
        GripperPush(robot, lambda t: current["push"](t))
        for k, q in enumerate(configs):
            robot.reset_arm("right", q)
            direction = np.random.default_rng(seed + k).normal(size=3)
            t0 = scene.time + 0.5
            current["push"] = step_force(10.0, direction, t0)
            truth = 10.0 * direction / np.linalg.norm(direction)
            log = _ReadAfterStep(scene, _estimating_arm(robot))
            LOOP.run(scene, _hold_still, LOOP.ticks(2.5), [log])
            times, smoothed = np.array(log.times), np.array([reading.smoothed for reading in log.readings])
            after = times >= t0
            along = smoothed[after] @ truth / 10.0
            rises.append(1e3 * (times[after][np.argmax(along >= 9.0)] - t0))
            steady = times >= t0 + 0.5
            rmses.append(np.sqrt(np.mean(np.sum((smoothed[steady] - truth) ** 2, axis=1))))
    return float(np.median(rmses)), float(np.median(rises))


def tick_us(robot: Baxter, repeats: int = 20000) -> float:
    """Median time of one :meth:`ForceEstimator.update` on the robot's current state, µs."""
    estimator, model = ForceEstimator(rate_hz=LOOP.rate_hz), ArmModel("right")
    state = robot.joint_state("right")
    tau, g, J = state.torque, model.gravity(state.position), model.kinematics(state.position).jacobian
    times = np.empty(repeats)
    for i in range(repeats):
        start = time.perf_counter()
        estimator.update(tau, g, J)
        times[i] = time.perf_counter() - start
    return float(np.median(times) * 1e6)


def moving_false_positives(model: str, speed: float = 0.08, length: float = 0.5) -> tuple[float, float]:
    """The gripper moves ``length`` m sideways at ``speed`` m/s with no contact.

    Returns the fraction of control ticks whose deadbanded estimate is
    non-zero, and the peak of the smoothed estimate (what the deadband and
    eq 3 see), N; ``model`` is the estimator's τ_model (``"gravity"`` or
    ``"inverse_dynamics"``).
    """
    with Scene() as scene:
        robot = Baxter(scene, NOISELESS)
        arm = _estimating_arm(
            robot, ForceEstimatorConfig(torque_model=model), ControllerConfig(waypoint_speed=speed), high_priority=False
        )
        scene.step(10 * LOOP.substeps(scene.time_step))
        start, orientation = arm.pose()
        target = start + np.array([0.0, length, 0.0])
        ticks, readings = LOOP.ticks(length / speed + 2.0), []
        LOOP.run(scene, lambda: readings.append(arm.tick(target, orientation)[0].force), ticks)
        reached = np.linalg.norm(arm.pose()[0] - target)
        if reached > 0.02:
            raise RuntimeError(f"the moving check did not reach its target ({reached:.3f} m off)")
        nonzero = sum(bool(reading.deadbanded.any()) for reading in readings)
        return nonzero / ticks, max(float(np.linalg.norm(reading.smoothed)) for reading in readings)
