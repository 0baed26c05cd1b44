"""The V-D sweep (90 trials) under the trial defaults and two settings that bear on the steps result.

Section V-D's steps-above-4-N result is the one our simulation does not
reproduce. This runs the whole sweep three times, on every core, into a
temporary folder: with the trial defaults; with the jacket's give halved (the
soft ring's contact stiffness 150 N/m instead of 300 N/m); and with the user
holding the moved arm at 30 % of strength instead of 1 % (a user who keeps the
new posture rather than relaxing it). For each it prints how many trials dress
the arm, the median of both Fig 6 metrics per method and the four rank-sum
p-values. About a minute per setting on the 2-core machine. Last stdout line:
one JSON object, setting → figures.

    python benchmarks/vd_sensitivity.py
"""

import json
import tempfile
from dataclasses import replace
from pathlib import Path

from dressing.experiments.generalizability import run_sweep, sweep_figures
from dressing.experiments.trial import TrialConfig

BASE = TrialConfig()
SETTINGS = {
    "trial_defaults": BASE,
    "jacket_150_n_per_m": replace(BASE, sleeve=replace(BASE.sleeve, contact_stiffness=150.0)),
    "user_holds_at_30_percent": replace(BASE, holding_effort=0.3),
}


def main() -> None:
    figures = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, config in SETTINGS.items():
            sweep = sweep_figures(run_sweep(Path(folder) / name, config=config, progress=False))
            figures[name] = row = {key: value for key, value in sweep.items() if key != "failures"}
            print(f"{name:>24}: {row['success_trials']}/{row['trials']} dressed; steps medians "
                  + ", ".join(f"{m} {v:.0f}" for m, v in row["median_steps_above_4n"].items())
                  + f"; p steps vs no HP {row['p_steps_proposed_vs_no_high_priority']:.2g}, "
                  f"vs no update {row['p_steps_proposed_vs_no_online_update']:.2g}")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
