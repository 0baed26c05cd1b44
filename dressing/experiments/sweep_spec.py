"""A sweep's spec: which trials, over which grid (or sampled worlds) of :class:`TrialConfig` fields.

A spec is a TOML file::

    scenarios = ["user1-elbow", "user2-elbow"]     # of DRESSING_SCENARIOS
    methods = ["proposed", "no_online_update"]     # of ALL_METHODS
    perturbation = "move_to_fixed"                 # the sudden move (default), or "none"
    trials = 5                                     # the V-D seed rule, k = 0..4; or seeds = [0, 1, 2]

    [grid]                                         # every combination of these values
    user_impedance = ["relaxed", "moderate"]
    sleeve.tilt_stiffness = [0.033, 0.1, 0.3]      # any TrialConfig field by its dotted name
    "assistant.controller.damping" = [0.05]        # one value: a fixed setting, recorded in the table

    [sample]                                       # n worlds drawn at random (dressing.experiments.sweep_sample)
    n = 24
    seed = 7
    "robot.torque_noise_std" = { log_uniform = [0.2, 1.0] }

Each grid value is converted to the type the field is annotated with: a
number for a float, a list for a tuple, the name of a level or a stiffness
factor for ``user_impedance`` (:meth:`ArmImpedance.at_level`,
:meth:`ArmImpedance.at_factor`), an enumeration's value
for an enumeration (``assistant.safe_state = ["hold"]``). TOML has no null: a
field that may be None takes its other type. Every field of
:class:`TrialConfig` may be swept: the trial derives what depends on it (the
sleeve's offset moves the controller's task point too). A number must be
finite: ``inf`` and ``nan`` are refused.

With ``[sample]`` (:mod:`dressing.experiments.sweep_sample`), every world is
run with every grid cell: world 0 with each cell, then world 1, and so on;
a field is in one of the two tables, not both.

Seeds never depend on the grid: ``trials = N`` gives trial k (0 ≤ k < N ≤ 10)
of a scenario and method the V-D seed (:func:`vd_seed`), the seeds of
``dressing reproduce``; ``seeds = [...]`` (or ``{start = 0, count = 64}``)
runs every scenario and method with each listed seed, trial k with the k-th.
Adding a grid value, a world, a scenario or a method adds trials and changes
none of the others.

A bad spec raises :class:`SpecError`, one line naming what is wrong.
"""

from __future__ import annotations

import itertools
import tomllib
from dataclasses import dataclass
from pathlib import Path

from dressing.experiments.hierarchical_control import PERTURBATION
from dressing.experiments.sweep_fields import (
    SpecError,
    WrongType,
    convert,
    describe,
    did_you_mean,
    field_names,
    field_type,
    finite,
    is_group,
    is_int,
    recorded,
    toml_text,
    with_field,
)
from dressing.experiments.sweep_sample import MOVE, Sample, parse_sample
from dressing.experiments.trial import TrialConfig
from dressing.methods import ALL_METHODS
from dressing.sim.human.motion import PERTURBATIONS
from dressing.sim.human.scenarios import DRESSING_SCENARIOS

KEYS = ("scenarios", "methods", "perturbation", "trials", "seeds", "grid", "sample")
"""The keys a spec may hold."""

VD_TRIALS = 10
"""The most trials per scenario and method of the V-D seed rule (its k takes one decimal digit)."""


def vd_seed(scenario: str, method: str, k: int) -> int:
    """The V-D seed of trial k (0 ≤ k < :data:`VD_TRIALS`) of a scenario and method, distinct for each.

    10000 + 100 × the scenario's index in
    :data:`dressing.sim.human.scenarios.DRESSING_SCENARIOS` + 10 × the
    method's in :data:`dressing.methods.ALL_METHODS` + k: the seeds of
    ``dressing reproduce``.
    """
    return 10_000 + 100 * DRESSING_SCENARIOS.index(scenario) + 10 * ALL_METHODS.index(method) + k


@dataclass(frozen=True)
class Axis:
    """One field of the grid.

    Attributes
    ----------
    name : str
        Its dotted name in :class:`TrialConfig` (``"sleeve.tilt_stiffness"``).
    values : tuple
        The values as the table records them: the number, the string or the
        list the spec gives.
    settings : tuple
        The same values as the field takes them (floats, tuples, an
        :class:`ArmImpedance`).
    """

    name: str
    values: tuple
    settings: tuple


@dataclass(frozen=True)
class SweepTrial:
    """One row of a sweep: its grid cell, scenario, method, k, seed and the trial's configuration.

    Attributes
    ----------
    cell : tuple of (str, value)
        With ``[sample]``, ``("world", index)`` and each sampled field's value
        (the move's left out: it is ``perturbation``); then each grid field
        and its value in this row, in the spec's order.
    scenario, method : str
    perturbation : str or None
        The sudden move, None for none: the spec's, or the world's if drawn.
    k : int
        The trial's index within its scenario and method, 0-based.
    seed : int
    config : TrialConfig
        The trial defaults with the cell's values (the world's and the grid's) applied.
    """

    cell: tuple
    scenario: str
    method: str
    perturbation: str | None
    k: int
    seed: int
    config: TrialConfig


