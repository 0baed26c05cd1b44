"""A spec's fields: the :class:`TrialConfig` fields a ``[grid]`` or ``[sample]`` sets, by their dotted names.

:func:`field_type` finds a field (or says which ones are near), :func:`convert`
turns a TOML value into what the field takes, :func:`with_field` sets it.
Shared by :mod:`dressing.experiments.sweep_spec` and
:mod:`dressing.experiments.sweep_sample`.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import json
import math
import types
import typing
from enum import Enum

from dressing.experiments.trial import TrialConfig
from dressing.sim.human.impedance import IMPEDANCE_LEVELS, ArmImpedance

NAMED_VALUES = {ArmImpedance: (ArmImpedance.at_level, tuple(IMPEDANCE_LEVELS), ArmImpedance.at_factor)}
"""Dataclass fields a spec sets by name or by number: the type, its constructor from a name, the names, and
its constructor from a number (the hold's stiffness factor, :meth:`ArmImpedance.at_factor`)."""


class SpecError(ValueError):
    """A spec that cannot be run; the message is one line naming the file and what is wrong."""


class WrongType(Exception):
    """A value that does not convert to a field's type (:func:`convert`)."""


def toml_text(value) -> str:
    """A value as a spec writes it (``true``, ``"relaxed"``, ``[0.1, 0.3]``, ``inf``, ``{ uniform = [0, 1] }``)."""
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else "inf" if value > 0 else "-inf"
    if isinstance(value, list):
        return "[" + ", ".join(map(toml_text, value)) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{key} = {toml_text(v)}" for key, v in value.items()) + " }"
    return json.dumps(value, ensure_ascii=False)


def is_int(value) -> bool:
    """Whether a TOML value is a whole number (not a boolean)."""
    return isinstance(value, int) and not isinstance(value, bool)


def is_number(value) -> bool:
    """Whether a TOML value is a number, whole or not (not a boolean)."""
    return isinstance(value, int | float) and not isinstance(value, bool)


def finite(value) -> bool:
    """Whether a TOML value holds no infinite or NaN number, in its lists and tables too."""
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, list):
        return all(map(finite, value))
    if isinstance(value, dict):
        return all(map(finite, value.values()))
    return True


def did_you_mean(name: str, choices) -> str:
    """`` (did you mean A or B?)`` with the choices close to ``name``, or nothing."""
    close = difflib.get_close_matches(str(name), list(choices), n=3)
    return f" (did you mean {' or '.join(close)}?)" if close else ""


@functools.cache
def _fields(cls) -> dict[str, object]:
    """A dataclass's fields and their annotated types."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def field_names(cls=TrialConfig, prefix: str = "") -> list[str]:
    """Every field a spec may set, by its dotted name: the leaves of the dataclass tree and the named ones."""
    names = []
    for name, kind in _fields(cls).items():
        if dataclasses.is_dataclass(kind):
            if kind in NAMED_VALUES:
                names.append(prefix + name)
            names += field_names(kind, f"{prefix}{name}.")
        else:
            names.append(prefix + name)
    return names


def field_type(name: str):
    """The annotated type of the :class:`TrialConfig` field ``name`` (dotted).

    Raises
    ------
    SpecError
        Naming the field and the valid ones nearby, if there is none by that name.
    """
    cls, parts = TrialConfig, name.split(".")
    for depth, part in enumerate(parts):
        fields = _fields(cls)
        if part not in fields:
            where = ".".join(parts[:depth])
            close = (
                difflib.get_close_matches(name, field_names(), n=3)
                or [n for n in field_names() if difflib.get_close_matches(parts[-1], [n.rsplit(".", 1)[-1]])][:3]
            )
            hint = f" (did you mean {' or '.join(close)}?)" if close else ""
            owner = f"{where} ({cls.__name__})" if where else cls.__name__
            raise SpecError(f"unknown field {name!r}{hint}; the fields of {owner} are {', '.join(fields)}")
        kind = fields[part]
        if depth < len(parts) - 1:
            if not dataclasses.is_dataclass(kind):
                raise SpecError(f"unknown field {name!r}: {'.'.join(parts[: depth + 1])} has no fields")
            cls = kind
    return kind


def is_group(kind) -> bool:
    """Whether a field of annotated type ``kind`` is a dataclass a spec sets field by field (not by name)."""
    return dataclasses.is_dataclass(kind) and kind not in NAMED_VALUES


def with_field(config, name: str, value):
    """``config`` (a dataclass tree) with the field ``name`` (dotted) set to ``value`` (:func:`dataclasses.replace`)."""
    head, _, rest = name.partition(".")
    if rest:
        value = with_field(getattr(config, head), rest, value)
    return dataclasses.replace(config, **{head: value})


_WORDS = {
    float: ("a number", "numbers"),
    int: ("a whole number", "whole numbers"),
    bool: ("true or false", "booleans"),
    str: ("a string", "strings"),
}


def describe(kind, plural: bool = False) -> str:
    """What a field of annotated type ``kind`` takes in a spec, in words."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        return " or ".join(describe(k, plural) for k in typing.get_args(kind) if k is not type(None))
    if typing.get_origin(kind) is tuple:
        args = typing.get_args(kind)
        count = "" if len(args) == 2 and args[1] is Ellipsis else f"{len(args)} "
        words = f"list{'s' if plural else ''} of {count}{describe(args[0], plural=True)}"
        return words if plural else f"a {words}"
    if kind in NAMED_VALUES:
        return "one of " + ", ".join(repr(n) for n in NAMED_VALUES[kind][1]) + " or a number (the stiffness factor)"
    if isinstance(kind, type) and issubclass(kind, Enum):
        return "one of " + ", ".join(repr(member.value) for member in kind)
    return _WORDS[kind][plural]


def convert(kind, value):
    """A TOML value as a field of annotated type ``kind`` takes it.

    Raises
    ------
    WrongType
        If it does not convert.
    ValueError
        If it converts to a value the field refuses (a hold's stiffness factor ≤ 0).
    """
    origin = typing.get_origin(kind)
    if origin in (typing.Union, types.UnionType):
        for member in typing.get_args(kind):
            if member is not type(None):
                try:
                    return convert(member, value)
                except WrongType:
                    pass
        raise WrongType
    if origin is tuple:
        args = typing.get_args(kind)
        if not isinstance(value, list):
            raise WrongType
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(convert(args[0], v) for v in value)
        if len(value) != len(args):
            raise WrongType
        return tuple(convert(a, v) for a, v in zip(args, value))
    if kind is bool and isinstance(value, bool):
        return value
    if kind is int and is_int(value):
        return value
    if kind is float and is_number(value):
        return float(value)
    if kind is str and isinstance(value, str):
        return value
    if kind in NAMED_VALUES and isinstance(value, str) and value in NAMED_VALUES[kind][1]:
        return NAMED_VALUES[kind][0](value)
    if kind in NAMED_VALUES and is_number(value):
        return NAMED_VALUES[kind][2](float(value))
    if isinstance(kind, type) and issubclass(kind, Enum) and value in {member.value for member in kind}:
        return kind(value)
    raise WrongType


def recorded(value, setting):
    """How the table records a field's value: the setting if a plain scalar, else the value the spec gives."""
    plain = isinstance(setting, bool | int | float | str) and not isinstance(setting, Enum)
    return setting if plain else value
