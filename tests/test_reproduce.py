"""``dressing reproduce``: it recomputes, writes the same bytes twice, compares with a reference (issues 9, 18)."""

import fcntl
import json
import os
from pathlib import Path

import pytest

from dressing.cli import main
from dressing.experiments.reproduce import REFERENCE, compare_results, comparison_markdown
from dressing.experiments.sweep_folder import LOCK, folder_lock
from dressing.methods import ALL_METHODS

KEYS = (
    "success_trials",
    "success_dressed",
    "p_mean_force_proposed_vs_no_high_priority",
    "p_mean_force_proposed_vs_no_online_update",
    "p_steps_proposed_vs_no_high_priority",
    "p_steps_proposed_vs_no_online_update",
    "median_mean_force_n",
    "median_steps_above_4n",
    "fig5_peaks",
    "fig3_inside_healthy",
    "fig3_elbow_shoulder_in_intersection",
    "fig3_containment_vs_baseline",
    "retarget_error_m",
    "trials_computed",
    "trials_resumed",
)
FIGURES = (
    "baxter_scene.png",
    "fig3_latent_space",
    "fig4_densities",
    "fig5_control",
    "fig6_generalizability",
    "fig7_snapshots",
)


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """``dressing reproduce --quick`` twice, into two folders; the second compared with the first."""
    first, second = tmp_path_factory.mktemp("first"), tmp_path_factory.mktemp("second")
    assert main(["reproduce", "--out", str(first), "--quick", "--jobs", "2"]) == 0
    assert (
        main(["reproduce", "--out", str(second), "--quick", "--jobs", "2", "--compare", str(first / "results.json")])
        == 0
    )
    return first, second


def test_quick_reproduce_computes_every_trial_and_writes_every_figure_and_statistic(two_runs):
    out = two_runs[0]
    results = json.loads((out / "results.json").read_text())
    assert all(key in results for key in KEYS)
    assert results["quick"] and results["trials"] == 30 and len(list((out / "trials").glob("*.json"))) == 30
    assert results["trials_computed"] == 30 and results["trials_resumed"] == 0  # the paper's 18, and 6 of each of ours
    assert results["trials_by_method"] == dict.fromkeys(ALL_METHODS, 6)
    yielding = [m for m in ALL_METHODS if m != "no_high_priority"]
    assert all(results["dressed"][m] == 6 for m in yielding), results["failures"]  # every yielding trial dresses
    assert results["success_dressed"] == (results["success_trials"] == 30)
    # 6 trials a method: position control presses harder in every scenario (the smallest p six against six give)
    assert results["p_mean_force_proposed_vs_no_high_priority"] < 0.01
    assert set(results["fig5_peaks"]) == {"proposed", "no_high_priority", "no_online_update"}
    ratios, baseline = results["fig3_containment_vs_baseline"], results["fig3_healthy_split_half"]
    assert 0.0 < baseline <= 1.0
    assert all(ratios[k] == pytest.approx(v / baseline) for k, v in results["fig3_inside_healthy"].items())
    for name in FIGURES:
        paths = [out / name] if name.endswith(".png") else [out / f"{name}.{ext}" for ext in ("png", "pdf")]
        for path in paths:
            assert path.stat().st_size > 1000, path
    table = (out / "results.md").read_text()
    fig5 = results["fig5"]
    assert all(f"{m} {fig5[m]['peak_force_n']:.1f} N" in table for m in fig5)  # this run's figures, not a template


def test_the_same_run_writes_the_same_bytes(two_runs):
    first, second = two_runs
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert len(files) >= 30
    different = [str(p) for p in files if (first / p).read_bytes() != (second / p).read_bytes()]
    assert different == []
    assert sorted(p.relative_to(second) for p in second.rglob("*") if p.is_file()) == sorted(
        [*files, Path("comparison.md")]
    )


def test_the_quick_run_s_v_c_trials_are_the_committed_full_run_s(two_runs):
    """Quick and full runs share the V-C trials (seed 0): against the committed reference, every Fig 5 check holds."""
    results = json.loads((two_runs[0] / "results.json").read_text())
    reference = json.loads(REFERENCE.read_text())
    fig5 = [c for c in compare_results(results, reference) if c.figure.startswith("Fig 5")]
    assert len(fig5) == 9 and all(c.held for c in fig5), [c for c in fig5 if not c.held]


def test_the_comparison_flags_a_changed_conclusion(two_runs):
    results = json.loads((two_runs[0] / "results.json").read_text())
    moved = json.loads(json.dumps(results))
    key = "p_mean_force_proposed_vs_no_high_priority"
    moved[key] = 0.5 if results[key] < 0.05 else 0.001
    moved["fig5"]["proposed"]["peak_force_n"] *= 1.2
    failed = {c.figure for c in compare_results(moved, results) if not c.held}
    assert failed == {f"V-D: {key}", "Fig 5: proposed peak force (N)"}
    assert comparison_markdown(compare_results(moved, results), "quick run", "full run").count("**no**") == 2


def test_reproduce_refuses_a_bad_number_of_jobs(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "--jobs", "0"])
    assert stop.value.code == 2 and "--jobs must be" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["record", "--user", "user1", "--scenario", "elbow", "--samples", "50", "--seed", "1", "-o", "/proc/x.npz"],
        ["reproduce", "--quick", "--out", "/proc/dressing-figures"],
    ],
)
def test_an_unwritable_output_is_one_line_naming_it_and_exit_status_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and argv[-1] in err and "Traceback" not in err


def test_a_folder_another_process_holds_is_refused_in_one_line_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "figures"
    out.mkdir()
    descriptor = os.open(out / LOCK, os.O_RDWR | os.O_CREAT)
    fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
    try:
        assert main(["reproduce", "--quick", "--out", str(out)]) == 2
    finally:
        os.close(descriptor)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{out} is in use by another sweep" in err
    assert sorted(p.name for p in out.iterdir()) == [LOCK]


def test_reproduce_s_own_sweep_takes_the_folder_it_holds(tmp_path):
    with folder_lock(tmp_path), folder_lock(tmp_path):
        assert (tmp_path / LOCK).read_text().startswith(f"pid {os.getpid()}")
    assert (tmp_path / LOCK).read_text() == ""
