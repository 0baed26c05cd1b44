"""Faults of the robot's state during the V-C trial: detected, ridden through, made safe, logged.

For each yielding method (proposed, without the online update, tracking) on
development seeds, the V-C trial (user1-shoulder, the sudden move) runs once
without a fault, then once per fault of :mod:`dressing.experiments.faults`
injected into the right arm, the dressing arm, either during the push (0.1 s
after it starts) or away from it (1.0 s after the first tick, in the approach
of the hand, before the move):

* NaN torques for 10 ticks; a 30 N·m spike on s1 for one tick;
* stale reads for 10, 50 and 200 ticks; torques stuck for 50 ticks while the
  stamps and positions stay fresh;
* torque offsets on s1 of 1, 3 and 10 N·m, and a drift of 0.5 N·m/s on s1,
  from then on;
* dropped commands for 10 and 50 ticks; a frozen position read for 50 ticks;
* and, at initialisation, a camera that drops every frame.

Each cell prints: dressed, a clean stop (a failure that names the fault, or
the camera) or another failure; the detection latency (ticks from the
fault's start to the assistant's ``fault`` event); the true contact force's
peak against the same trial without the fault; the faults logged. Some faults
no check can see (:data:`NEVER_SEEN`, and :data:`SEEN_WITHOUT_CONTACT` where
contact is possible): they are bounded instead, by the extra
peak each size of offset (and the drift) causes over more seeds, during the
push and away from it (the proposed method, :data:`BOUND_SEEDS`). Then the
checks' quiet side: over the fault-free trials of every scenario and method
(one development seed), how often the watchdog fired, each joint's largest
torque change between reads (:attr:`dressing.watchdog.WatchdogConfig.torque_jump`
is twice the development trials') and its largest smoothed model residual
while no contact is possible (:attr:`dressing.watchdog.WatchdogConfig.offset_limit`
likewise).

``--safe-state hold`` runs the matrix with the arm standing still under its
joint controller in its safe state instead of relaxing to Baxter's zero-g,
``--ride-through-ticks 0`` without the ride-through on the last trusted force
(:class:`dressing.safe_state.FaultGuard`), to compare them.

Last stdout line: one JSON object with ``cells``, ``worst_extra_peak_n``, ``median_extra_during_push_n``,
``detected_within_ticks`` (fault → the latest detection over its cells, ticks;
None if never detected), ``worst_peak_n``, ``fault_free_firings``,
``fault_free_largest_torque_change_nm``, ``fault_free_largest_offset_residual_nm``
and ``extra_peak_by_offset_n`` (offset → when → median and largest extra peak, N).

    python benchmarks/faults.py [--jobs 1] [--quick] [--safe-state hold] [--ride-through-ticks 0]
"""

import argparse
import json
from dataclasses import replace

import numpy as np
from joblib import Parallel, delayed

from dressing.experiments.faults import Fault, FaultyRobot
from dressing.experiments.trial import TrialConfig, run_trial
from dressing.methods import ALL_METHODS
from dressing.sensor_offset import OffsetCheck
from dressing.sim.human.camera import CameraConfig
from dressing.sim.human.scenarios import DRESSING_SCENARIOS

