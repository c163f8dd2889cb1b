"""ToyConfig: every constant of the toy experiments, the paper's and the ones it leaves open.

One dataclass for every method and every command (CleanRL style): ``python -m toytree run``
exposes each field as ``--field-name``. Fields marked "open" are not given in the paper; the
docstring says what was chosen and why. Nothing here is tuned to make a claim pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from toytree.bootstrapping import Bootstrapping, check_bootstrapping
from toytree.bounds import POSITIVE, Bound, check_fields
from toytree.errors import ConfigError
from toytree.recipes import EQB_VALUES
from toytree.tree import check_tree_knobs

# Each method's bootstrapping (``toytree.bootstrapping``): MaxEntIRL's SAC draws learner
# transitions only; BC's batches are expert transitions only (it has no critic).
BOOTSTRAPS = {"maxentirl": "none", "erb": "erb", "erb+eqb": "erb+eqb", "bc": "erb"}
METHODS = tuple(BOOTSTRAPS)

REWARD_WEIGHTINGS = ("per_trajectory", "indicator", "count")
STEP_NORMALISATIONS = ("sum", "distinct", "mean")
PARENT_RETURNS = ("deepest", "final")
# The grids' values; the other fields' ranges are checked by ``check_config``.
GRID_BOUNDS = {"grid_branchings": Bound(2), "grid_policy_lrs": POSITIVE}


@dataclass(frozen=True)
class ToyConfig:
    """The toy tree experiment (Section 6, Eq. 11-16; shaky hands, Section 4.1)."""

    # ---- the tree (Section 6) ----
    branching: int = 10
    """b, children per node. The paper uses 10 and 15."""
    depth: int = 6
    """Actions per episode, root to leaf. The paper's tree has "7 levels": depth 6."""
    shaky: float = 0.0
    """Probability that the learner's executed action is uniform instead of its choice (0.2 in
    Section 4.1's variant). The expert's demonstrations are always clean."""
    parent_action: bool = False
    """Add the action that climbs to the parent (at the root it stays). Section 4.1 variant."""
    horizon: int | None = None
    """Open. Episode step limit; ``None`` means ``2 * depth``. It never binds without the parent
    action (a leaf comes after ``depth`` steps); with it, 2 * depth leaves room to recover from a
    few slips, like the time limit of a MuJoCo task leaves room for mistakes."""
    absorbing_leaf: bool = True
    """Open; with the parent action only (the shaky-hands experiment). f-IRL's fixed-horizon
    convention, which the paper keeps for MuJoCo: every episode, the expert's and the
    learner's, runs the whole ``horizon``, and a leaf is an absorbing state (every action stays
    there) whose learned reward counts on every remaining step. It changes no true return
    (leaves pay 0). With ``False`` a leaf ends the episode, and at alpha = 1 finishing then
    forfeits the entropy bonus of the remaining steps: under their own learned reward the IRL
    learners' soft-optimal choice at the last path node is to climb back up rather than take
    the last leftmost action (``diagnostics/shaky_hands.py`` measures it; the hard optimum goes
    down), an artefact of the termination, not of the method."""
    parent_return: str = field(default="deepest", metadata={"choices": PARENT_RETURNS})
    """Open. The true return under the parent action: ``deepest`` pays each leftmost-path
    level's reward once per episode, which equals the deepest path level reached (the return of
    TreeMDP.step); ``final`` is the path level of the node where the episode ends. Neither can be
    farmed by going up and down. Without the parent action both equal the plain return."""

    # ---- the paper's learning rates (Section 6) ----
    q_lr: float = 0.01
    """eta_Q of Eq. 12 (paper: 0.01)."""
    reward_lr: float = 0.01
    """eta_r of Eq. 16 (paper: 0.01)."""
    policy_lr: float = 1e-3
    """eta_pi of Eq. 15, the optimisation-difficulty knob (paper: 1e-2, 1e-3, 1e-4)."""
    gamma: float | None = None
    """Discount. ``None``: 1 without the parent action (the paper's toy, Section 6), and
    1 - 1/horizon with it. Open for the parent action: going up and down makes cycles, and with
    gamma = alpha = 1 the soft Bellman backup is no contraction, so soft values around a cycle
    grow without bound (measured: Q at the root passes 80 and learners collapse onto the
    root's stay action). A discount whose effective horizon 1/(1 - gamma) equals the episode
    horizon keeps them finite without adding a free constant."""
    alpha: float = 1.0
    """Entropy weight in the SAC target and the policy objective (paper: 1)."""
    alpha_expert: float = 1.0
    """Entropy weight inside V_EQB (Eq. 6); the toy's Eq. 13 uses 1, as does Appendix B."""

    # ---- the loop (open: the paper names n but gives no values) ----
    iterations: int = 1000
    """Open. Outer iterations (the x-axis of the paper's figures). With eta_r = 0.01 an expert
    pair's reward grows by at most 0.01 per iteration, and at alpha = 1 the last level's
    leftmost action needs a reward gap of about log(0.97 (b - 1) / 0.03) = 5.7 (b = 10) to be
    taken 97% of the time, so 90% of the expert's return takes several hundred iterations at
    best; 1000 leaves room to see every method get there or not."""
    sac_updates: int = 10
    """Open. n, SAC updates (one Q and one policy update each) per reward update. 10 is the
    smallest round n for which, at the paper's easiest setting eta_pi = 1e-2, the policy follows
    the soft-greedy policy of its Q (KL(pi || softmax Q) about 0.001 at the expert states from
    iteration 100 on), as Section 6 says it does there; with n = 1 that KL is 0.1 and the
    paper's eta_pi grid shifts a decade towards the slow regime. Time grows linearly in n: one
    5-seed curve takes about 3 s here (0.6 s with n = 1)."""
    batch_size: int = 100
    """Open. Transitions per SAC update; 100 is f-IRL's and Spinning Up's SAC batch."""
    rollouts: int = 10
    """Open. Learner episodes collected per iteration with the current policy: the learner pairs
    of the reward update and the new transitions of the replay buffer (f-IRL uses 10 fresh
    trajectories per reward update). The replay buffer keeps every transition (never reset),
    like f-IRL's 1e6-transition buffer, and rewards are relabelled with r at sampling time."""
    expert_fraction: float = 0.5
    """Share of expert transitions in an ERB batch (Algorithm 1; the paper's default 0.5)."""

    # ---- initial values (open) ----
    init_q: float = 0.0
    """Open. Initial Q(s, a) everywhere."""
    init_reward: float = 0.0
    """Open. Initial r(s, a) everywhere. (The initial policy is uniform: logits v_pi = 0, an
    unbiased explorer; equal logits give the uniform policy whatever their value, so that
    initial value is no knob.)"""

    # ---- choices that decide the outcome (open) ----
    reward_weighting: str = field(default="per_trajectory", metadata={"choices": REWARD_WEIGHTINGS})
    """Open. Eq. 16 as Algorithm 1's gradient E_{B_E}[grad r] - E_{B_L}[grad r], with each side
    averaged over its trajectories: an expert pair gains eta_r per demonstration, a learner pair
    loses eta_r times its visits per rollout. It is Eq. 16 literally when one learner rollout is
    compared with one demonstration, and it stays balanced with many rollouts. Alternatives:
    ``indicator`` (Eq. 16 on the sets of pairs: +eta_r if expert, -eta_r if visited by the learner,
    so both when both) and ``count`` (every visit counts eta_r: with many rollouts the learner
    side dominates)."""
    policy_on_expert_states: bool = True
    """Open. Update the policy at the expert states of an ERB batch too: Algorithm 1 updates the
    critic and the actor on the whole mixed batch B_P = B_E u B_P."""
    step_normalisation: str = field(default="sum", metadata={"choices": STEP_NORMALISATIONS})
    """Open. How the per-transition steps of Eq. 12 and Eq. 15 combine in a batch: ``sum`` applies
    each sampled transition's update as written (a state sampled k times gets k steps),
    ``distinct`` gives each distinct (s, a) (Q) or s (policy) one step with the mean target or
    gradient, ``mean`` divides every step by the batch size (autograd on a mean loss). Eq. 12
    and 15 are written per transition, hence ``sum``."""
    eqb_value: str = field(default="soft-max", metadata={"choices": EQB_VALUES})
    """The value on EQB rows (``toytree.recipes.expert_row_value``). ``soft-max``: V_EQB of Eq. 6
    (the toy's Eq. 13) as the paper uses it. Ablations: ``entropy-kept`` (the appendix's closed
    form before the -alpha log pi terms are removed, Eq. 22), ``policy-entropy-kept`` (only the
    policy action's term kept: the soft maximum over Q(s', a'_E) and SAC's value),
    ``soft-max-minus-log2``, ``hard-max`` and ``sac-plus-bonus`` (SAC's value plus alpha_E log 2,
    no a'_E)."""
    eqb_without_next_action: bool = False
    """Plumbing check: treat every expert transition as having no next expert action, so EQB's
    rows fall back to SAC's target and ``erb+eqb`` must equal ``erb`` bit for bit."""

    # ---- evaluation ----
    eval_episodes: int = 100
    """Open. Monte-Carlo episodes per evaluation where the return is not exact (with the parent
    action; its standard error is ``TrainResult.return_se``); elsewhere the expected return is
    exact: the sum over path levels of the product of the (shaky) leftmost-action probabilities."""

    # ---- the figure grid of ``python -m toytree figures`` ----
    grid_branchings: tuple[int, ...] = (10, 15)
    """Rows of the tree figure (the paper's Figure 2)."""
    grid_policy_lrs: tuple[float, ...] = (1e-2, 1e-3, 1e-4)
    """Columns of the tree figure."""
    shaky_probability: float = 0.2
    """shaky in the shaky-hands figure (Section 4.1: 20%)."""
    shaky_policy_lr: float = 1e-2
    """Open. eta_pi in the shaky-hands figure. That experiment is about covariate shift, not the
    optimiser, so it uses the grid's easiest setting, where the policy follows Q well."""
    seeds: int = 5
    """Seeds per configuration (the paper: 5)."""

    def __post_init__(self) -> None:
        check_config(self)

    @property
    def resolved_horizon(self) -> int:
        return 2 * self.depth if self.horizon is None else self.horizon

    @property
    def resolved_gamma(self) -> float:
        if self.gamma is not None:
            return self.gamma
        return 1.0 - 1.0 / self.resolved_horizon if self.parent_action else 1.0

    def recipe(self, method: str) -> Bootstrapping:
        """``method``'s bootstrapping with this config's knobs (``bc``: every row an expert
        one; it has no critic, so nothing else of it is read)."""
        check_method(method)
        return Bootstrapping(
            BOOTSTRAPS[method],
            1.0 if method == "bc" else self.expert_fraction,
            self.alpha_expert,
            self.eqb_value,
            self.eqb_without_next_action,
        )

    def with_(self, **changes) -> ToyConfig:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)


