"""The test session: headless matplotlib, Hypothesis's database in a temporary folder, each notebook run once,
and the V-C trial the fault tests compare against (``vc_trial``, ``with_fault``).

``pytest`` runs every notebook of ``notebooks/`` with nbmake. The documentation build runs them too
(MyST-NB executes each chapter, and a failing cell fails the build); CI builds the site first, then
sets ``DRESSING_NOTEBOOKS_EXECUTED=docs``. Then a notebook whose executed copy in
``docs/_build/jupyter_execute/chapters/`` holds exactly its current code (the build's two hidden cells
aside) is not executed a second time: its nbmake item is deselected, and ``tests/test_docs.py`` checks
that executed copy's pages and outputs. Without the variable every notebook runs under nbmake.
"""

import functools
import json
import os
import tempfile
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", tempfile.mkdtemp(prefix="hypothesis-"))

import numpy as np
import pytest

from dressing.experiments.faults import FaultyRobot
from dressing.experiments.trial import run_trial

EXECUTED_BY_THE_DOCS = Path(__file__).resolve().parents[1] / "docs" / "_build" / "jupyter_execute" / "chapters"


def _code(notebook: dict) -> list[str]:
    return ["".join(cell["source"]) for cell in notebook["cells"] if cell["cell_type"] == "code"]


def executed_by_the_docs(notebook: Path) -> bool:
    """Whether the documentation build executed ``notebook`` as it is now (its code, the hidden cells aside)."""
    executed = EXECUTED_BY_THE_DOCS / notebook.name
    if not executed.is_file():
        return False
    source = json.loads(notebook.read_text(encoding="utf-8"))
    return _code(json.loads(executed.read_text(encoding="utf-8")))[1:-1] == _code(source)


def pytest_collection_modifyitems(config, items):
    if os.environ.get("DRESSING_NOTEBOOKS_EXECUTED") != "docs":
        return
    again, done = [], []
    for item in items:
        path = Path(str(item.fspath))
        (done if path.suffix == ".ipynb" and executed_by_the_docs(path) else again).append(item)
    if done:
        config.hook.pytest_deselected(items=done)
        items[:] = again


@pytest.fixture(scope="session")
def vc_trial():
    """The fault-free V-C trial (proposed, seed 0), its peak true contact force (N) and when its push starts (s)."""
    base = run_trial("user1-shoulder", "proposed", "move_to_fixed", 0)
    move = next(e["time"] for e in base.events if e["kind"] == "perturbation")
    push = next(e["time"] for e in base.events if e["kind"] == "push_start" and e["time"] >= move)
    return base, np.linalg.norm(base.contact_force, axis=1).max(), push


@pytest.fixture(scope="session")
def with_fault():
    """``with_fault(fault)``: the V-C trial of ``vc_trial`` with ``fault`` injected into the dressing arm.

    Each fault's trial runs once per session (trials are deterministic; two tests ask for the same spike).
    """

    @functools.cache
    def run(fault):
        return run_trial(
            "user1-shoulder", "proposed", "move_to_fixed", 0, robot_wrapper=lambda robot: FaultyRobot(robot, fault)
        )

    return run