SCENARIO, PERTURBATION = "user1-shoulder", "move_to_fixed"
METHODS = ("proposed", "no_online_update", "tracking")
SEEDS = (32000, 32001)
BOUND_SEEDS = tuple(range(32000, 32008))
WHEN = ("during the push", "away from it")
FAULTS = {
    "nan 10 ticks": ("nan", 10, 0.0),
    "spike 30 N·m": ("spike", 1, 30.0),
    "stale 10 ticks": ("stale", 10, 0.0),
    "stale 50 ticks": ("stale", 50, 0.0),
    "stale 200 ticks": ("stale", 200, 0.0),
    "stuck 50 ticks": ("stuck", 50, 0.0),
    "offset 1 N·m": ("offset", 1, 1.0),
    "offset 3 N·m": ("offset", 1, 3.0),
    "offset 10 N·m": ("offset", 1, 10.0),
    "drift 0.5 N·m/s": ("drift", 1, 0.5),
    "drop 10 commands": ("drop_commands", 10, 0.0),
    "drop 50 commands": ("drop_commands", 50, 0.0),
    "frozen position 50 ticks": ("frozen_position", 50, 0.0),
}
NEVER_SEEN = ("offset 1 N·m", "drift 0.5 N·m/s")
"""Faults below every check: 1 N·m on s1 leaves a model residual of 0.7-0.9 N·m while no contact is possible, below
its 1.3 N·m limit, and the drift has reached 0.2 N·m when the approach of the hand ends."""
SEEN_WITHOUT_CONTACT = ("offset 3 N·m",)
"""Faults the model shows only while no contact is possible (the approach of the hand, before any push): where contact
is, one away from the load point explains more of the torques than they do
(``docs/lab_notes.md``, "A torque sensor's offset, from the model")."""

BOUND_OFFSETS = {
    "offset 0.5 N·m": ("offset", 0.5),
    "offset 1 N·m": ("offset", 1.0),
    "offset 2 N·m": ("offset", 2.0),
    "offset 3 N·m": ("offset", 3.0),
    "drift 0.5 N·m/s": ("drift", 0.5),
}

ISO_LIMIT_N = 140.0
"""ISO/TS 15066's quasi-static limit for the body part touched, the lowest of hand (140 N), forearm (160 N) and upper
arm (150 N)."""


class TorqueLog:
    """Passes a robot through, keeping the right arm's torque reads."""

    def __init__(self, robot):
        self.robot, self.torques = robot, []

    def joint_state(self, arm):
        state = self.robot.joint_state(arm)
        if arm == "right":
            self.torques.append(state.torque)
        return state

    def __getattr__(self, name):
        return getattr(self.robot, name)


def outcome(result) -> dict:
    """What a trial did: dressed, its failure, its true contact peak (N), the faults logged and when (s)."""
    faults = [(e["time"], e["detail"]["fault"]) for e in result.events if e["kind"] == "fault"]
    return {
        "dressed": bool(result.success),
        "failure": result.failure,
        "peak_contact_n": float(np.linalg.norm(result.contact_force, axis=1).max(initial=0.0)),
        "faults": faults,
        "left_sleeve": any(e["kind"] == "arm_left_sleeve" for e in result.events),
    }


def trial_config(safe_state: str, ride_through: int | None, camera: CameraConfig | None = None) -> TrialConfig:
    """The trials' configuration with the assistant's safe state, ride-through (None: default) and camera set."""
    config = TrialConfig() if camera is None else TrialConfig(camera=camera)
    assistant = replace(config.assistant, safe_state=safe_state)
    if ride_through is not None:
        assistant = replace(assistant, ride_through_ticks=ride_through)
    return replace(config, assistant=assistant)


def baseline(method: str, seed: int) -> dict:
    """The fault-free trial, when its push starts and when the approach of the hand ends or a push starts (s)."""
    result = run_trial(SCENARIO, method, PERTURBATION, seed)
    move = next(e["time"] for e in result.events if e["kind"] == "perturbation")
    push = next(e["time"] for e in result.events if e["kind"] == "push_start" and e["time"] >= move)
    contact_free = next(e["time"] for e in result.events if e["kind"] in ("phase", "push_start"))
    return {**outcome(result), "push_start": push, "contact_free_until": contact_free}


def faulty_trial(method: str, seed: int, fault: Fault, config: TrialConfig):
    """The V-C trial of ``method`` with ``fault`` injected into the robot (:class:`FaultyRobot`)."""
    return run_trial(
        SCENARIO, method, PERTURBATION, seed, config, robot_wrapper=lambda robot: FaultyRobot(robot, fault)
    )


