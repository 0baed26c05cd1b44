"""``dressing reproduce --quick``: every figure and every key of results.json (issue 9)."""

import json

import pytest

from dressing.cli import main

KEYS = ("success_trials", "success_dressed", "p_mean_force_proposed_vs_no_high_priority",
        "p_mean_force_proposed_vs_no_online_update", "p_steps_proposed_vs_no_high_priority",
        "p_steps_proposed_vs_no_online_update", "median_mean_force_n", "median_steps_above_4n", "fig5_peaks",
        "fig3_inside_healthy", "fig3_elbow_shoulder_in_intersection", "wall_seconds")
FIGURES = ("baxter_scene.png", "fig3_latent_space", "fig4_densities", "fig5_control", "fig6_generalizability",
           "fig7_snapshots")


def test_quick_reproduce_writes_every_figure_and_statistic(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--quick", "--jobs", "2"]) == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert all(key in results for key in KEYS)
    assert results["quick"] and results["trials"] == 18 and len(list((tmp_path / "trials").glob("*.json"))) == 18
    assert 0 <= results["success_trials"] <= 18
    assert results["success_dressed"] == (results["success_trials"] == 18)
    assert all(0.0 <= results[k] <= 1.0 for k in KEYS if k.startswith("p_"))
    assert set(results["fig5_peaks"]) == {"proposed", "no_high_priority", "no_online_update"}
    for name in FIGURES:
        paths = [tmp_path / name] if name.endswith(".png") else [tmp_path / f"{name}.{ext}" for ext in ("png", "pdf")]
        for path in paths:
            assert path.stat().st_size > 1000, path
    table = (tmp_path / "results.md").read_text()
    assert table.count("\n|") >= 12 and "p = 4.5e-11" in table
    out = capsys.readouterr().out
    assert "results.md" in out and "| figure | paper | ours |" in out


def test_reproduce_refuses_a_bad_number_of_jobs(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "--jobs", "0"])
    assert stop.value.code == 2 and "--jobs must be" in capsys.readouterr().err