@dataclass(frozen=True)
class SweepSpec:
    """A parsed spec (:func:`load_spec`, :func:`parse_spec`, which validate it).

    Attributes
    ----------
    scenarios, methods : tuple of str
    trials : int
        Trials per grid cell, scenario and method.
    seeds : tuple of int or None
        Trial k's seed, for every scenario and method; None: the V-D seed rule.
    perturbation : str or None
        The sudden move of every trial, unless the sample draws it.
    grid : tuple of Axis
    sample : Sample or None
        The sampled worlds (:mod:`dressing.experiments.sweep_sample`).
    """

    scenarios: tuple[str, ...]
    methods: tuple[str, ...]
    trials: int
    seeds: tuple[int, ...] | None = None
    perturbation: str | None = PERTURBATION
    grid: tuple[Axis, ...] = ()
    sample: Sample | None = None

    def seed(self, scenario: str, method: str, k: int) -> int:
        """Trial k's seed: the k-th listed seed, or the V-D seed of the scenario, method and k."""
        return vd_seed(scenario, method, k) if self.seeds is None else self.seeds[k]

    def cells(self) -> list[tuple[tuple, TrialConfig]]:
        """Every world (if sampled) with every combination of the grid's values, and its configuration.

        The grid's last field varies fastest, then the earlier ones, then the world.

        Returns
        -------
        list of (cell, TrialConfig)
            ``cell``: ``(("world", i), (name, value), ...)`` with the sampled
            fields, then each grid field and its value.
        """
        return [(cell, config) for cell, config, _ in self._cells()]

    def _cells(self):
        """(cell, configuration, sudden move) of :meth:`cells`."""
        for head, base, move in _worlds(self.sample, self.perturbation):
            for combination in _combinations(self.grid):
                cell = head + tuple((axis.name, axis.values[i]) for axis, i in zip(self.grid, combination))
                yield cell, _configure(self.grid, combination, base), move

    def rows(self) -> list[SweepTrial]:
        """The sweep's trials: by world and grid cell, then scenario, method and k, as the table lists them."""
        return [
            SweepTrial(cell, scenario, method, move, k, self.seed(scenario, method, k), config)
            for cell, config, move in self._cells()
            for scenario in self.scenarios
            for method in self.methods
            for k in range(self.trials)
        ]


def _worlds(sample: Sample | None, perturbation: str | None):
    """Each world's cell head, configuration and sudden move; without a sample, one world of the trial defaults."""
    if sample is None:
        yield (), TrialConfig(), perturbation
        return
    for index, world in enumerate(sample.worlds()):
        config, move, head = TrialConfig(), perturbation, [("world", index)]
        for draw, value, setting in world:
            if draw.name == MOVE:
                move = setting
            else:
                config = with_field(config, draw.name, setting)
                head.append((draw.name, value))
        yield tuple(head), config, move


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a spec file.

    Raises
    ------
    SpecError
        For a file that is not UTF-8 TOML or a spec that cannot be run.
    OSError
        If the file cannot be read.
    """
    path = Path(path)
    with open(path, "rb") as stream:
        try:
            data = tomllib.load(stream)
        except tomllib.TOMLDecodeError as err:
            raise SpecError(f"{path}: not TOML: {err}") from None
        except UnicodeDecodeError as err:
            raise SpecError(f"{path}: not a text file (byte {err.start} is not UTF-8): a spec is TOML") from None
    return parse_spec(data, str(path))


def parse_spec(data: dict, source: str = "spec") -> SweepSpec:
    """Validate a spec's contents (a parsed TOML document) into a :class:`SweepSpec`.

    Parameters
    ----------
    data : dict
    source : str
        What the error messages name (the file).

    Raises
    ------
    SpecError
    """

    def fail(message: str):
        raise SpecError(f"{source}: {message}")

    for key in data:
        if key not in KEYS:
            fail(f"unknown key {key!r}{did_you_mean(key, KEYS)}; a spec holds {', '.join(KEYS)}")
    scenarios = _names(data, "scenarios", DRESSING_SCENARIOS, "scenario", fail)
    methods = _names(data, "methods", ALL_METHODS, "method", fail)
    sample = parse_sample(data["sample"], fail) if "sample" in data else None
    if sample is not None and sample.moves() and "perturbation" in data:
        fail("the sudden move is drawn in [sample] (perturbation = { choice = [...] }): leave out perturbation =")
    perturbation = data.get("perturbation", PERTURBATION)
    if perturbation not in (*PERTURBATIONS, "none"):
        fail(f"unknown perturbation {toml_text(perturbation)}: one of {', '.join(PERTURBATIONS)} or 'none'")
    if ("trials" in data) == ("seeds" in data):
        fail("give either trials = N (the V-D seeds, N ≤ 10) or seeds = [...], and not both")
    seeds = None
    if "trials" in data:
        trials = data["trials"]
        if not is_int(trials) or not 1 <= trials <= VD_TRIALS:
            fail(f"trials must be a whole number from 1 to {VD_TRIALS} (the V-D seeds), got {toml_text(trials)}")
    else:
        seeds = _seeds(data["seeds"], fail)
        trials = len(seeds)
    grid = data.get("grid", {})
    if not isinstance(grid, dict):
        fail("grid must be a table: [grid] with one field = [values] per line")
    if "grid" in data and not grid:
        fail("the grid is empty: give [grid] a field = [values], or leave it out to run the trial defaults")
    axes = tuple(_axis(name, values, fail) for name, values in _flatten(grid))
    names = [axis.name for axis in axes]
    for name in names:
        if any(other.startswith(name + ".") for other in names):
            fail(f"grid: {name} and a field inside it are both set")
    for name in sample.names() if sample is not None else ():
        for other in names:
            if other == name or other.startswith(name + ".") or name.startswith(other + "."):
                fail(f"{name} is drawn in [sample] and {other} set in [grid]: give a field one of the two")
    for head, base, _ in _worlds(sample, None):
        for combination in _combinations(axes):
            cell = [f"{name} = {toml_text(value)}" for name, value in head]
            try:
                _configure(axes, combination, base).substeps()
            except ValueError as err:
                cell += [f"{axis.name} = {toml_text(axis.values[i])}" for axis, i in zip(axes, combination)]
                fail(f"{'sample' if head else 'grid'}: {', '.join(cell)}: {err}")
    move = None if perturbation == "none" else perturbation
    return SweepSpec(scenarios, methods, trials, seeds, move, axes, sample)


def _combinations(axes: tuple[Axis, ...]):
    """Every combination of the axes' value indices, the last axis varying fastest."""
    return itertools.product(*(range(len(axis.values)) for axis in axes))


