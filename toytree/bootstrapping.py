"""How a learner uses the expert's transitions: one description of a method's bootstrapping.

The toy's learner (``ToyConfig.recipe(method)``), the MuJoCo IRL loop (``IRLConfig.recipe``)
and Stable-Baselines3's ``ERBSAC`` each build a ``Bootstrapping`` and read it whole, so the
expert fraction, EQB and its alpha_E mean the same everywhere and are checked in one function,
``check_bootstrapping``. The recipes themselves (ERB's batch, EQB's target, SQIL's reward) are
``toytree.recipes``.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from toytree.bounds import POSITIVE, SHARE, value_error
from toytree.errors import ConfigError
from toytree.recipes import EQB_VALUES

BOOTSTRAPS = ("none", "erb", "erb+eqb", "sqil")
BOUNDS = {"expert_fraction": SHARE, "alpha_expert": POSITIVE}
CHOICES = {"bootstrap": BOOTSTRAPS, "eqb_value": EQB_VALUES}


@dataclass(frozen=True)
class Bootstrapping:
    """A SAC learner's use of the expert's transitions (Algorithm 1, Sections 4 and 5)."""

    bootstrap: str = "none"
    """``none``: batches of learner transitions only; ``erb``: ERB batches (Section 4);
    ``erb+eqb``: ERB batches and EQB's target (Eq. 4-7) on their expert transitions that have
    a next expert action (Section 5); ``sqil``: ERB batches paying 1 on expert rows and 0 on
    learner rows in place of a learned reward (Reddy et al., 2019)."""
    expert_fraction: float = 0.5
    """Share of expert transitions in an ERB batch (Algorithm 1; the paper's 0.5)."""
    alpha_expert: float = 1.0
    """EQB: the entropy weight alpha_E inside V_EQB (Eq. 6)."""
    eqb_value: str = "soft-max"
    """EQB: the value on expert rows, ``soft-max`` the paper's V_EQB (Eq. 6); the ablations
    are ``toytree.recipes.expert_row_value``'s."""
    eqb_without_next_action: bool = False
    """EQB plumbing check: every expert row falls back to SAC's target, so ``erb+eqb`` must
    equal ``erb`` bit for bit."""

    def __post_init__(self) -> None:
        check_bootstrapping(self)

    @property
    def batch_fraction(self) -> float:
        """The share of expert transitions in every batch (0 for ``none``)."""
        return 0.0 if self.bootstrap == "none" else self.expert_fraction

    @property
    def eqb(self) -> bool:
        """Whether the method is EQB's (its expert rows get y_E, Eq. 4)."""
        return self.bootstrap == "erb+eqb"


def check_bootstrapping(source: Any, name: Callable[[str], str] = str) -> None:
    """Raise ``ConfigError`` with a one-line message for a bootstrapping out of range: each
    field's type (``toytree.bounds``), an expert fraction in [0, 1], a positive alpha_E, a
    known bootstrap and EQB value.

    ``source`` is a ``Bootstrapping`` or a config holding its fields under the same names
    (``IRLConfig``; ``ToyConfig``, whose method names its bootstrap), so that each config
    names a bad value as its own users spell it (``name``: ``--flag`` on a command line)."""
    hints = typing.get_type_hints(Bootstrapping)
    for f in dataclasses.fields(Bootstrapping):
        if not hasattr(source, f.name):
            continue
        value = getattr(source, f.name)
        reason = value_error(hints[f.name], value, BOUNDS.get(f.name))
        allowed = CHOICES.get(f.name)
        if reason is None and allowed is not None and value not in allowed:
            reason = f"must be one of {', '.join(allowed)}, got {value!r}"
        if reason is not None:
            raise ConfigError(f"{name(f.name)} {reason}")