def check_config(c: ToyConfig) -> None:
    """Raise ``ConfigError`` (a ``ValueError``) with a one-line message for any knob out of
    range: first every field's type (``toytree.bounds``: an integer where one is meant, finite
    numbers, in the grids too), then the ranges; those of the bootstrapping knobs are
    ``check_bootstrapping``'s, as for every other learner."""
    check_fields(c, GRID_BOUNDS, dashed)
    check_bootstrapping(c, dashed)
    check_tree_knobs(c.branching, c.depth, c.shaky, c.resolved_horizon)
    if not (math.isfinite(c.resolved_gamma) and 0.0 <= c.resolved_gamma <= 1.0):
        raise ConfigError(f"gamma must be in [0, 1], got {c.gamma}")
    for name in ("q_lr", "reward_lr", "policy_lr", "shaky_policy_lr"):
        value = getattr(c, name)
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"{name.replace('_', '-')} must be a finite number >= 0, got {value}")
    if not (math.isfinite(c.alpha) and c.alpha > 0):
        raise ConfigError(f"alpha must be > 0, got {c.alpha}")
    for name in ("iterations", "sac_updates", "batch_size", "rollouts", "eval_episodes", "seeds"):
        value = getattr(c, name)
        if int(value) != value or value < 1:
            raise ConfigError(f"{name.replace('_', '-')} must be an integer >= 1, got {value}")
    if not 0.0 <= c.shaky_probability < 1.0:
        raise ConfigError(f"shaky-probability must be in [0, 1), got {c.shaky_probability}")
    for name, allowed in (
        ("reward_weighting", REWARD_WEIGHTINGS),
        ("step_normalisation", STEP_NORMALISATIONS),
        ("parent_return", PARENT_RETURNS),
    ):
        if getattr(c, name) not in allowed:
            value, choices = getattr(c, name), ", ".join(allowed)
            raise ConfigError(f"{name.replace('_', '-')} must be one of {choices}, got {value!r}")
    for value in (c.init_q, c.init_reward):
        if not math.isfinite(value):
            raise ConfigError(f"initial values must be finite, got {value}")


def dashed(name: str) -> str:
    """A field as its option spells it, without the dashes in front: ``policy-lr``."""
    return name.replace("_", "-")


def check_method(method: str) -> None:
    if method not in METHODS:
        raise ConfigError(f"unknown method {method!r}; choose from {', '.join(METHODS)}")


def field_names() -> list[str]:
    return [f.name for f in fields(ToyConfig)]
