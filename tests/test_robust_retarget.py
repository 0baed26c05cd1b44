"""The minimum-risk re-target (dressing.robust_retarget) against eq 7 on its knife-edge."""

import json
from pathlib import Path

import numpy as np
import pytest

from dressing.experiments.modeling import scenario_model
from dressing.methods import ALL_METHODS, METHODS_BY_NAME, ROBUST, MinimumRiskPosture, get_method
from dressing.robust_retarget import MinimumRiskSelector, minimum_risk_index
from dressing.trajectory import TargetStatus, TrajectoryConfig, TrajectoryUpdater

STATES = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "retarget_states.json"

TRUE = np.array([0.30, 0.27, 0.0, 0.30, 0.0, 0.0, 0.0, 0.0, 0.0])
"""A true posture [hand, elbow, shoulder], m: upper arm along x, forearm along y, in the plane z = 0."""
P_G = np.array([0.30, 0.13, 0.0])
"""The sleeve centre, on the true forearm."""


def _rotated(posture: np.ndarray, angle: float, about: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return ((posture.reshape(3, 3) - about) @ rotation.T + about).ravel()


def edge_grid(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A grid where eq 7's argmax sits on eq 8's edge, 15 cm from the true elbow.

    400 postures scattered about the true one (joints moved by up to 3 cm),
    their density falling off with the distance; and a dense decoy: the true
    arm turned about P_g by 70° (its elbow 16 cm off) and lifted 4.9 cm out
    of the arm's plane, so that its arm passes 4.9 cm from P_g (dl = 5 cm).
    """
    scatter = TRUE + rng.uniform(-0.03, 0.03, (400, 9))
    density = np.exp(-np.sum((scatter - TRUE) ** 2, axis=1) / (2 * 0.03**2))
    decoy = _rotated(TRUE, np.radians(70.0), P_G) + np.tile([0.0, 0.0, 0.049], 3)
    postures = np.vstack([scatter, decoy])
    return np.append(density / density.max() * 0.9, 1.0), postures


def elbow_error(choice) -> float:
    """Distance from the chosen posture's elbow to the true one, m."""
    return float(np.linalg.norm(choice.posture[3:6] - TRUE[3:6]))


def test_eq7_is_on_the_edge_and_the_minimum_risk_posture_is_near_the_truth():
    density, postures = edge_grid(np.random.default_rng(0))
    eq7 = TrajectoryUpdater(density, postures).select(P_G, "forearm")
    assert eq7.distance == pytest.approx(0.049, abs=1e-6)
    assert elbow_error(eq7) > 0.15
    ours = MinimumRiskSelector(density, postures).select(P_G, "forearm")
    assert ours.status == TargetStatus.OK and ours.feasible == eq7.feasible  # the same feasible set
    assert elbow_error(ours) < 0.015
    assert ours.index != len(density) - 1


def test_a_2_cm_move_of_the_sleeve_flips_eq7_but_not_the_minimum_risk_posture():
    density, postures = edge_grid(np.random.default_rng(0))
    eq7, ours = TrajectoryUpdater(density, postures), MinimumRiskSelector(density, postures)
    moves = np.random.default_rng(1).standard_normal((100, 3))
    moves *= 0.02 / np.linalg.norm(moves, axis=1, keepdims=True)
    eq7_errors = [elbow_error(eq7.select(P_G + m, "forearm")) for m in moves]
    our_errors = [elbow_error(ours.select(P_G + m, "forearm")) for m in moves]
    assert 0.2 < np.mean(np.array(eq7_errors) > 0.10) < 0.8
    assert max(our_errors) < 0.03


def test_minimum_risk_index_is_the_least_expected_squared_error_among_positive_weights():
    rng = np.random.default_rng(3)
    joints = rng.normal(size=(50, 3))
    weights = rng.uniform(size=50) * (rng.uniform(size=50) < 0.6)
    weights /= weights.sum()
    k, mean = minimum_risk_index(joints, weights)
    risk = np.array([weights @ np.sum((joints - p) ** 2, axis=1) for p in joints])
    assert k == int(np.argmin(np.where(weights > 0, risk, np.inf)))
    np.testing.assert_allclose(mean, weights @ joints)


def test_the_choice_is_deterministic_and_a_tie_goes_to_the_first_posture_in_grid_order():
    mirrored = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    assert minimum_risk_index(mirrored[:2], np.array([0.5, 0.5]))[0] == 0
    assert minimum_risk_index(mirrored[[2, 0, 1]], np.array([0.0, 0.5, 0.5]))[0] == 1
    density, postures = edge_grid(np.random.default_rng(0))
    first = MinimumRiskSelector(density, postures).select(P_G, "upper_arm")
    again = MinimumRiskSelector(density.copy(), postures.copy()).select(P_G.copy(), "upper_arm")
    assert first.index == again.index
    np.testing.assert_array_equal(first.posture, again.posture)
    assert first.detail["spread_m"] == again.detail["spread_m"] > 0.0


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda d, p: MinimumRiskSelector(-d, p), "grid_density must be >= 0"),
        (lambda d, p: MinimumRiskSelector(d, p[:, :6]), r"grid_postures must have shape \(401, 9\)"),
        (lambda d, p: MinimumRiskSelector(np.where(d > 0.5, np.nan, d), p), "must be finite"),
        (lambda d, p: MinimumRiskSelector(d, p).select(P_G[:2], "forearm"), r"gripper_position must have shape \(3,\)"),
        (lambda d, p: MinimumRiskSelector(d, p).select(P_G, "reach_hand"), "phase must be one of"),
    ],
)
def test_bad_input_is_refused_with_the_problem_named(build, message):
    density, postures = edge_grid(np.random.default_rng(0))
    with pytest.raises(ValueError, match=message):
        build(density, postures)


