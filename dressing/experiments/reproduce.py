"""``dressing reproduce``: regenerate the paper's figures and statistics (Section V).

From scratch, in order: a snapshot of the simulated Baxter; V-B movement
modelling (Figs 3 and 4, the subset-containment figures); V-C hierarchical
control (Fig 5); V-D generalizability (150 trials: the paper's 90 and 30 of
each of ours, ``tracking`` and ``min_risk``; Fig 6, the rank-sum tests), a sweep like any other
(:func:`dressing.experiments.generalizability.vd_spec`,
:func:`dressing.experiments.sweep.run_sweep`); Fig 7 from one V-D trial.
Every trial is computed; ``resume=True`` keeps the V-D summaries an
interrupted run left in ``trials/``. Writes every figure (PNG and PDF), the
V-D sweep's per-trial summaries (``trials/``) and table (``table.parquet``,
``table.csv``), ``results.json`` (every metric and p-value, and how many
trials were computed and resumed) and ``results.md``, a table of our figures
next to the paper's. The same run
on the same machine writes the same bytes: no file records a date, a version
or a wall time (the command prints the wall time). :func:`compare_results`
sets a run's ``results.json`` against a reference run's, such as the
committed ``figures/``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import matplotlib.pyplot as plt
import numpy as np

from dressing.atomic import atomic_write
from dressing.experiments.generalizability import TRIALS_PER_METHOD, sweep_figures, vd_spec
from dressing.experiments.hierarchical_control import (
    PERTURBATION,
    run_control_experiment,
    summarise,
)
from dressing.experiments.modeling import run_modeling, write_modeling_figures
from dressing.experiments.snapshots import fig7_frames, figure_7_strip
from dressing.experiments.sweep import run_sweep
from dressing.experiments.sweep_folder import folder_lock
from dressing.experiments.sweep_spec import vd_seed
from dressing.methods import ALL_METHODS, METHODS, OURS
from dressing.plots import (
    FILE_METADATA,
    figure_5_control,
    figure_6_generalizability,
    figure_6_segments,
    save_figure,
)
from dressing.sim.baxter import Baxter
from dressing.sim.human.scenarios import DRESSING_SCENARIOS
from dressing.sim.scene import Scene


def baxter_scene_snapshot(out: Path, seconds: float = 2.0, speed: float = 0.3) -> Path:
    """Move both Baxter arms with velocity commands and save a snapshot.

    Both arms run the same joint-velocity pattern, mirrored, for ``seconds`` of
    simulated time, then the "front" camera renders the scene.

    Parameters
    ----------
    out : Path
        Folder to write ``baxter_scene.png`` into.
    seconds : float
        Simulated time, s.
    speed : float
        Joint speed of the pattern, rad/s.

    Returns
    -------
    Path
        The PNG written.
    """
    out.mkdir(parents=True, exist_ok=True)
    with Scene() as scene:
        baxter = Baxter(scene)
        pattern = speed * np.array([0.3, -0.5, 0.2, 0.8, 0.0, -0.6, 0.0])
        mirror = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
        baxter.command_velocities("right", pattern)
        baxter.command_velocities("left", pattern * mirror)
        scene.step(round(seconds / scene.time_step))
        image = scene.render("front", 800, 600)
    path = out / "baxter_scene.png"
    with atomic_write(path) as stream:
        plt.imsave(stream, image, format="png", metadata=FILE_METADATA["png"])
    return path


class TrialId(NamedTuple):
    """One trial: its scenario, method and seed."""

    scenario: str
    method: str
    seed: int


FIG7_TRIAL = TrialId("user1-elbow", "proposed", vd_seed("user1-elbow", "proposed", 0))
"""The V-D trial Fig 7 shows: the elbow-limited user (the paper's Fig 7 shows Fig 2a's user), proposed method."""

PAPER = {
    "fig3_inside_healthy": "each limited subspace inside the healthy one",
    "fig3_elbow_shoulder_in_intersection": "elbow+shoulder subspace in the overlap of elbow and shoulder",
    "fig5_peaks": "proposed smallest force, one peak; without high priority largest; without update two peaks",
    "success": "every one of the 90 trials dresses the arm",
    "p_mean_force_proposed_vs_no_high_priority": 4.5e-11,
    "p_mean_force_proposed_vs_no_online_update": 0.17,
    "p_steps_proposed_vs_no_high_priority": 3.7e-11,
    "p_steps_proposed_vs_no_online_update": 5.6e-5,
}
"""The paper's figures (Section V) that :func:`comparison_table` sets ours against."""


