"""The movement-modeling evaluation of Section V-B (Figs 3 and 4) and the fitted scenario models.

Section V-B records one user's random arm motion under four conditions
(healthy 9,565 postures, elbow-limited 9,001, shoulder-limited 8,434,
elbow+shoulder-limited 8,403), projects all of them *together* into one 2-D
GP-LVM latent space (Fig 3) and estimates the density of each subset on that
space with a KDE (eq 6, Fig 4). The paper's two observations, which
:func:`run_modeling` measures:

1. each limited subset lies inside the healthy subset's part of the latent
   space (:attr:`ModelingResult.inside_healthy`), measured against how well
   the healthy recording contains itself: split in time, the fraction of
   each half inside the other half's support
   (:attr:`ModelingResult.healthy_split_half`), the figure a limited subset
   drawn from the healthy motion itself would reach;
2. the elbow+shoulder subset lies in the overlap of the elbow and the
   shoulder subsets (:attr:`ModelingResult.inside_elbow_and_shoulder`).

"Lies inside" is measured with :func:`dressing.latent_density.fraction_inside`:
the fraction of a subset's latent points inside the 99 % highest-density
region of the KDE of the other subset(s) (:data:`SUPPORT_MASS`). Why 99 %:
the support of a recording is where its user goes, and a KDE is positive
everywhere, so a level is needed; the 99 % region leaves out the 1 % of a
recording's own postures that lie where it is thinnest, i.e. the order of the
camera's outliers and the rare excursions, and keeps every region the user
visits regularly. The rule was fixed with the user model (before any of
these recordings existed), not chosen by the figures it gives.

The same module fits the user model of each dressing scenario of Section V-D
(:func:`fit_scenario_models`, ``dressing fit --all``) into
``data/models/<scenario>.npz``, which the trial runner loads.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dressing.latent_density import Bandwidth, fraction_inside
from dressing.postures import DATA_DIR, load_postures
from dressing.sim.human.recording import dataset_for
from dressing.sim.human.scenarios import DRESSING_SCENARIOS, MODELING_SCENARIOS
from dressing.user_model import LatentUserModel, UserModelConfig

if TYPE_CHECKING:  # matplotlib loads where the figures are drawn: a trial that reads a model does without it
    from matplotlib.figure import Figure

HEALTHY, ELBOW, SHOULDER, ELBOW_SHOULDER = MODELING_SCENARIOS
"""The four V-B subsets, by scenario name (``"user1-healthy"`` ...)."""

LIMITED = (ELBOW, SHOULDER, ELBOW_SHOULDER)
"""The three limited subsets."""

SUPPORT_MASS = 0.99
"""Probability mass of the highest-density region taken as a subset's support
(ours; see the module docstring for the reason)."""

QUICK_SAMPLES = 1500
"""Postures per subset in the ``quick`` run (a seeded random subsample)."""

QUICK_CONFIG = UserModelConfig(num_inducing=30, max_iters=100, project_iters=30, grid_side=50)
"""User-model parameters of the ``quick`` run: fewer inducing points, fewer
iterations and a coarser grid than :class:`UserModelConfig`'s defaults."""

MODEL_DIR = DATA_DIR / "models"
"""Where the fitted models of the dressing scenarios live (``data/models``)."""

FIGURE_NAMES = {"fig3": "fig3_latent_space", "fig4": "fig4_densities"}
"""File stems of the figures :func:`write_modeling_figures` writes."""


@dataclass(frozen=True)
class ModelingResult:
    """The outcome of the V-B experiment.

    Attributes
    ----------
    model : LatentUserModel
        One GP-LVM and latent grid fitted on all four subsets together.
    latent : dict of str to ndarray, shape (N_s, 2)
        Latent points of each subset, keyed by scenario name in
        :data:`~dressing.sim.human.MODELING_SCENARIOS` order; rows are the
        subset's postures in recording order.
    densities : dict of str to ndarray, shape (M,)
        Eq 6 of each subset's latent points on ``model.grid_latent_``, each
        normalised to [0, 1] (Fig 4).
    inside_healthy : dict of str to float
        For each limited subset, the fraction of its latent points inside the
        healthy subset's support, in [0, 1].
    inside_elbow_and_shoulder : float
        Fraction of the elbow+shoulder subset's latent points inside both the
        elbow and the shoulder subsets' supports, in [0, 1].
    healthy_split_half : float
        The healthy subset's containment of itself by the same rule: its
        first and second halves in time, the mean of the fraction of each
        inside the other's support (:func:`split_half_containment`).
    support_mass : float
        Mass of the highest-density regions used as supports.
    fit_seconds : float
        Wall time of the GP-LVM fit, s.
    quick : bool
        Whether this was the subsampled ``quick`` run.
    """

    model: LatentUserModel
    latent: dict[str, np.ndarray]
    densities: dict[str, np.ndarray]
    inside_healthy: dict[str, float]
    inside_elbow_and_shoulder: float
    healthy_split_half: float
    support_mass: float
    fit_seconds: float
    quick: bool

    @property
    def containment_vs_baseline(self) -> dict[str, float]:
        """Each limited subset's :attr:`inside_healthy` over :attr:`healthy_split_half` (1: as contained
        as the healthy recording's own halves)."""
        return {name: value / self.healthy_split_half for name, value in self.inside_healthy.items()}

    @property
    def sizes(self) -> dict[str, int]:
        """Number of postures of each subset."""
        return {name: points.shape[0] for name, points in self.latent.items()}


