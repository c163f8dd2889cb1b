"""toytree: the tree MDP of Section 6, tabular MaxEntIRL with ERB and EQB, and the toy figures.

Public API (stable; names may be added, not changed):

- ``TreeMDP(branching=10, depth=6, shaky=0.0, parent_action=False, horizon=None)``: the
  environment, Gymnasium-style ``reset``/``step`` plus the batched ``step_batch``; node ids in
  heap layout (children of i are b*i+1 .. b*i+b).
- ``ToyConfig``: every constant of the experiments, one documented field each (also the CLI's
  ``--field-name`` options); ``METHODS = ("maxentirl", "erb", "erb+eqb", "bc")``.
- ``learning_curves(config, method, seeds) -> ndarray (n_seeds, config.iterations + 1)``: the
  true return after each iteration (column 0: before learning), bit-identical for the same
  seeds whatever else is run.
- ``train(config, method, seed, snapshot_iterations=(0, 10, ...)) -> TrainResult`` with
  ``.returns`` (iterations + 1,), ``.return_se`` (Monte-Carlo standard error, 0 where exact)
  and ``.snapshots`` {iteration: Snapshot}. A ``Snapshot`` holds the visited ``nodes`` and their
  ``q``, ``reward`` and ``logits`` rows; ``snapshot.policy(nodes)`` and
  ``snapshot.values("q", nodes)`` give any node's row (unvisited nodes: initial values), e.g.
  to colour a tree picture by pi(leftmost|node) as the learner learns.
- ``expert_return(config)``: the demonstration's return (``depth``).
- ``soft_value_iteration(mdp, reward=None, alpha=1.0, gamma=1.0) -> SoftSolution`` (dense
  ``q``, ``v``, ``policy`` over the inner nodes; ``reward`` defaults to ``path_reward(mdp)``).

Command line: ``python -m toytree figures | claims | eqb-study | run`` (see
``python -m toytree -h``).

Importing ``toytree`` (or ``toytree.recipes``, which ``mujoco_exp`` uses) loads none of this:
each name is imported from its module when first used (module ``__getattr__``).

Gymnasium: with gymnasium installed, importing ``toytree`` registers the tree as
``gymnasium.make("toytree/Tree-v0", branching=..., depth=..., shaky=..., parent_action=...)``
(``toytree.gym_env.TreeEnv``, with ``Discrete`` spaces), so off-the-shelf agents run on it.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# Where each public name lives; ``from toytree import ToyConfig`` imports toytree.config then.
_HOMES = {
    "METHODS": "toytree.config",
    "ToyConfig": "toytree.config",
    "SoftSolution": "toytree.reference",
    "path_reward": "toytree.reference",
    "soft_value_iteration": "toytree.reference",
    "Snapshot": "toytree.runs",
    "TrainingDiverged": "toytree.runs",
    "TrainResult": "toytree.runs",
    "expert_return": "toytree.runs",
    "learning_curves": "toytree.runs",
    "train": "toytree.runs",
    "TreeMDP": "toytree.tree",
}

__all__ = [  # a literal list, so linters see the names the lazy imports below provide
    "METHODS",
    "Snapshot",
    "SoftSolution",
    "ToyConfig",
    "TrainResult",
    "TrainingDiverged",
    "TreeMDP",
    "expert_return",
    "learning_curves",
    "path_reward",
    "soft_value_iteration",
    "train",
]


def _register_gymnasium_env() -> None:
    try:
        import gymnasium
    except ImportError:  # gymnasium is optional for the toy
        return
    if "toytree/Tree-v0" not in gymnasium.registry:
        # the entry point is a string: toytree.gym_env is imported by the first make()
        gymnasium.register("toytree/Tree-v0", entry_point="toytree.gym_env:TreeEnv")


_register_gymnasium_env()


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        # An AttributeError lets ``from toytree import recipes`` import the submodule.
        raise AttributeError(f"module 'toytree' has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOMES[name]), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))


if TYPE_CHECKING:  # for type checkers and editors; never run
    from toytree.config import METHODS, ToyConfig
    from toytree.reference import SoftSolution, path_reward, soft_value_iteration
    from toytree.runs import (
        Snapshot,
        TrainingDiverged,
        TrainResult,
        expert_return,
        learning_curves,
        train,
    )
    from toytree.tree import TreeMDP