def reproduce(
    out: Path, jobs: int = -1, quick: bool = False, progress: bool = True, resume: bool = False
) -> tuple[list[Path], dict]:
    """Run every experiment of Section V; return the files written and the results.

    Parameters
    ----------
    out : Path
        Output folder.
    jobs : int
        joblib workers for the V-D sweep (-1: every core).
    quick : bool
        A small smoke version: V-B on a subsample, V-D with one trial per
        scenario and method (30 trials, the first of each of the full sweep's
        five).
    progress : bool
        Show the V-D progress bar.
    resume : bool
        Keep the V-D summaries in ``out/trials`` that an interrupted run of
        the same code and configuration wrote; compute the rest. By default
        every trial is computed.

    Raises
    ------
    SweepError
        If another run holds ``out`` (:func:`dressing.experiments.sweep_folder.folder_lock`, held for the whole run).
    """
    out = Path(out)
    with folder_lock(out):
        written = [baxter_scene_snapshot(out, seconds=1.0 if quick else 2.0)]

        modeling = run_modeling(quick=quick)
        paths, _ = write_modeling_figures(modeling, out)
        written += paths

        control = run_control_experiment()
        fig5 = summarise(control)
        written += save_figure(
            figure_5_control(
                control,
                peaks={m: row["peak_times_s"] for m, row in fig5.items()},
                labels={m: row["peak_context"] for m, row in fig5.items()},
            ),
            out,
            "fig5_control",
        )

        run = run_sweep(vd_spec(1 if quick else TRIALS_PER_METHOD), out, jobs=jobs, progress=progress, resume=resume)
        summaries = run.summaries
        written += [out / "table.parquet", out / "table.csv"]
        sweep = sweep_figures(summaries)
        written += save_figure(
            figure_6_generalizability(summaries, DRESSING_SCENARIOS, ALL_METHODS), out, "fig6_generalizability"
        )
        written += save_figure(figure_6_segments(summaries, ALL_METHODS), out, "fig6_segments")

        fig7_result, frames = fig7_frames(FIG7_TRIAL.scenario, FIG7_TRIAL.method, PERTURBATION, FIG7_TRIAL.seed)
        title = (
            f"{FIG7_TRIAL.scenario}, {FIG7_TRIAL.method}, seed {FIG7_TRIAL.seed}: "
            f"{'dressed' if fig7_result.success else fig7_result.failure}"
        )
        written += save_figure(figure_7_strip(frames, title), out, "fig7_snapshots")

        results = {
            "quick": quick,
            "trials_computed": run.computed,
            "trials_resumed": run.resumed,
            "fig3_inside_healthy": modeling.inside_healthy,
            "fig3_healthy_split_half": modeling.healthy_split_half,
            "fig3_containment_vs_baseline": modeling.containment_vs_baseline,
            "fig3_elbow_shoulder_in_intersection": modeling.inside_elbow_and_shoulder,
            "fig3_support_mass": modeling.support_mass,
            "fig3_subset_sizes": modeling.sizes,
            "fig5_peaks": {method: row["force_peaks"] for method, row in fig5.items()},
            "fig5": fig5,
            **sweep,
            "fig7_trial": {
                "scenario": FIG7_TRIAL.scenario,
                "method": FIG7_TRIAL.method,
                "seed": FIG7_TRIAL.seed,
                "success": bool(fig7_result.success),
                "moments_s": {frame.label: frame.time for frame in frames},
            },
        }
        path, table = out / "results.json", out / "results.md"
        with atomic_write(path) as stream:
            stream.write((json.dumps(results, indent=2) + "\n").encode())
        with atomic_write(table) as stream:
            stream.write(comparison_table(results).encode())
        written += [path, table]
        return written, results


def _p(value: float) -> str:
    return f"{value:.2g}"


