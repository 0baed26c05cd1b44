"""A re-target that is not on a knife-edge: the minimum-risk posture of eq 8's feasible set (beyond the paper).

Eq 7 takes the densest latent grid posture among those whose arm lies within
eq 8's shell ``dr < d < dl`` of the task point P_g. Read as Bayes' rule, the
KDE density f̂ of eq 6 is a prior over the grid postures and eq 8 a box
likelihood of P_g given a posture: eq 7 is the posterior's mode (MAP). The
mode of a prior cut off by a box lies on the box's edge wherever the prior
grows outwards, and it jumps from one posture to a distant one as P_g moves:
in the V-D trials eq 7's choice lies 4.1-5.0 cm from P_g with dl = 5 cm, and
a 2 cm move of P_g in a random direction makes its joint more than 10 cm
from the true one in 39 % of draws (``benchmarks/retarget_sensitivity.py``;
this module's choice: 7 %).

This module keeps eq 8's posterior (prior f̂ on the grid, eq 8's feasible
set with its widening rule) and changes the decision. A choice is judged at
one joint, the phase's target (the elbow while the forearm is dressed, the
shoulder while the upper arm is, the waypoint standing off it), so the loss
of a choice is the squared distance from its joint to the true one. The posterior's expected loss of grid posture k is

    R(k) = Σ_j w_j ||p_k − p_j||² = ||p_k − p̄||² + Σ_j w_j ||p_j − p̄||²,

with w_j ∝ f̂(x̂_j) on the feasible set, p_j the joint of posture j and p̄ the
posterior mean joint. The Bayes decision over all points is p̄ itself, which
is no posture of the model: the mean of joints spread along an arc lies
inside the arc, nearer P_g than any arm puts it. Restricted to the model's
postures, the decision is the feasible posture whose joint is nearest p̄
(:func:`minimum_risk_index`). The mean averages hundreds of feasible
postures, so a posture entering or leaving the shell as P_g moves shifts it
little, and the posture nearest it little with it; and the choice stays one
of the arms the GP-LVM reconstructs.

Chosen on the development states alone (``benchmarks/retarget_states.py``
records them; ``benchmarks/retarget_sensitivity.py --set development
--alternatives`` compares): it keeps eq 8's dl and eq 6's density as they
are, so that only the decision differs from eq 7. Smoothing eq 8's box by
P_g's uncertainty and keeping the argmax left the choice on a knife-edge;
the posterior mean itself is no arm of the model.

Pure numpy, deterministic (ties go to the first posture in grid order), no
pybullet. :class:`MinimumRiskSelector` is eq 7's
:class:`dressing.trajectory.TrajectoryUpdater` with this decision on the same
feasible set; :class:`dressing.methods.MinimumRiskPosture` is its re-target
policy, the method :data:`dressing.methods.ROBUST`.
"""

from __future__ import annotations

import math

import numpy as np

from dressing.arm_posture import JOINTS, PHASE_JOINT
from dressing.phases import Phase
from dressing.trajectory import FeasibleSet, TrajectoryUpdater

TARGET_JOINT = {
    phase: slice(3 * JOINTS.index(joint), 3 * JOINTS.index(joint) + 3)
    for phase, joint in PHASE_JOINT.items()
    if phase is not Phase.REACH_HAND
}
"""Columns of a posture (9,) that hold a re-target's joint: the elbow, then the shoulder (Section IV-C)."""


def posterior_weights(density: np.ndarray, feasible: np.ndarray) -> np.ndarray:
    """Eq 8's posterior over the grid: the KDE density f̂ of eq 6 restricted to the feasible set, summing to 1.

    Parameters
    ----------
    density : ndarray, shape (M,)
        f̂(x̂_k) at the grid points, ≥ 0.
    feasible : ndarray of bool, shape (M,)
        Eq 8's feasible set (:meth:`TrajectoryUpdater.feasible_set`), with at least one True.

    Returns
    -------
    ndarray, shape (M,)
        w_k ∝ f̂(x̂_k) on the feasible set, 0 elsewhere. Where f̂ is 0 on the
        whole set (the KDE underflows far from the data) the prior says
        nothing there and the weights are uniform over the set.
    """
    weights = np.where(feasible, density, 0.0)
    total = weights.sum()
    if total > 0.0:
        return weights / total
    return feasible / feasible.sum()


def minimum_risk_index(joints: np.ndarray, weights: np.ndarray) -> tuple[int, np.ndarray]:
    """The posture of least posterior expected squared error of its joint, among those of positive weight.

    Parameters
    ----------
    joints : ndarray, shape (M, 3)
        The target joint p_k of each grid posture, m.
    weights : ndarray, shape (M,)
        Posterior weights w_k ≥ 0 summing to 1 (:func:`posterior_weights`).

    Returns
    -------
    index : int
        argmin over {k : w_k > 0} of ||p_k − p̄||², the first on a tie.
    mean : ndarray, shape (3,)
        The posterior mean joint p̄ = Σ_k w_k p_k, m.
    """
    mean = weights @ joints
    gap2 = np.sum((joints - mean) ** 2, axis=1)
    return int(np.argmin(np.where(weights > 0.0, gap2, np.inf))), mean


class MinimumRiskSelector(TrajectoryUpdater):
    """Eq 8's feasible posture of least posterior expected error of its target joint (eqs 6, 8; module docstring).

    Eq 7's updater (:class:`dressing.trajectory.TrajectoryUpdater`: the same
    grid, the same feasible set and its widening, the same statuses) with
    another decision (:meth:`decide`). The grid's density must be ≥ 0.
    """

    def __init__(self, grid_density, grid_postures, config=None) -> None:
        super().__init__(grid_density, grid_postures, config)
        if (self._density < 0.0).any():
            raise ValueError(f"grid_density must be >= 0 (a density), got a minimum of {self._density.min()!r}")
        self._joints = {phase: np.ascontiguousarray(self._postures[:, cols]) for phase, cols in TARGET_JOINT.items()}

    def decide(self, feasible: FeasibleSet, phase: Phase) -> tuple[int, dict]:
        """The feasible grid index whose joint is nearest the posterior mean joint; its posterior spread, m.

        Returns
        -------
        index : int
        detail : dict
            ``spread_m``: the posterior's root-mean-square distance of the
            chosen joint from the true one, sqrt(R(k)), m: how unsure the choice is.
        """
        rows = np.flatnonzero(feasible.mask)
        weights = posterior_weights(self._density, feasible.mask)[rows]
        joints = self._joints[phase][rows]
        j, _ = minimum_risk_index(joints, weights)
        risk = float(weights @ np.sum((joints - joints[j]) ** 2, axis=1))
        return int(rows[j]), {"spread_m": math.sqrt(risk)}