def test_no_feasible_posture_or_no_position_gives_no_target_with_a_status():
    density, postures = edge_grid(np.random.default_rng(0))
    selector = MinimumRiskSelector(density, postures)
    far = selector.select(P_G + np.array([0.0, 0.0, 1.0]), "forearm")
    assert far.hold and far.status == TargetStatus.NO_FEASIBLE_POSTURE
    assert far.distance_bound == TrajectoryConfig().distance_bound_max
    assert selector.select(np.array([np.nan, 0.0, 0.0]), "forearm").status == TargetStatus.NAN_GRIPPER_POSITION
    retarget = MinimumRiskPosture(selector).retarget(P_G + np.array([0.0, 0.0, 1.0]), "forearm")
    assert retarget.posture is None and retarget.status == TargetStatus.NO_FEASIBLE_POSTURE


def test_an_empty_shell_is_widened_as_eq_8_widens_it():
    density, postures = edge_grid(np.random.default_rng(0))
    lifted = P_G + np.array([0.0, 0.0, 0.12])
    ours = MinimumRiskSelector(density, postures).select(lifted, "forearm")
    eq7 = TrajectoryUpdater(density, postures).select(lifted, "forearm")
    assert ours.status == eq7.status == TargetStatus.WIDENED
    assert ours.distance_bound == eq7.distance_bound == pytest.approx(0.075)


def test_registered_after_the_paper_methods_and_the_tracker_without_changing_them():
    assert list(METHODS_BY_NAME) == list(ALL_METHODS)
    assert ALL_METHODS == ("proposed", "no_high_priority", "no_online_update", "tracking", ROBUST)
    assert get_method(ROBUST).policy is MinimumRiskPosture and get_method(ROBUST).high_priority


def test_on_a_recorded_development_state_with_the_fitted_model():
    """user3-shoulder, development seed 30400: eq 7 picks an elbow 15 cm off at dl's edge; ours is within 4 cm."""
    trials = json.loads(STATES.read_text())["sets"]["development"]
    trial = next(t for t in trials if t["scenario"] == "user3-shoulder" and t["method"] == "proposed")
    state = trial["states"][0]
    model = scenario_model("user3-shoulder")
    true_elbow = np.asarray(state["true_posture"])[3:6]
    eq7 = get_method("proposed").build(model).retarget(np.asarray(state["p_g"]), state["phase"])
    assert TrajectoryConfig().distance_bound - eq7.detail["distance"] < 0.01
    assert np.linalg.norm(eq7.posture[1] - true_elbow) > 0.10
    policy = get_method(ROBUST).build(model)
    moves = np.random.default_rng(5).standard_normal((50, 3))
    moves *= 0.02 / np.linalg.norm(moves, axis=1, keepdims=True)
    errors = [
        np.linalg.norm(policy.retarget(np.asarray(state["p_g"]) + m, state["phase"]).posture[1] - true_elbow)
        for m in np.vstack([np.zeros(3), moves])
    ]
    assert errors[0] < 0.04
    assert max(errors) < 0.10
