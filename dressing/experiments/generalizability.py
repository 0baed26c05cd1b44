"""Section V-D: the generalizability sweep (Fig 6, the rank-sum tests).

Six scenarios (four users; elbow, shoulder and elbow+shoulder limitations)
× five methods (the paper's three, ``tracking`` and ``min_risk``) × five
trials = 150 trials, each with its own seed (the V-D seed rule,
:func:`dressing.experiments.sweep_spec.vd_seed`), each user with the model
fitted to the scenario's own recording (``data/models``). Every trial follows
the V-C protocol: the user moves suddenly to a fixed posture while the
forearm is being dressed. It is a sweep spec (:func:`vd_spec`), run like any
other by :func:`dressing.experiments.sweep.run_sweep`; :func:`sweep_figures`
gives its figures: success, Fig 6's medians, the rank-sum tests
(:mod:`dressing.experiments.comparisons`), where the forces come from.
"""

from __future__ import annotations

import numpy as np

from dressing.events import EventKind
from dressing.experiments.comparisons import METRICS, methods_of, rank_sum_tests
from dressing.experiments.hierarchical_control import PERTURBATION
from dressing.experiments.segments import SEGMENTS
from dressing.experiments.sweep_spec import SweepSpec
from dressing.methods import ALL_METHODS
from dressing.phases import Phase
from dressing.sim.human.scenarios import DRESSING_SCENARIOS
from dressing.waypoint_progress import PhaseEnd

TRIALS_PER_METHOD = 5
"""Trials per scenario and method (the paper's five)."""


def vd_spec(trials: int = TRIALS_PER_METHOD, scenarios=DRESSING_SCENARIOS, methods=ALL_METHODS) -> SweepSpec:
    """The V-D sweep as a spec: ``trials`` V-D seeds per scenario and method, the V-C move, the trial defaults."""
    return SweepSpec(tuple(scenarios), tuple(methods), trials, perturbation=PERTURBATION)


def retarget_errors(summaries: list[dict], method: str) -> list[float]:
    """Every re-target error of ``method``'s trials, m (:meth:`TrialResult.retarget_errors`), pooled."""
    return [
        e["detail"]["error_m"]
        for s in summaries
        if s["method"] == method
        for e in s["events"]
        if e["kind"] == EventKind.RETARGET
    ]


def _ends(hows: list[str | None]) -> dict[str, int]:
    """How many ends were ``reached`` and how many ``stalled`` (:class:`dressing.waypoint_progress.PhaseEnd`)."""
    return {how.value: hows.count(how) for how in PhaseEnd}


def _median_or_none(values: list[float]) -> float | None:
    return float(np.median(values)) if values else None


def sweep_figures(summaries: list[dict]) -> dict:
    """The V-D figures for ``results.json``: success, medians per method, the p-values, failures.

    ``trials`` and ``success_trials`` count every method's trials,
    ``dressed`` and ``trials_by_method`` each method's. ``retarget_error_m``
    is the median over every re-target of a method's trials (None for a
    method that never re-targets: without the high-priority task a push does
    not end the approach); ``tracking_error_m`` the median over trials of
    the trial's median distance from the believed to the true elbow and
    shoulder (:meth:`TrialResult.tracking_errors`).
    ``steps_above_4n_by_segment`` and ``mean_force_above_4n_by_segment``
    are each segment's median over a method's trials
    (:mod:`dressing.experiments.segments`); ``phase_ends`` counts how every
    phase of a method's trials ended, ``forearm_ends`` how the forearm
    phase did (under the push, the approach of the re-targeted elbow).
    """
    methods = methods_of(summaries)
    medians = {
        metric: {m: float(np.median([s[metric] for s in summaries if s["method"] == m])) for m in methods}
        for metric in METRICS
    }
    errors = {m: retarget_errors(summaries, m) for m in methods}
    tracking = {
        m: {
            joint: _median_or_none(
                [
                    s["tracking_error_m"][joint]
                    for s in summaries
                    if s["method"] == m and s["tracking_error_m"][joint] is not None
                ]
            )
            for joint in ("elbow", "shoulder")
        }
        for m in methods
    }
    return {
        "trials": len(summaries),
        "success_trials": int(sum(s["success"] for s in summaries)),
        "success_dressed": all(s["success"] for s in summaries),
        "trials_by_method": {m: sum(s["method"] == m for s in summaries) for m in methods},
        "dressed": {m: sum(s["method"] == m and s["success"] for s in summaries) for m in methods},
        "median_mean_force_n": medians["mean_force_above_4n"],
        "median_steps_above_4n": medians["steps_above_4n"],
        "retarget_error_m": {m: _median_or_none(e) for m, e in errors.items()},
        "retargets": {m: len(e) for m, e in errors.items()},
        "tracking_error_m": tracking,
        **{
            f"{metric}_by_segment": {
                m: {
                    segment: float(
                        np.median([s[f"{metric}_by_segment"][segment] for s in summaries if s["method"] == m])
                    )
                    for segment in SEGMENTS
                }
                for m in methods
            }
            for metric in METRICS
        },
        "phase_ends": {
            m: _ends([how for s in summaries if s["method"] == m for how in s["phase_ends"].values()]) for m in methods
        },
        "forearm_ends": {
            m: _ends([s["phase_ends"].get(Phase.FOREARM) for s in summaries if s["method"] == m]) for m in methods
        },
        **rank_sum_tests(summaries),
        "failures": [f"{s['scenario']}/{s['method']}/{s['k']}: {s['failure']}" for s in summaries if not s["success"]],
    }
