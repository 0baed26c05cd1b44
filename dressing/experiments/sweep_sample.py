"""A spec's sampled worlds: ``[sample]``, random values of :class:`TrialConfig` fields (``dressing sweep``).

Beside (or instead of) ``[grid]``, a spec may draw ``n`` worlds at random::

    [sample]
    n = 24                                                   # worlds
    seed = 7                                                 # of the sampler
    "assistant.controller.damping" = { uniform = [0.03, 0.08] }
    "robot.torque_noise_std" = { log_uniform = [0.2, 1.0] }
    user_impedance = { choice = ["relaxed", "moderate", "co-contracted"] }
    perturbation = { choice = ["move_to_fixed", "grasp_bottle", "scratch"] }

``uniform`` draws a number between the bounds, ``log_uniform`` one whose
logarithm is uniform between theirs (both bounds > 0), ``choice`` one of the
listed values, each as likely. A drawn number is converted to the field's
type like a grid value: it sets a float field, and a field that takes a
number or a list of them (``robot.torque_noise_std``, a float or 7) takes the
number, the same on every joint; a field of whole numbers, strings or names
is drawn with ``choice``. ``user_impedance`` takes a level's name or a number,
the hold's stiffness factor (:meth:`dressing.sim.human.impedance.ArmImpedance.at_factor`).
A list field may also be drawn element by element, one distribution (or a
fixed number) per element::

    "sleeve.offset" = [0.0, 0.0, { uniform = [0.11, 0.13] }]

``perturbation`` in ``[sample]`` draws the sudden move
(:data:`dressing.sim.human.motion.PERTURBATIONS` or ``"none"``) and then the
spec has no top-level ``perturbation``; the fields of the move's
:class:`PerturbationConfig` are ``perturbation.peak_speed`` and the like.

The worlds come from one ``numpy.random.default_rng(seed)``, world by world
and, within a world, field by field in the spec's order: the same spec
draws the same worlds bit for bit, and ``n + 1`` worlds hold the first ``n``.
"""

from __future__ import annotations

import types
import typing
from dataclasses import dataclass

import numpy as np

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
    is_number,
    recorded,
    toml_text,
    with_field,
)
from dressing.experiments.trial import TrialConfig
from dressing.sim.human.motion import PERTURBATIONS

DISTRIBUTIONS = ("uniform", "log_uniform", "choice")
"""The distributions a ``[sample]`` field may take."""

MOVE = "perturbation"
"""The ``[sample]`` key that draws the sudden move (a ``choice`` of move names)."""

MOVES = (*PERTURBATIONS, "none")
"""The sudden moves ``perturbation = { choice = [...] }`` draws from."""


@dataclass(frozen=True)
class Draw:
    """One sampled field.

    Attributes
    ----------
    name : str
        Its dotted name in :class:`TrialConfig`, or :data:`MOVE` for the sudden move.
    distribution : str
        One of :data:`DISTRIBUTIONS`.
    values : tuple
        ``(low, high)`` of ``uniform`` and ``log_uniform``; the listed values
        of ``choice`` as the table records them.
    settings : tuple
        The listed values of ``choice`` as the field takes them (for the move:
        its name, None for ``"none"``); empty for the others.
    kind : type
        The field's annotated type, to convert a drawn number.
    parts : tuple of Draw
        Of a list field drawn element by element (``distribution`` is
        ``"elements"``), each element's draw; empty for the others.
    """

    name: str
    distribution: str
    values: tuple
    settings: tuple
    kind: object
    parts: tuple = ()

    def draw(self, rng: np.random.Generator) -> tuple:
        """One draw from ``rng``: ``(value as the table records it, setting as the field takes it)``."""
        if self.parts:
            drawn = [part.draw(rng)[0] for part in self.parts]
            return drawn, convert(self.kind, drawn)
        if self.distribution == "choice":
            index = int(rng.integers(len(self.values)))
            return self.values[index], self.settings[index]
        low, high = self.values
        if self.distribution == "uniform":
            number = float(rng.uniform(low, high))
        else:
            number = float(np.exp(rng.uniform(np.log(low), np.log(high))))
        return number, convert(self.kind, number)


