"""How far each re-target policy's choice moves when P_g moves: eq 7 on its knife-edge, and ours (Section IV-C).

Reads the re-target states recorded by ``benchmarks/retarget_states.py``
(``benchmarks/data/retarget_states.json``; the V-D set by default, ``--set``
for a development one): at each, the sleeve centre P_g the policy was asked
with, the phase and the true arm posture. A stateless policy's choice is a
function of P_g and the phase alone, so querying it offline gives exactly
what the trial's policy would have chosen there. Every policy is built as
the trials build it (:meth:`dressing.methods.Method.build` on the scenario's
model ``data/models/<scenario>.npz``) and queried at P_g and at P_g moved by
0.5, 1, 2 and 3 cm in uniformly random directions (``--draws`` per state and
radius, the same draws for every policy; numpy Generator, ``--seed``).

The policies: ``proposed`` (eq 7, :class:`dressing.methods.LatentDensity`),
``min_risk`` (ours, :class:`dressing.methods.MinimumRiskPosture`) and,
for reference, ``mean_feasible``: the density-weighted mean posture of eq 8's
feasible set (no posture of the model; the candidate that ended the forearm
phase early under ``scratch``). ``--alternatives`` adds two that were weighed
on the development states and not kept: ``smoothed_argmax``, eq 7's argmax
with eq 8's box smoothed by a 2 cm Gaussian uncertainty of P_g, and
``min_risk_wide``, ``min_risk`` with dl = 0.09 m (the taut opening's radius
less an arm's). The initial waypoints do not depend on P_g
and the tracker's posterior on the whole trial, so neither is queried.

Per scenario and policy it prints the error of the chosen joint against the
true one (the elbow while the forearm is dressed, the shoulder while the
upper arm is) at P_g, its median and quartiles under each jitter, the flip
rate (error above 10 cm), the chosen posture's margin to dl (dl − d; for eq 7
the argmax's), eq 8's feasible set's size and its best (the least error of
any feasible posture), and the time a query takes. Then the targets: at
2 cm, ``min_risk``'s flip rate at most half of eq 7's, and no scenario's
median error more than 1 cm worse than eq 7's. The last stdout line is one
JSON object ``{"paper_policy": "proposed", "robust_policy": "min_risk",
"policies": {name: {"flip_rate": {"0.005": x, "0.01": x, "0.02": x,
"0.03": x}, "median_error_m": x, "by_scenario": {scenario: {...}}}},
"query_time": {name: {"median_us": x, "p99_us": x, "median_over_eq7": x}}}``;
``median_error_m`` is at the recorded P_g, the flip rates pool every state's
draws; a query's time is also given as a ratio to eq 7's in the same run.
About 3 minutes for the 30 V-D states on one core.

    python benchmarks/retarget_sensitivity.py [--set vd] [--draws 200] [--seed 2017]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.stats import ncx2

from dressing.arm_geometry import Polylines
from dressing.experiments.modeling import scenario_model
from dressing.methods import ROBUST, get_method
from dressing.robust_retarget import TARGET_JOINT, posterior_weights
from dressing.trajectory import TrajectoryConfig, TrajectoryUpdater
from dressing.user_model import LatentUserModel

STATES = Path(__file__).resolve().parent / "data" / "retarget_states.json"
RADII = (0.005, 0.01, 0.02, 0.03)
"""How far P_g is moved, m."""
FLIP_ERROR = 0.10
"""An error above this counts as a flip to another posture, m."""
PAPER, REFERENCE = "proposed", "mean_feasible"
TARGET_RADIUS = 0.02
"""The jitter at which the targets are checked, m."""


class MeanFeasible:
    """The density-weighted mean posture of eq 8's feasible set (:func:`dressing.robust_retarget.posterior_weights`)."""

    def __init__(self, model: LatentUserModel, config: TrajectoryConfig):
        self.density, self.postures = model.grid_density_, model.grid_postures_
        self.updater = TrajectoryUpdater.from_user_model(model, config)

    def choose(self, position: np.ndarray, phase: str) -> tuple[np.ndarray | None, float | None]:
        feasible = self.updater.feasible_set(position).mask
        if not feasible.any():
            return None, None
        return posterior_weights(self.density, feasible) @ self.postures, None


