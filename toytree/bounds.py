"""Every config value checked where it enters, once, against one table of bounds.

A config dataclass (``ToyConfig``, ``mujoco_exp``'s ``SACConfig`` and its kin) calls
``check_fields`` from ``__post_init__``, so the command lines (whose options are the same
fields) and the Python API refuse the same values with the same message: the field's type
from its annotation (an integer where an integer is meant, ``10.0`` is not one; a finite
number where a number is; ``True`` is no number), then its ``Bound`` from the table.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from toytree.errors import ConfigError


@dataclass(frozen=True)
class Bound:
    """low <= value <= high; ``open_low`` / ``open_high`` exclude the end itself."""

    low: float | None = None
    high: float | None = None
    open_low: bool = False
    open_high: bool = False

    def holds(self, value: float) -> bool:
        above = self.low is None or (value > self.low if self.open_low else value >= self.low)
        below = self.high is None or (value < self.high if self.open_high else value <= self.high)
        return above and below

    @staticmethod
    def _number(x: float) -> str:
        return str(x) if isinstance(x, int) else f"{x:g}"

    def text(self) -> str:
        """'positive', '>= 0' or 'in [0, 1)': the words of the one-line message."""
        if self.high is None:
            if self.low == 0 and self.open_low:
                return "positive"
            return f"{'>' if self.open_low else '>='} {self._number(self.low)}"
        low = "-inf" if self.low is None else self._number(self.low)
        left, right = "(["[not self.open_low], ")]"[not self.open_high]
        return f"in {left}{low}, {self._number(self.high)}{right}"


POSITIVE = Bound(0, open_low=True)
AT_LEAST_0 = Bound(0)
AT_LEAST_1 = Bound(1)
SHARE = Bound(0, 1)  # a probability or a fraction
SEED = Bound(0, 2**64 - 1)  # what numpy's SeedSequence and torch.manual_seed both take


def type_error(hint: Any, value: Any) -> str | None:
    """Why ``value`` is not of the annotated type ``hint``, or None when it is."""
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        reasons = [type_error(a, value) for a in args if a is not type(None)]
        return None if None in reasons else reasons[0]
    if typing.get_origin(hint) is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, tuple | list):
            return f"must be a tuple, got {value!r}"
        inner = args[:1] * len(value) if args[1:] == (Ellipsis,) else args
        if len(inner) != len(value):
            return f"must hold {len(inner)} values, got {value!r}"
        return next(
            (
                f"{reason} (in {value!r})"
                for reason in map(type_error, inner, value)
                if reason is not None
            ),
            None,
        )
    if hint is bool:
        return None if isinstance(value, bool) else f"must be true or false, got {value!r}"
    if hint is int:
        if isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return None
        return f"must be an integer, got {value!r}"
    if hint is float:
        if not isinstance(value, numbers.Real) or isinstance(value, bool):
            return f"must be a number, got {value!r}"
        return None if math.isfinite(value) else f"must be a finite number, got {value}"
    if hint is str:
        return None if isinstance(value, str) else f"must be a string, got {value!r}"
    return None  # a type the table does not know: left to the config's own checks


def value_error(hint: Any, value: Any, bound: Bound | None = None) -> str | None:
    """Why ``value`` is not of the type ``hint`` or outside ``bound`` (which holds for each
    value of a tuple), or None when it is fine."""
    reason = type_error(hint, value)
    if reason is None and bound is not None:
        for v in value if isinstance(value, tuple | list) else (value,):
            if v is not None and not bound.holds(v):
                return f"must be {bound.text()}, got {v}"
    return reason


def check_fields(
    config: Any, bounds: Mapping[str, Bound], name: Callable[[str], str] = lambda f: f
) -> None:
    """Raise ``ConfigError`` (one line, naming the field as ``name`` spells it: ``--flag`` for
    a command line's options) for the first field of the dataclass ``config`` that is not of
    its annotated type or outside its entry in ``bounds``."""
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        reason = value_error(hints[f.name], getattr(config, f.name), bounds.get(f.name))
        if reason is not None:
            raise ConfigError(f"{name(f.name)} {reason}")
