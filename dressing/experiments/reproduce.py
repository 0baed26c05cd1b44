"""``dressing reproduce``: regenerate the paper's figures and statistics.

Runs what exists so far and names what does not (:data:`NOT_YET_IMPLEMENTED`):
the Section V-B movement modelling (Figs 3 and 4 with the subset-containment
figures) and a snapshot of the simulated Baxter. Writes the figures (PNG and
PDF) and ``results.json`` into the output folder.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from dressing.experiments.modeling import run_modeling, write_modeling_figures
from dressing.sim.baxter import Baxter
from dressing.sim.scene import Scene

NOT_YET_IMPLEMENTED = (
    "Fig 5: V-C hierarchical-control experiment (three methods)",
    "Fig 6 and rank-sum tests: V-D generalizability sweep (90 trials)",
    "Fig 7: snapshot strip of one dressing trial",
)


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
        scene.step(int(round(seconds / scene.time_step)))
        image = scene.render("front", 800, 600)
    path = out / "baxter_scene.png"
    plt.imsave(path, image)
    return path


def reproduce(out: Path, quick: bool = False) -> tuple[list[Path], tuple[str, ...]]:
    """Run every experiment that exists; return the files written and what is missing.

    Parameters
    ----------
    out : Path
        Output folder.
    quick : bool
        A small smoke version (subsampled V-B fit, shorter snapshot motion).
    """
    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [baxter_scene_snapshot(out, seconds=1.0 if quick else 2.0)]
    modeling = run_modeling(quick=quick)
    paths, _ = write_modeling_figures(modeling, out)
    written += paths
    results = {
        "quick": quick,
        "fig3_inside_healthy": modeling.inside_healthy,
        "fig3_elbow_shoulder_in_intersection": modeling.inside_elbow_and_shoulder,
        "fig3_support_mass": modeling.support_mass,
        "fig3_subset_sizes": modeling.sizes,
        "fig3_fit_seconds": modeling.fit_seconds,
        "not_yet_implemented": list(NOT_YET_IMPLEMENTED),
        "wall_seconds": time.perf_counter() - start,
    }
    path = out / "results.json"
    path.write_text(json.dumps(results, indent=2) + "\n")
    written.append(path)
    return written, NOT_YET_IMPLEMENTED