@dataclass(frozen=True)
class Sample:
    """A spec's ``[sample]``: ``n`` worlds drawn with ``seed`` (:func:`parse_sample`).

    Attributes
    ----------
    n : int
    seed : int
    draws : tuple of Draw
        In the spec's order.
    """

    n: int
    seed: int
    draws: tuple[Draw, ...]

    def worlds(self) -> list[tuple[tuple[Draw, object, object], ...]]:
        """Every world's ``(draw, value, setting)`` of each field, world by world (:meth:`Draw.draw`)."""
        rng = np.random.default_rng(self.seed)
        return [tuple((d, *d.draw(rng)) for d in self.draws) for _ in range(self.n)]

    def names(self) -> list[str]:
        """The sampled fields' dotted names, the move's left out."""
        return [d.name for d in self.draws if d.name != MOVE]

    def moves(self) -> bool:
        """Whether the sudden move is drawn."""
        return any(d.name == MOVE for d in self.draws)


def parse_sample(table, fail) -> Sample:
    """Validate a spec's ``[sample]`` table; ``fail(message)`` raises the spec's :class:`SpecError`."""
    if not isinstance(table, dict):
        fail("sample must be a table: [sample] with n, seed and one field = { uniform = [low, high] } per line")
    for key, what in (("n", "the number of worlds, a whole number ≥ 1"), ("seed", "the sampler's, a whole number ≥ 0")):
        value = table.get(key)
        if not is_int(value) or value < (1 if key == "n" else 0):
            got = f"got {toml_text(value)}" if key in table else "it is missing"
            fail(f"sample: give {key} = N, {what}; {got}")
    fields = list(_leaves({k: v for k, v in table.items() if k not in ("n", "seed")}, fail))
    if not fields:
        fail("sample: no field to draw: give [sample] a field = { uniform = [low, high] }, log_uniform or choice")
    return Sample(table["n"], table["seed"], tuple(_draw(name, spec, fail) for name, spec in fields))


def _leaves(table: dict, fail, prefix: str = ""):
    """(dotted name, distribution) of a [sample] table, its sub-tables of fields (``[sample.sleeve]``) flattened."""
    for key, value in table.items():
        name = prefix + key
        if isinstance(value, dict) and not set(value) & set(DISTRIBUTIONS) and is_group(_kind(name, fail)):
            yield from _leaves(value, fail, name + ".")
        else:
            yield name, value


def _kind(name: str, fail):
    try:
        return field_type(name)
    except SpecError as err:
        fail(f"sample: {err}")


def _draw(name: str, spec, fail) -> Draw:
    """One ``[sample]`` field, checked: a known field, one distribution with bounds or choices it takes."""
    kind = None if name == MOVE else _kind(name, fail)
    if is_group(kind):
        example = field_names(kind, name + ".")[0]
        fail(f"sample: {name} is a {kind.__name__}: draw its fields by their dotted names, e.g. {example}")
    if isinstance(spec, list) and name != MOVE and any(_length(member) for member in _members(kind)):
        return _elements(name, kind, spec, fail)
    return _distribution(name, kind, spec, fail)


def _elements(name: str, kind, specs: list, fail) -> Draw:
    """A list field drawn element by element: ``[{ uniform = [a, b] }, 0.0, ...]``, one number or distribution each."""
    where = f"sample: {name} = {toml_text(specs)}"
    counts = [_length(member) for member in _members(kind)]
    if not specs or not any(count in (len(specs), ...) for count in counts):
        fail(f"{where}: {name} takes {describe(kind)}; a list draws one element of it per entry")
    parts = tuple(
        _distribution(f"{name}[{i}]", float, {"choice": [spec]} if is_number(spec) else spec, fail, check=False)
        for i, spec in enumerate(specs)
    )
    for bounds in zip(*(part.values[:1] + part.values[-1:] for part in parts)):
        try:
            setting = convert(kind, list(bounds))
        except WrongType:
            fail(f"{where}: {name} takes {describe(kind)}")
        except ValueError as err:
            fail(f"{where}: {err}")
        _check(name, setting, where, fail)
    return Draw(name, "elements", (), (), kind, parts)