def load_modeling_postures(
    data_dir: str | os.PathLike = DATA_DIR, samples: int | None = None, seed: int = 0
) -> dict[str, np.ndarray]:
    """The four V-B recordings' postures.

    Parameters
    ----------
    data_dir : str or path-like
        Folder holding the recordings of :data:`dressing.sim.human.recording.DATASETS`.
    samples : int, optional
        Keep only this many postures of each subset, drawn at random without
        replacement (kept in recording order); all of them by default.
    seed : int
        Seeds the subsample.

    Returns
    -------
    dict of str to ndarray, shape (N_s, 9)
        Postures ``[hand, elbow, shoulder]`` xyz, m, base frame, keyed by
        scenario name in :data:`~dressing.sim.human.MODELING_SCENARIOS` order.
    """
    rng = np.random.default_rng(seed)
    postures = {}
    for name in MODELING_SCENARIOS:
        Y = load_postures(Path(data_dir) / dataset_for(name).filename).postures
        if samples is not None and samples < Y.shape[0]:
            Y = Y[np.sort(rng.choice(Y.shape[0], samples, replace=False))]
        postures[name] = Y
    return postures


def containment(
    latent: Mapping[str, np.ndarray], mass: float = SUPPORT_MASS, bandwidth: Bandwidth = "scott"
) -> tuple[dict[str, float], float]:
    """The two containment figures of Section V-B in one latent space.

    Parameters
    ----------
    latent : mapping of str to ndarray, shape (N_s, 2)
        Latent points of each of :data:`~dressing.sim.human.MODELING_SCENARIOS`
        (other keys are ignored).
    mass : float
        Mass of the highest-density region taken as a support, in (0, 1).
    bandwidth : {"scott", "silverman"} or float
        KDE bandwidth rule (:func:`dressing.latent_density.latent_density`).

    Returns
    -------
    inside_healthy : dict of str to float
        For each limited subset, the fraction of its points inside the healthy
        support.
    inside_elbow_and_shoulder : float
        The fraction of the elbow+shoulder points inside both the elbow and
        the shoulder supports.
    """
    missing = [name for name in MODELING_SCENARIOS if name not in latent]
    if missing:
        raise ValueError(f"latent lacks the subsets {missing}")
    inside_healthy = {name: fraction_inside(latent[name], [latent[HEALTHY]], mass, bandwidth) for name in LIMITED}
    both = fraction_inside(latent[ELBOW_SHOULDER], [latent[ELBOW], latent[SHOULDER]], mass, bandwidth)
    return inside_healthy, both