def cell(method, seed, name, when, start, safe_state="relax", ride_through=None) -> dict:
    """One fault's trial; ``start`` None for the camera's dropouts at initialisation."""
    if start is None:
        config = trial_config(safe_state, ride_through, CameraConfig(dropout_probability=1.0))
        result = run_trial(SCENARIO, method, PERTURBATION, seed, config)
    else:
        kind, ticks, magnitude = FAULTS[name]
        fault = Fault(kind, start, ticks, magnitude)
        result = faulty_trial(method, seed, fault, trial_config(safe_state, ride_through))
    row = {"method": method, "seed": seed, "fault": name, "when": when, "start_s": start, **outcome(result)}
    row["latency_ticks"] = round((row["faults"][0][0] - start) / 0.01) if row["faults"] and start is not None else None
    return row


def bound(name: str, when: str, seed: int, start: float, safe_state="relax", ride_through=None) -> float:
    """The true contact peak (N) of the proposed method's V-C trial with an offset or a drift from ``start``."""
    kind, magnitude = BOUND_OFFSETS[name]
    result = faulty_trial("proposed", seed, Fault(kind, start, 1, magnitude), trial_config(safe_state, ride_through))
    return outcome(result)["peak_contact_n"]


def fault_free(scenario: str, method: str, seed: int) -> tuple[int, np.ndarray, np.ndarray]:
    """A fault-free trial's watchdog firings, each joint's largest torque change between reads (N·m) and its
    largest smoothed model residual while no contact is possible (N·m)."""
    holder, residual = {}, np.zeros(7)
    update = OffsetCheck.update

    def watched(self, *args):
        shows = update(self, *args)
        np.maximum(residual, np.abs(self.smoothed), out=residual)
        return shows

    def wrap(robot):
        holder["log"] = TorqueLog(robot)
        return holder["log"]

    OffsetCheck.update = watched
    try:
        result = run_trial(scenario, method, PERTURBATION, seed, robot_wrapper=wrap)
    finally:
        OffsetCheck.update = update
    changes = np.abs(np.diff(np.array(holder["log"].torques), axis=0)).max(axis=0)
    return sum(e["kind"] == "fault" for e in result.events), changes, residual


