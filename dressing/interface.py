"""The robot as the controller side sees it.

The controller modules (``force``, ``control``, ``trajectory``, ``assistant``)
talk to a robot only through :class:`RobotArm`. The pybullet
:class:`dressing.sim.baxter.Baxter` implements it; a real-robot backend would
implement the same few calls.

Frames and units: every vector is in the robot's base frame, SI units
(m, rad, s, N, N·m). ``arm`` is ``"right"`` or ``"left"``.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

ARMS = ("right", "left")
ARM_JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")


@runtime_checkable
class RobotArm(Protocol):
    """What the controller needs from a 7-DOF arm."""

    def joint_positions(self, arm: str) -> np.ndarray:
        """q, shape (7,), rad, in the order of :data:`ARM_JOINTS`."""

    def joint_velocities(self, arm: str) -> np.ndarray:
        """q̇, shape (7,), rad/s."""

    def joint_torques(self, arm: str) -> np.ndarray:
        """Measured joint torques τ, shape (7,), N·m (with sensor noise if enabled)."""

    def gravity_torques(self, arm: str) -> np.ndarray:
        """Model gravity torques g(q) at the current q, shape (7,), N·m."""

    def inverse_dynamics(self, arm: str, qdot: np.ndarray, qddot: np.ndarray) -> np.ndarray:
        """Model torques M(q)q̈ + C(q, q̇)q̇ + g(q) at the current q, shape (7,), N·m."""

    def jacobian(self, arm: str, offset: np.ndarray | None = None) -> np.ndarray:
        """Geometric Jacobian of the task point, shape (6, 7).

        Rows 0-2 are translational (m/rad), rows 3-5 rotational (rad/rad).
        ``offset`` (3,) is the task point in the gripper frame, m.
        """

    def task_pose(self, arm: str, offset: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) m and orientation quaternion (4,) xyzw of the task point."""

    def velocity_limits(self, arm: str) -> np.ndarray:
        """Joint velocity limits, shape (7,), rad/s."""

    def command_velocities(self, arm: str, qdot: np.ndarray) -> np.ndarray:
        """Send joint velocities (7,) rad/s; returns what was actually commanded."""

    def commanded_motion(self, arm: str) -> tuple[np.ndarray, np.ndarray]:
        """The joint controller's velocity set-point (7,) rad/s and its rate of change (7,) rad/s²."""