def split_half_containment(points: np.ndarray, mass: float = SUPPORT_MASS, bandwidth: Bandwidth = "scott") -> float:
    """How well a recording contains itself: the mean over its two halves in time of the fraction of one inside
    the other's support (:func:`dressing.latent_density.fraction_inside`).

    Parameters
    ----------
    points : ndarray, shape (N, 2)
        Latent points in recording order, N ≥ 4.
    mass, bandwidth
        As for :func:`containment`.
    """
    points = np.asarray(points, float)
    if points.ndim != 2 or points.shape[0] < 4:
        raise ValueError(f"points must be (N, 2) with N >= 4, got shape {points.shape}")
    first, second = points[: points.shape[0] // 2], points[points.shape[0] // 2 :]
    return 0.5 * (fraction_inside(second, [first], mass, bandwidth) + fraction_inside(first, [second], mass, bandwidth))


def run_modeling(
    data_dir: str | os.PathLike = DATA_DIR,
    config: UserModelConfig | None = None,
    seed: int = 0,
    quick: bool = False,
    support_mass: float = SUPPORT_MASS,
) -> ModelingResult:
    """Run the V-B experiment: one latent space for the four subsets, their densities and containment.

    Parameters
    ----------
    data_dir : str or path-like
        Folder holding the V-B recordings.
    config : UserModelConfig, optional
        User-model parameters; by default :class:`UserModelConfig` (or
        :data:`QUICK_CONFIG` when ``quick``). Its seed is replaced by ``seed``.
    seed : int
        Seeds the subsample (``quick``) and the fit.
    quick : bool
        Fit :data:`QUICK_SAMPLES` postures of each subset (for tests and CI;
        a few seconds) instead of all 35,403.
    support_mass : float
        Mass of the highest-density regions taken as supports.

    Returns
    -------
    ModelingResult
    """
    if config is None:
        config = QUICK_CONFIG if quick else UserModelConfig()
    postures = load_modeling_postures(data_dir, QUICK_SAMPLES if quick else None, seed)
    model = LatentUserModel(dataclasses.replace(config, seed=seed))
    start = time.perf_counter()
    model.fit(np.vstack(list(postures.values())))
    fit_seconds = time.perf_counter() - start
    bounds = np.cumsum([0] + [Y.shape[0] for Y in postures.values()])
    latent = {name: model.latent_[bounds[i] : bounds[i + 1]] for i, name in enumerate(postures)}
    densities = {name: model.density(points) for name, points in latent.items()}
    inside_healthy, both = containment(latent, support_mass, model.config.bandwidth)
    baseline = split_half_containment(latent[HEALTHY], support_mass, model.config.bandwidth)
    return ModelingResult(
        model=model,
        latent=latent,
        densities=densities,
        inside_healthy=inside_healthy,
        inside_elbow_and_shoulder=both,
        healthy_split_half=baseline,
        support_mass=support_mass,
        fit_seconds=fit_seconds,
        quick=quick,
    )


def modeling_figures(result: ModelingResult) -> dict[str, Figure]:
    """Figs 3 and 4 of a V-B result.

    Returns
    -------
    dict of str to Figure
        ``"fig3"``: the latent points of the four subsets in one latent space;
        ``"fig4"``: the four subsets' densities on the shared grid.
    """
    from dressing.plots import figure_3_latent_space, figure_4_densities

    return {
        "fig3": figure_3_latent_space(result.latent),
        "fig4": figure_4_densities(result.model.grid_latent_, result.densities),
    }


def write_modeling_figures(result: ModelingResult, folder: str | os.PathLike) -> tuple[list[Path], dict[str, Figure]]:
    """Write Figs 3 and 4 as PNG (150 dpi) and PDF into ``folder`` (created if needed).

    Parameters
    ----------
    result : ModelingResult
    folder : str or path-like

    Returns
    -------
    paths : list of Path
        ``fig3_latent_space.png``, ``.pdf``, ``fig4_densities.png``, ``.pdf``.
    figures : dict of str to Figure
        As :func:`modeling_figures`.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    figures = modeling_figures(result)
    from dressing.plots import save_figure

    paths = [path for key, figure in figures.items() for path in save_figure(figure, folder, FIGURE_NAMES[key])]
    return paths, figures


# ------------------------------------------------------- scenario models (V-D)
def model_path(scenario: str, folder: str | os.PathLike = MODEL_DIR) -> Path:
    """The fitted model file of ``scenario`` in ``folder``: ``<folder>/<scenario>.npz``."""
    return Path(folder) / f"{scenario}.npz"


def scenario_model(scenario: str) -> LatentUserModel:
    """The fitted model of ``scenario`` in ``data/models``, read once per process while its file stays the same.

    The model is shared by the process's trials, which only read it.
    """
    path = model_path(scenario)
    stat = path.stat()
    return _read_model(path, stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=16)
def _read_model(path: Path, modified_ns: int, size: int) -> LatentUserModel:
    """:meth:`LatentUserModel.load` of ``path`` as it was when modified at ``modified_ns`` with ``size`` bytes."""
    return LatentUserModel.load(path)


def fit_scenario_models(
    folder: str | os.PathLike = MODEL_DIR,
    scenarios: Iterable[str] = DRESSING_SCENARIOS,
    data_dir: str | os.PathLike = DATA_DIR,
    config: UserModelConfig | None = None,
    progress: bool = False,
) -> list[Path]:
    """Fit and save the user model of each dressing scenario (the library side of ``dressing fit --all``).

    Each scenario's model is a :class:`LatentUserModel` fitted on its own
    recording, ``<data_dir>/<scenario>.npz`` (:func:`dressing.sim.human.recording.dataset_for`),
    and written to :func:`model_path`.

    Parameters
    ----------
    folder : str or path-like
        Output folder, created if needed (default ``data/models``).
    scenarios : iterable of str
        Scenario names (default: the six of Section V-D,
        :data:`~dressing.sim.human.DRESSING_SCENARIOS`).
    data_dir : str or path-like
        Folder holding the recordings.
    config : UserModelConfig, optional
        Defaults to ``UserModelConfig()`` (seed 0): the same command gives the
        same models.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    list of Path
        The files written, in ``scenarios`` order.
    """
    from tqdm import tqdm

    config = UserModelConfig() if config is None else config
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for scenario in tqdm(list(scenarios), desc="fitting", disable=not progress):
        recording = load_postures(Path(data_dir) / dataset_for(scenario).filename)
        model = LatentUserModel(config).fit(recording.postures)
        path = model_path(scenario, folder)
        model.save(path)
        written.append(path)
    return written