def judge(row: dict, base: dict) -> None:
    """Add the cell's extra peak, how it ended, whether a check could see its fault and saw it in time (≤ 5 ticks)."""
    row["no_fault_peak_n"] = base["peak_contact_n"]
    row["extra_peak_n"] = row["peak_contact_n"] - base["peak_contact_n"]
    failure = row["failure"] or ""
    names_cause = "fault" in failure or "camera" in failure
    row["ended"] = "dressed" if row["dressed"] else "clean stop" if names_cause else "failed"
    row["detectable"] = row["start_s"] is not None and not (
        row["fault"] in NEVER_SEEN
        or (row["fault"] in SEEN_WITHOUT_CONTACT and row["start_s"] >= base["contact_free_until"])
    )
    row["detected_in_time"] = not row["detectable"] or (row["latency_ticks"] is not None and row["latency_ticks"] <= 5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--quick", action="store_true", help="one seed, the proposed method, no bounds")
    parser.add_argument("--safe-state", choices=("relax", "hold"), default="relax")
    parser.add_argument("--ride-through-ticks", type=int, default=None, help="default: the assistant's")
    args = parser.parse_args()
    settings = (args.safe_state, args.ride_through_ticks)
    methods, seeds = (METHODS[:1], SEEDS[:1]) if args.quick else (METHODS, SEEDS)
    parallel = Parallel(n_jobs=args.jobs)
    base_seeds = seeds if args.quick else BOUND_SEEDS
    pairs = sorted({(m, s) for m in methods for s in seeds} | {("proposed", s) for s in base_seeds})
    bases = dict(zip(pairs, parallel(delayed(baseline)(m, s) for m, s in pairs)))

    def start(method, seed, when):
        return bases[method, seed]["push_start"] + 0.1 if when == "during the push" else 1.0

    jobs = [(m, s, name, when, start(m, s, when)) for m in methods for s in seeds for name in FAULTS for when in WHEN]
    jobs += [(m, s, "camera drops every frame", "at initialisation", None) for m in methods for s in seeds]
    cells = parallel(delayed(cell)(*job, *settings) for job in jobs)
    for row in cells:
        judge(row, bases[row["method"], row["seed"]])
        print(
            f"{row['method']:>16} {row['seed']} {row['fault']:>24} {row['when']:>16}: {row['ended']:>10}, "
            f"latency {row['latency_ticks']} ticks, peak {row['peak_contact_n']:5.1f} N "
            f"({row['extra_peak_n']:+5.1f} N), logged {[f for _, f in row['faults']][:3]}"
            + (f"; {row['failure']}" if row["failure"] else "")
        )
    by_offset = {}
    if not args.quick:
        bound_jobs = [(name, when, s) for name in BOUND_OFFSETS for when in WHEN for s in BOUND_SEEDS]
        peaks = parallel(
            delayed(bound)(name, when, s, start("proposed", s, when), *settings) for name, when, s in bound_jobs
        )
        extra = {}
        for (name, when, s), peak in zip(bound_jobs, peaks):
            extra.setdefault(name, {}).setdefault(when, []).append(peak - bases["proposed", s]["peak_contact_n"])
        for name, by_when in extra.items():
            by_offset[name] = {w: [float(np.median(v)), float(np.max(v))] for w, v in by_when.items()}
            print(
                f"by size: {name:>16} over seeds {BOUND_SEEDS[0]}-{BOUND_SEEDS[-1]}: extra peak median / largest "
                + "; ".join(f"{w} {m:+.1f} / {x:+.1f} N" for w, (m, x) in by_offset[name].items())
            )
    quiet = parallel(delayed(fault_free)(sc, m, SEEDS[0]) for sc in DRESSING_SCENARIOS for m in ALL_METHODS)
    firings = int(sum(f for f, _, _ in quiet))
    largest = np.max([c for _, c, _ in quiet], axis=0)
    residual = np.max([r for _, _, r in quiet], axis=0)
    print(
        f"fault-free trials ({len(quiet)}): the watchdog fired {firings} times; largest torque change between "
        f"reads per joint {np.round(largest, 2).tolist()} N·m; largest smoothed model residual while no contact is "
        f"possible {np.round(residual, 2).tolist()} N·m"
    )
    detected = {}
    for row in cells:
        if row["start_s"] is not None:
            latest = detected.setdefault(row["fault"], None)
            if row["latency_ticks"] is not None:
                detected[row["fault"]] = max(latest or 0, row["latency_ticks"])
    figures = {
        "safe_state": args.safe_state,
        "ride_through_ticks": args.ride_through_ticks,
        "cells": cells,
        "worst_extra_peak_n": max(row["extra_peak_n"] for row in cells),
        "median_extra_during_push_n": float(np.median([r["extra_peak_n"] for r in cells if r["when"] == WHEN[0]])),
        "worst_peak_n": max(row["peak_contact_n"] for row in cells),
        "detected_within_ticks": detected,
        "over_iso_limit": sum(row["peak_contact_n"] > ISO_LIMIT_N for row in cells),
        "late_detections": sum(not row["detected_in_time"] for row in cells),
        "failed": sum(row["ended"] == "failed" for row in cells),
        "fault_free_firings": firings,
        "fault_free_largest_torque_change_nm": largest.tolist(),
        "fault_free_largest_offset_residual_nm": residual.tolist(),
        "extra_peak_by_offset_n": by_offset,
    }
    print(
        f"worst extra peak {figures['worst_extra_peak_n']:.1f} N (median during the push "
        f"{figures['median_extra_during_push_n']:.1f} N); worst peak {figures['worst_peak_n']:.1f} N; "
        f"above ISO/TS 15066 {figures['over_iso_limit']}; detected late {figures['late_detections']}; "
        f"failed without naming a fault {figures['failed']}; detected within (ticks) {detected}"
    )
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