class Registered:
    """A policy of :data:`dressing.methods.METHODS_BY_NAME`, built as :func:`run_trial` builds it."""

    def __init__(self, name: str, model: LatentUserModel, config: TrajectoryConfig):
        self.policy = get_method(name).build(model, config)

    def choose(self, position: np.ndarray, phase: str) -> tuple[np.ndarray | None, float | None]:
        choice = self.policy.retarget(position, phase)
        if choice.posture is None:
            return None, None
        return np.asarray(choice.posture, float).ravel(), choice.detail.get("distance")


class SmoothedArgmax:
    """Eq 7's argmax with eq 8's box smoothed by P_g's uncertainty: density times the chance of being feasible.

    P_g + u with u ~ N(0, σ² I): the distance from P_g + u to a long straight
    arm is a non-central chi with 2 degrees of freedom, so the chance that
    d < dl is ``ncx2.cdf(dl² / σ², 2, d² / σ²)`` (taken as 0 beyond dl + 6σ).
    """

    def __init__(self, model: LatentUserModel, config: TrajectoryConfig, sigma: float):
        self.density, self.postures, self.config, self.sigma = model.grid_density_, model.grid_postures_, config, sigma
        self.arms = Polylines.from_postures(self.postures)

    def choose(self, position: np.ndarray, phase: str) -> tuple[np.ndarray | None, float | None]:
        distance2 = self.arms.nearest(position).distance2
        near = np.flatnonzero(distance2 < (self.config.distance_bound + 6 * self.sigma) ** 2)
        if near.size == 0:
            return None, None
        chance = ncx2.cdf(self.config.distance_bound**2 / self.sigma**2, 2, distance2[near] / self.sigma**2)
        k = int(near[np.argmax(self.density[near] * chance)])
        return self.postures[k], float(np.sqrt(distance2[k]))


WIDE_BOUND = 0.09
"""dl of ``min_risk_wide``, m: the taut opening's radius (:attr:`SleeveConfig.opening_radius`, 0.13 m) less an arm's
radius of 0.04 m: where the arm's axis can be when the arm presses the sleeve."""
SMOOTHING = 0.02
"""σ of ``smoothed_argmax``, m: the 2 cm by which the targets move P_g."""


def build_policies(model: LatentUserModel, config: TrajectoryConfig, alternatives: bool) -> dict:
    """Every queried policy on one scenario's model, by name; with ``alternatives`` also the ones weighed and left."""
    policies = {
        PAPER: Registered(PAPER, model, config),
        ROBUST: Registered(ROBUST, model, config),
        REFERENCE: MeanFeasible(model, config),
    }
    if alternatives:
        policies["smoothed_argmax"] = SmoothedArgmax(model, config, SMOOTHING)
        policies["min_risk_wide"] = Registered(ROBUST, model, replace(config, distance_bound=WIDE_BOUND))
    return policies


def load_states(path: Path, name: str) -> list[dict]:
    """The set's re-target states, each with its trial's scenario and seed."""
    trials = json.loads(Path(path).read_text())["sets"][name]
    return [{"scenario": t["scenario"], "seed": t["seed"], **s} for t in trials for s in t["states"]]


def sphere(rng: np.random.Generator, n: int) -> np.ndarray:
    """n directions uniform on the unit sphere, (n, 3)."""
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def timed_error(policy, point: np.ndarray, state: dict, clock: list[float]) -> tuple[float, float | None]:
    """The policy's error at ``point`` for the state's phase and true joint, m (NaN: no target), and its d."""
    joint = TARGET_JOINT[state["phase"]]
    start = time.perf_counter()
    posture, distance = policy.choose(point, state["phase"])
    clock.append(time.perf_counter() - start)
    if posture is None:
        return np.nan, distance
    return float(np.linalg.norm(posture[joint] - np.asarray(state["true_posture"], float)[joint])), distance


