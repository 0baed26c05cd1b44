"""The sleeve opening: fixed to the gripper through the physics, and where it sits on the arm."""

import numpy as np
import pybullet as pb
import pytest

from dressing.force import estimate_wrench
from dressing.sim.baxter import Baxter
from dressing.sim.garment import Sleeve, SleeveConfig, sleeve_placement
from dressing.sim.scene import Scene


def test_the_sleeve_weight_reaches_the_joint_torques_and_the_ring_follows_the_gripper():
    with Scene() as scene:
        robot = Baxter(scene)
        sleeve = Sleeve(robot, SleeveConfig(mass=0.2))
        scene.step(100)
        force = estimate_wrench(robot.joint_torques("right"), robot.gravity_torques("right"),
                                robot.jacobian("right", sleeve.offset))
        np.testing.assert_allclose(force, [0.0, 0.0, -0.2 * 9.81], atol=0.1)
        robot.command_velocities("right", np.array([0.2, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0]))
        scene.step(200)
        centre, axis = sleeve.center_and_axis()
        body = np.array(pb.getBasePositionAndOrientation(sleeve.body, physicsClientId=scene.client)[0])
        assert np.linalg.norm(centre - body) < 2e-3
        assert np.linalg.norm(axis) == pytest.approx(1.0)


ARM = np.array([0.0, 0.0, 0.0, 0.0, -0.25, 0.0, 0.0, -0.55, 0.0])  # hand, elbow, shoulder along -y


@pytest.mark.parametrize(
    "centre, expected",
    [
        ([0.0, 0.10, 0.0], (False, False, False)),
        ([0.02, -0.10, 0.0], (True, False, False)),
        ([0.0, -0.35, 0.03], (True, True, False)),
        ([0.0, -0.50, 0.0], (True, True, True)),
        ([0.15, -0.35, 0.0], (False, False, False)),
    ],
)
def test_sleeve_placement_on_the_arm(centre, expected):
    placement = sleeve_placement(np.array(centre), ARM, inner_radius=0.1)
    assert (placement.past_hand, placement.past_elbow, placement.at_shoulder) == expected


def test_sleeve_placement_reports_arc_length_and_distance():
    placement = sleeve_placement(np.array([0.03, -0.35, 0.0]), ARM, inner_radius=0.1)
    assert placement.arc_length == pytest.approx(0.35)
    assert placement.distance == pytest.approx(0.03)
    assert placement.threaded