def _members(kind) -> tuple:
    """The types a field of annotated type ``kind`` takes: a union's members, or ``kind`` itself."""
    return typing.get_args(kind) if typing.get_origin(kind) in (typing.Union, types.UnionType) else (kind,)


def _length(kind):
    """How many elements a tuple type holds (``...`` for any), or None for another type."""
    if typing.get_origin(kind) is not tuple:
        return None
    args = typing.get_args(kind)
    return ... if len(args) == 2 and args[1] is Ellipsis else len(args)


def _distribution(name: str, kind, spec, fail, check: bool = True) -> Draw:
    """One field (or a list field's element) drawn from one distribution; ``check`` the trial's own refusals."""
    if not isinstance(spec, dict) or len(spec) != 1:
        fail(
            f"sample: {name} takes one distribution, {name} = {{ uniform = [low, high] }}, "
            f"{{ log_uniform = [low, high] }} or {{ choice = [values] }}; got {toml_text(spec)}"
        )
    ((distribution, arguments),) = spec.items()
    where = f"sample: {name} = {toml_text(spec)}"
    if distribution not in DISTRIBUTIONS:
        fail(
            f"{where}: unknown distribution {distribution!r}{did_you_mean(distribution, DISTRIBUTIONS)}; one of "
            f"{', '.join(DISTRIBUTIONS)}"
        )
    if not finite(arguments):
        fail(f"{where}: not a finite number")
    if distribution == "choice":
        return _choice(name, kind, arguments, where, fail, check)
    if name == MOVE:
        fail(f"{where}: the sudden move is drawn with choice = [...] of {', '.join(MOVES)}")
    if not (isinstance(arguments, list) and len(arguments) == 2 and all(map(is_number, arguments))):
        fail(f"{where}: give the bounds as [low, high], two numbers")
    low, high = map(float, arguments)
    if not low < high:
        fail(f"{where}: low must be below high")
    if distribution == "log_uniform" and not low > 0:
        fail(f"{where}: log_uniform needs low > 0")
    for bound in (low, high):
        try:
            setting = convert(kind, bound)
        except WrongType:
            fail(f"{where}: {name} takes {describe(kind)}; {distribution} draws numbers: draw it with choice = [...]")
        except ValueError as err:
            fail(f"sample: {name} = {toml_text(bound)}: {err}")
        if check:
            _check(name, setting, f"sample: {name} = {toml_text(bound)}", fail)
    return Draw(name, distribution, (low, high), (), kind)


def _choice(name: str, kind, values, where: str, fail, check: bool = True) -> Draw:
    """A ``choice`` field, checked: a non-empty list of distinct values of the field's type (or moves)."""
    if not isinstance(values, list) or not values:
        fail(f"{where}: give choice a non-empty list of values")
    if len(set(map(toml_text, values))) < len(values):
        fail(f"{where}: choice lists a value twice")
    if name == MOVE:
        unknown = [v for v in values if v not in MOVES]
        if unknown:
            fail(f"{where}: unknown sudden move {toml_text(unknown[0])}: one of {', '.join(MOVES)}")
        return Draw(name, "choice", tuple(values), tuple(None if v == "none" else v for v in values), None)
    settings = []
    for value in values:
        try:
            settings.append(convert(kind, value))
        except WrongType:
            fail(f"{where}: {name} takes {describe(kind)}, got {toml_text(value)}")
        except ValueError as err:
            fail(f"sample: {name} = {toml_text(value)}: {err}")
        if check:
            _check(name, settings[-1], f"sample: {name} = {toml_text(value)}", fail)
    shown = tuple(recorded(v, s) for v, s in zip(values, settings))
    return Draw(name, "choice", shown, tuple(settings), kind)


def _check(name: str, setting, where: str, fail):
    """Fail if the trial defaults refuse ``setting`` for the field (its dataclass's own checks)."""
    try:
        with_field(TrialConfig(), name, setting)
    except ValueError as err:
        fail(f"{where}: {err}")