def measure(
    states: list[dict], draws: int, seed: int, config: TrajectoryConfig, alternatives: bool = False
) -> tuple[dict, list[dict], dict]:
    """Every policy's errors at every state and jitter, the per-state facts of eq 8's set, and the query times.

    Returns
    -------
    errors : dict
        ``errors[policy][i]`` for state i: ``{"at_pg": e, "margin": dl − d or None, radius: (draws,) errors}``, m
        (NaN where the policy gives no target).
    facts : list of dict
        Per state: ``feasible`` (size of eq 8's set at P_g) and ``best`` (its least error, m).
    timing : dict
        Per policy, the median and 99th percentile of a query's time, µs.
    """
    rng = np.random.default_rng(seed)
    models, errors, facts, times = {}, {}, [], {}
    for state in states:
        scenario = state["scenario"]
        if scenario not in models:
            model = scenario_model(scenario)
            models[scenario] = (
                model,
                TrajectoryUpdater.from_user_model(model, config),
                build_policies(model, config, alternatives),
            )
        model, updater, policies = models[scenario]
        position = np.asarray(state["p_g"], float)
        joint = TARGET_JOINT[state["phase"]]
        true = np.asarray(state["true_posture"], float)[joint]
        feasible = updater.feasible_set(position).mask
        grid_errors = np.linalg.norm(model.grid_postures_[:, joint] - true, axis=1)
        facts.append({"feasible": int(feasible.sum()), "best": float(grid_errors[feasible].min(initial=np.inf))})
        offsets = {radius: radius * sphere(rng, draws) for radius in RADII}
        for name, policy in policies.items():
            clock = times.setdefault(name, [])
            at_pg, distance = timed_error(policy, position, state, clock)
            row = {"at_pg": at_pg, "margin": None if distance is None else config.distance_bound - distance}
            for radius, moves in offsets.items():
                row[radius] = np.array([timed_error(policy, position + move, state, clock)[0] for move in moves])
            errors.setdefault(name, []).append(row)
    timing = {
        name: {"median_us": float(np.median(t) * 1e6), "p99_us": float(np.percentile(t, 99) * 1e6)}
        for name, t in times.items()
    }
    return errors, facts, timing


def _quartiles(values: np.ndarray) -> dict:
    q25, q50, q75 = np.nanpercentile(values, [25, 50, 75])
    return {"q25": float(q25), "median": float(q50), "q75": float(q75)}


def summarise(states: list[dict], errors: dict, facts: list[dict]) -> dict:
    """The figures of the last JSON line (module docstring), per policy and scenario."""
    scenarios = list(dict.fromkeys(s["scenario"] for s in states))
    out = {}
    for name, rows in errors.items():
        by_scenario = {}
        for scenario in scenarios:
            picked = [i for i, s in enumerate(states) if s["scenario"] == scenario]
            margins = [rows[i]["margin"] for i in picked if rows[i]["margin"] is not None]
            by_scenario[scenario] = {
                "states": len(picked),
                "median_error_m": float(np.nanmedian([rows[i]["at_pg"] for i in picked])),
                "flip_rate": {
                    str(r): float(np.mean(np.concatenate([rows[i][r] for i in picked]) > FLIP_ERROR)) for r in RADII
                },
                "jitter_error_m": {str(r): _quartiles(np.concatenate([rows[i][r] for i in picked])) for r in RADII},
                "margin_to_dl_m": _quartiles(np.array(margins)) if margins else None,
                "feasible_points": [
                    min(facts[i]["feasible"] for i in picked),
                    max(facts[i]["feasible"] for i in picked),
                ],
                "feasible_best_m": float(np.median([facts[i]["best"] for i in picked])),
            }
        out[name] = {
            "flip_rate": {str(r): float(np.mean(np.concatenate([row[r] for row in rows]) > FLIP_ERROR)) for r in RADII},
            "median_error_m": float(np.nanmedian([row["at_pg"] for row in rows])),
            "by_scenario": by_scenario,
        }
    return out


