"""Eq 2 on the simulated Baxter: known pushes through the physics (looser bounds than the benchmark)."""

import numpy as np
import pytest

from dressing.experiments.force_validation import (
    moving_false_positives,
    noisy_filter_figures,
    random_configurations,
    static_errors,
)
from dressing.sim.baxter import Baxter
from dressing.sim.scene import Scene


@pytest.fixture(scope="module")
def configs():
    with Scene() as scene:
        return random_configurations(Baxter(scene), 12, np.random.default_rng(11))


def test_known_forces_are_estimated_within_a_newton_without_noise(configs):
    errors = static_errors(configs, np.random.default_rng(12))
    assert np.median(errors) <= 0.5
    assert np.percentile(errors, 95) <= 1.5


def test_smoothed_estimate_with_sensor_noise_is_accurate_and_fast(configs):
    rmse, rise_ms = noisy_filter_figures(configs[:4], seed=13)
    assert rmse <= 1.5
    assert 0 < rise_ms <= 150


def test_moving_without_contact_stays_under_the_deadband():
    rate, peak = moving_false_positives("inverse_dynamics", length=0.3)
    assert rate <= 0.02
    assert peak < 4.0
