"""Personalized robot-assisted dressing in simulation.

Reproduces Zhang, Cully and Demiris, "Personalized robot-assisted dressing
using user modeling in latent spaces", IROS 2017, on a simulated Baxter in
pybullet. The controller side (``force``, ``control``, ``user_model``,
``trajectory``, ``assistant``) never imports pybullet; it sees the robot
through :class:`dressing.interface.RobotArm`.
"""

__version__ = "0.1.0"