def targets(policies: dict) -> dict:
    """The robust policy's targets against eq 7's at :data:`TARGET_RADIUS` (module docstring): each True or False."""
    key = str(TARGET_RADIUS)
    paper, ours = policies[PAPER], policies[ROBUST]
    worse_jitter = {
        s: ours["by_scenario"][s]["jitter_error_m"][key]["median"] - v["jitter_error_m"][key]["median"]
        for s, v in paper["by_scenario"].items()
    }
    worse_at_pg = {
        s: ours["by_scenario"][s]["median_error_m"] - v["median_error_m"] for s, v in paper["by_scenario"].items()
    }
    return {
        "flip_rate_at_most_half": ours["flip_rate"][key] <= 0.5 * paper["flip_rate"][key],
        "no_scenario_median_1cm_worse_under_jitter": max(worse_jitter.values()) <= 0.01,
        "no_scenario_median_1cm_worse_at_pg": max(worse_at_pg.values()) <= 0.01,
        "worst_scenario_excess_m": {"jitter": max(worse_jitter.values()), "at_pg": max(worse_at_pg.values())},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=Path, default=STATES)
    parser.add_argument("--set", default="vd", help="the recorded set (default vd)")
    parser.add_argument("--draws", type=int, default=200, help="random directions per state and radius")
    parser.add_argument("--seed", type=int, default=2017, help="seed of the directions' Generator")
    parser.add_argument("--alternatives", action="store_true", help="also the policies weighed and not kept")
    args = parser.parse_args()
    config = TrajectoryConfig()
    states = load_states(args.states, args.set)
    errors, facts, timing = measure(states, args.draws, args.seed, config, args.alternatives)
    policies = summarise(states, errors, facts)
    cm = 100.0
    print(f"set {args.set}: {len(states)} re-target states, {args.draws} draws per state and radius (seed {args.seed})")
    print("error of the chosen joint, cm: at P_g | median [q25, q75] at each jitter | flip rate > 10 cm")
    for scenario in policies[PAPER]["by_scenario"]:
        fact = policies[PAPER]["by_scenario"][scenario]
        lo, hi = fact["feasible_points"]
        print(
            f"{scenario} ({fact['states']} states; eq 8's set {lo}-{hi} points, "
            f"its best {fact['feasible_best_m'] * cm:.1f})"
        )
        for name, figures in policies.items():
            row = figures["by_scenario"][scenario]
            jitter = "  ".join(
                f"{float(r) * cm:g}: {q['median'] * cm:4.1f} [{q['q25'] * cm:4.1f}, {q['q75'] * cm:4.1f}]"
                for r, q in row["jitter_error_m"].items()
            )
            flips = " ".join(f"{v:.2f}" for v in row["flip_rate"].values())
            margin = row["margin_to_dl_m"]
            margin_text = (
                ""
                if margin is None
                else f" | dl - d {margin['median'] * cm:.1f} [{margin['q25'] * cm:.1f}, {margin['q75'] * cm:.1f}]"
            )
            print(f"  {name:>13}: {row['median_error_m'] * cm:4.1f} | {jitter} | {flips}{margin_text}")
    for name, figures in policies.items():
        flips = ", ".join(f"{float(r) * cm:g} cm {v:.3f}" for r, v in figures["flip_rate"].items())
        print(f"all {name:>13}: median error at P_g {figures['median_error_m'] * cm:.1f} cm; flip rate {flips}")
    for name, t in timing.items():
        t["median_over_eq7"] = t["median_us"] / timing[PAPER]["median_us"]
        print(
            f"query time {name:>13}: median {t['median_us']:.0f} us ({t['median_over_eq7']:.2f}x eq 7's in this run), "
            f"p99 {t['p99_us']:.0f} us"
        )
    verdict = targets(policies)
    excess = verdict.pop("worst_scenario_excess_m")
    print(
        f"targets at {TARGET_RADIUS * cm:g} cm ({ROBUST} against eq 7): flip rate at most half: "
        f"{verdict['flip_rate_at_most_half']}; no scenario's median more than 1 cm worse: under jitter "
        f"{verdict['no_scenario_median_1cm_worse_under_jitter']} (worst excess {excess['jitter'] * cm:+.1f} cm), "
        f"at P_g {verdict['no_scenario_median_1cm_worse_at_pg']} (worst excess {excess['at_pg'] * cm:+.1f} cm)"
    )
    print(json.dumps({"paper_policy": PAPER, "robust_policy": ROBUST, "policies": policies, "query_time": timing}))


if __name__ == "__main__":
    main()