def comparison_table(results: dict) -> str:
    """A Markdown table of our figures next to the paper's (:data:`PAPER`)."""
    inside = ", ".join(f"{k} {100 * v:.1f} %" for k, v in results["fig3_inside_healthy"].items())
    fig5 = results["fig5"]
    peaks = ", ".join(f"{m} {results['fig5_peaks'][m]}" for m in METHODS)
    peak_force = ", ".join(f"{m} {fig5[m]['peak_force_n']:.1f} N" for m in METHODS)
    accumulated = ", ".join(f"{m} {fig5[m]['accumulated_force_ns']:.1f} N·s" for m in METHODS)
    medians_f = ", ".join(f"{m} {v:.1f} N" for m, v in results["median_mean_force_n"].items())
    medians_s = ", ".join(f"{m} {v:.0f}" for m, v in results["median_steps_above_4n"].items())
    segments = "; ".join(
        f"{m} " + " / ".join(f"{v:.0f}" for v in results["steps_above_4n_by_segment"][m].values())
        for m in results["steps_above_4n_by_segment"]
    )
    forearm_ends = ", ".join(f"{m} {e['reached']} / {e['stalled']}" for m, e in results["forearm_ends"].items())
    retargets = ", ".join(
        f"{m} {100 * v:.1f} cm ({results['retargets'][m]} re-targets)"
        for m, v in results["retarget_error_m"].items()
        if v is not None
    )
    rows = [
        ("V-B Fig 3: limited subsets inside the healthy support", PAPER["fig3_inside_healthy"], inside),
        (
            "V-B Fig 3: the same, over the healthy recording's own split-half containment "
            + f"({100 * results['fig3_healthy_split_half']:.1f} %)",
            PAPER["fig3_inside_healthy"],
            ", ".join(f"{k} {v:.2f}" for k, v in results["fig3_containment_vs_baseline"].items()),
        ),
        (
            "V-B Fig 3: elbow+shoulder in the elbow ∩ shoulder support",
            PAPER["fig3_elbow_shoulder_in_intersection"],
            f"{100 * results['fig3_elbow_shoulder_in_intersection']:.1f} %",
        ),
        ("V-C Fig 5: force peaks (collisions above 4 N)", PAPER["fig5_peaks"], peaks),
        ("V-C Fig 5: peak force", "not given", peak_force),
        ("V-C Fig 5: accumulated force", "proposed smallest, without high priority largest", accumulated),
        (
            "V-D: trials that dress the arm",
            PAPER["success"],
            ", ".join(f"{m} {results['dressed'][m]} of {results['trials_by_method'][m]}" for m in METHODS),
        ),
        ("V-D Fig 6: median mean force above 4 N", "not given", medians_f),
        ("V-D Fig 6: median time steps above 4 N", "not given", medians_s),
        ("V-D: median re-target error (waypoint to the true joint)", "not given", retargets),
        (
            "V-D Fig 6, where the steps above 4 N come from: median per segment (before the move, the move and "
            "the push, the approach after the re-target, the upper arm)",
            "not given",
            segments,
        ),
        (
            "V-D: how the forearm approach ended under the push (reached its waypoint / stalled)",
            "not given",
            forearm_ends,
        ),
    ]
    believed = ", ".join(
        f"{m} {100 * results['tracking_error_m'][m]['elbow']:.1f} cm"
        for m in ALL_METHODS
        if results["tracking_error_m"].get(m, {}).get("elbow") is not None
    )
    for ours in (m for m in OURS if m in results["dressed"]):
        rows += [
            (
                f"Beyond the paper, {ours} (ours): trials that dress the arm",
                "(future work in the paper)" if ours == "tracking" else "",
                f"{results['dressed'][ours]} of {results['trials_by_method'][ours]}",
            ),
            (
                f"Beyond the paper, {ours} (ours): medians, mean force above 4 N and steps above 4 N",
                "",
                f"{results['median_mean_force_n'][ours]:.1f} N, {results['median_steps_above_4n'][ours]:.0f}",
            ),
            (
                f"Beyond the paper, rank-sum p, {ours} vs proposed: mean force, steps",
                "",
                f"p = {_p(results[f'p_mean_force_{ours}_vs_proposed'])}, "
                f"p = {_p(results[f'p_steps_{ours}_vs_proposed'])}",
            ),
        ]
    if believed:
        rows.append(("Beyond the paper: believed against true elbow over the trial (median)", "", believed))
    for key, label in (
        ("p_mean_force_proposed_vs_no_high_priority", "mean force, proposed vs without high priority"),
        ("p_mean_force_proposed_vs_no_online_update", "mean force, proposed vs without update"),
        ("p_steps_proposed_vs_no_high_priority", "steps above 4 N, proposed vs without high priority"),
        ("p_steps_proposed_vs_no_online_update", "steps above 4 N, proposed vs without update"),
    ):
        rows.append((f"V-D rank-sum p: {label}", f"p = {_p(PAPER[key])}", f"p = {_p(results[key])}"))
    lines = ["| figure | paper | ours |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    run = "quick smoke run" if results["quick"] else "full run"
    lines += [
        "",
        (
            f"`dressing reproduce` ({run}): {results['trials_computed']} V-D trials computed, "
            f"{results['trials_resumed']} resumed from an interrupted run."
        ),
    ]
    return "\n".join(lines) + "\n"


REFERENCE = Path(__file__).resolve().parents[2] / "figures" / "results.json"
"""The committed reference run's results (``figures/results.json`` of the repository)."""


@dataclass(frozen=True)
class Check:
    """One figure of a run set against the reference run's: ``held`` if within ``tolerance``."""

    figure: str
    reference: str
    run: str
    tolerance: str
    held: bool


def _within(a: float, b: float, absolute: float = 0.0, relative: float = 0.0) -> bool:
    return abs(a - b) <= absolute + relative * abs(b)


def compare_results(run: dict, reference: dict) -> list[Check]:
    """Set a run's ``results.json`` against a reference run's, figure by figure.

    The tolerances are what rounding explains across machines
    (``docs/differences.md``, "Across machines"): OpenBLAS picks its kernels by CPU, and the
    contacts amplify the difference. Measured between two machines on the
    same code: Fig 3 containments within 3.3 points, the V-C peak within
    0.02 %, single V-D trials apart, the rank-sum conclusions the same. So:
    Fig 3 figures within 5 points (ratios within 0.05); the V-C figures
    within 10 % and the same number of force peaks; the V-D trials dressed
    within 3 of 90; the V-D medians within 20 %; each p-value on the same
    side of 0.05.

    Parameters
    ----------
    run, reference : dict
        Two ``results.json`` contents of :func:`reproduce`.

    Returns
    -------
    list of Check
    """
    checks = []

    def add(figure, ref, new, held, tolerance, fmt="{:.3g}"):
        checks.append(Check(figure, fmt.format(ref), fmt.format(new), tolerance, bool(held)))

    for name, value in reference["fig3_inside_healthy"].items():
        add(
            f"Fig 3: {name} inside healthy",
            value,
            run["fig3_inside_healthy"][name],
            _within(run["fig3_inside_healthy"][name], value, 0.05),
            "± 0.05",
        )
    for name, value in reference["fig3_containment_vs_baseline"].items():
        add(
            f"Fig 3: {name} over the healthy split-half",
            value,
            run["fig3_containment_vs_baseline"][name],
            _within(run["fig3_containment_vs_baseline"][name], value, 0.05),
            "± 0.05",
        )
    add(
        "Fig 3: elbow+shoulder in elbow ∩ shoulder",
        reference["fig3_elbow_shoulder_in_intersection"],
        run["fig3_elbow_shoulder_in_intersection"],
        _within(run["fig3_elbow_shoulder_in_intersection"], reference["fig3_elbow_shoulder_in_intersection"], 0.05),
        "± 0.05",
    )
    for method, row in reference["fig5"].items():
        new = run["fig5"][method]
        add(
            f"Fig 5: {method} force peaks",
            row["force_peaks"],
            new["force_peaks"],
            row["force_peaks"] == new["force_peaks"],
            "equal",
            "{}",
        )
        for key, unit in (("peak_force_n", "N"), ("accumulated_force_ns", "N·s")):
            add(
                f"Fig 5: {method} {key.rsplit('_', 1)[0].replace('_', ' ')} ({unit})",
                row[key],
                new[key],
                _within(new[key], row[key], relative=0.10),
                "± 10 %",
            )
    add(
        "V-D: trials dressed",
        reference["success_trials"],
        run["success_trials"],
        abs(run["success_trials"] - reference["success_trials"]) <= 3,
        "± 3",
        "{}",
    )
    for key in ("median_mean_force_n", "median_steps_above_4n", "retarget_error_m"):
        for method, value in reference[key].items():
            new = run[key].get(method)
            if value is None or new is None:
                add(f"V-D: {key} {method}", str(value), str(new), value is None and new is None, "both none", "{}")
            else:
                add(f"V-D: {key} {method}", value, new, _within(new, value, relative=0.20), "± 20 %")
    for key in sorted(k for k in reference if k.startswith("p_")):
        add(f"V-D: {key}", reference[key], run[key], (reference[key] < 0.05) == (run[key] < 0.05), "same side of 0.05")
    return checks


def comparison_markdown(checks: list[Check], run_kind: str, reference_kind: str) -> str:
    """The checks of :func:`compare_results` as a Markdown table, with a count of what held."""
    lines = [
        f"This run ({run_kind}) against the reference ({reference_kind}):",
        "",
        "| figure | reference | this run | tolerance | held |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {c.figure} | {c.reference} | {c.run} | {c.tolerance} | {'yes' if c.held else '**no**'} |" for c in checks
    ]
    lines += ["", f"{sum(c.held for c in checks)} of {len(checks)} held."]
    if run_kind != reference_kind:
        lines.append(
            "A quick run and a full run differ by design (subsampled V-B, one V-D trial per scenario and method): "
            "only the V-C figures are comparable."
        )
    return "\n".join(lines) + "\n"