def _configure(axes: tuple[Axis, ...], combination: tuple[int, ...], config: TrialConfig) -> TrialConfig:
    """``config`` with each axis set to its value at the combination's index."""
    for axis, index in zip(axes, combination):
        config = with_field(config, axis.name, axis.settings[index])
    return config


def _names(data: dict, key: str, known: tuple[str, ...], what: str, fail) -> tuple[str, ...]:
    """``data[key]``: a non-empty list of distinct names of ``known``."""
    names = data.get(key)
    if not isinstance(names, list) or not names:
        fail(f"{key} must be a non-empty list of {', '.join(known)}")
    for name in names:
        if name not in known:
            fail(f"unknown {what} {name!r}{did_you_mean(name, known)}; the {key} are {', '.join(known)}")
    if len(set(names)) < len(names):
        fail(f"{key} lists a {what} twice")
    return tuple(names)


def _seeds(seeds, fail) -> tuple[int, ...]:
    """A spec's ``seeds``: a list of distinct non-negative integers, or ``{start, count}``."""
    if isinstance(seeds, dict):
        if set(seeds) != {"start", "count"} or not all(is_int(v) for v in seeds.values()) or seeds["count"] < 1:
            fail(f"seeds as a table is {{start = S, count = N}} with whole numbers, N ≥ 1; got {toml_text(seeds)}")
        seeds = list(range(seeds["start"], seeds["start"] + seeds["count"]))
    if not isinstance(seeds, list) or not seeds or not all(is_int(s) and s >= 0 for s in seeds):
        fail(f"seeds must be a non-empty list of whole numbers ≥ 0, got {toml_text(seeds)}")
    if len(set(seeds)) < len(seeds):
        fail("seeds lists a seed twice")
    return tuple(seeds)


def _flatten(table: dict, prefix: str = ""):
    """(dotted name, value) of a [grid] table, its sub-tables (``sleeve.tilt_stiffness = ...``) flattened."""
    for key, value in table.items():
        if isinstance(value, dict):
            yield from _flatten(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def _axis(name: str, values, fail) -> Axis:
    """One grid field, checked: known, a non-empty list of distinct finite values of its type."""
    try:
        kind = field_type(name)
    except SpecError as err:
        fail(f"grid: {err}")
    if is_group(kind):
        example = field_names(kind, name + ".")[0]
        fail(f"grid: {name} is a {kind.__name__}: sweep its fields by their dotted names, e.g. {example}")
    if not isinstance(values, list):
        fail(f"grid: {name} must be a list of values, e.g. {name} = [{toml_text(values)}]")
    if not values:
        fail(f"grid: {name} = [] is empty: give it at least one value")
    settings = []
    for value in values:
        if not finite(value):
            fail(f"grid: {name} = {toml_text(value)}: not a finite number")
        try:
            settings.append(convert(kind, value))
            with_field(TrialConfig(), name, settings[-1])
        except WrongType:
            fail(f"grid: {name} takes {describe(kind)}, got {toml_text(value)}")
        except ValueError as err:
            fail(f"grid: {name} = {toml_text(value)}: {err}")
    if len(set(map(repr, settings))) < len(settings):
        fail(f"grid: {name} lists a value twice")
    return Axis(name, tuple(map(recorded, values, settings)), tuple(settings))
