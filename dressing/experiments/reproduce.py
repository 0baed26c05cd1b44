"""``dressing reproduce``: regenerate the paper's figures and statistics.

Runs what exists so far and names what does not: see :data:`NOT_YET_IMPLEMENTED`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from dressing.sim.baxter import Baxter
from dressing.sim.scene import Scene

NOT_YET_IMPLEMENTED = (
    "Fig 3/4: GP-LVM latent space and KDE densities of the V-B recordings",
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


def reproduce(out: Path, jobs: int = -1, quick: bool = False) -> tuple[list[Path], tuple[str, ...]]:
    """Run every experiment that exists; return the files written and what is missing."""
    written = [baxter_scene_snapshot(Path(out), seconds=1.0 if quick else 2.0)]
    return written, NOT_YET_IMPLEMENTED
