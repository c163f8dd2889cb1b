"""The tabular MaxEntIRL learner of Section 6, with ERB and EQB, for many lanes at once.

One iteration follows Algorithm 1: collect ``rollouts`` learner episodes with the current policy
(they become the learner pairs of the reward update and join the replay buffer), one reward
update (Eq. 14), then ``sac_updates`` SAC updates, each a critic step (Eq. 8-11) and a policy
step (Eq. 12-13) on one batch. Methods differ only in the batch and the target:

- ``maxentirl``: batches of learner transitions only, SAC targets (Eq. 8);
- ``erb``: ERB batches (``recipes.erb_split``: ``expert_fraction`` of expert transitions);
- ``erb+eqb``: ERB batches, and the EQB target (Eq. 10) on their expert transitions;
- ``bc``: no reward and no critic; the policy climbs log pi(a_E|s_E) on batches of expert pairs.

Every lane is an independent learner with its own seed (and possibly its own eta_pi): all lanes
advance together in numpy, and counter-based random streams keep each lane's numbers
independent of its neighbours.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from toytree import recipes, updates
from toytree.config import ToyConfig, check_method
from toytree.streams import Streams
from toytree.tables import Replay, Tables
from toytree.tree import LEFTMOST, TreeMDP


def make_tree(config: ToyConfig) -> TreeMDP:
    return TreeMDP(
        config.branching, config.depth, config.shaky, config.parent_action, config.horizon
    )


@dataclass(frozen=True)
class Episodes:
    """Episodes of many agents: arrays (lanes, agents, steps), plus per-agent ``returns``.

    ``valid`` marks the steps that happened (an episode may end early at a leaf).
    """

    node: np.ndarray
    action: np.ndarray
    next_node: np.ndarray
    done: np.ndarray
    valid: np.ndarray
    returns: np.ndarray


def run_episodes(
    mdp: TreeMDP, tables: Tables, n_agents: int, streams: Streams, parent_return: str
) -> Episodes:
    """Roll out the current policies, ``n_agents`` episodes per lane, all lanes at once.

    States the tables have not seen act with the initial logits; ``returns`` is the true
    return of each episode (``ToyConfig.parent_return``).
    """
    n_lanes = streams.n_lanes
    lanes = np.broadcast_to(np.arange(n_lanes)[:, None], (n_lanes, n_agents))
    node = np.zeros((n_lanes, n_agents), dtype=np.int64)
    deepest = np.zeros_like(node)
    alive = np.ones(node.shape, dtype=bool)
    final = node  # where each episode ends: a leaf, or wherever the horizon stops it
    steps = []
    for _ in range(mdp.horizon):
        rows = tables.rows(lanes, node)
        u = streams.uniform(n_agents, 3)
        chosen = updates.sample_actions(tables.read("logits", rows), u[..., 0])
        executed = mdp.executed_action(chosen, u[..., 1], u[..., 2])
        next_node, _, terminated, next_deepest = mdp.step_batch(node, executed, deepest)
        steps.append((node, executed, next_node, terminated, alive))
        deepest = np.where(alive, next_deepest, deepest)
        final = np.where(alive, next_node, final)
        alive = alive & ~terminated
        # finished agents park at the root so that no lookup ever sees a leaf id
        node = np.where(alive, next_node, 0)
        if not alive.any():
            break
    returns = deepest if parent_return == "deepest" else mdp.path_level(final)
    columns = (np.stack(column, axis=-1) for column in zip(*steps, strict=True))
    node, action, next_node, done, valid = columns
    return Episodes(node, action, next_node, done, valid, returns.astype(np.float64))


class LaneLearner:
    """``len(seeds)`` independent tabular learners of one method on one tree."""

    def __init__(
        self,
        config: ToyConfig,
        method: str,
        seeds: np.ndarray,
        policy_lrs: np.ndarray | None = None,
    ) -> None:
        check_method(method)
        self.config = config
        self.method = method
        self.mdp = make_tree(config)
        self.n_lanes = len(seeds)
        lr = np.full(self.n_lanes, config.policy_lr) if policy_lrs is None else policy_lrs
        self.policy_lr = np.asarray(lr, dtype=np.float64)[:, None, None]
        self.lanes = np.arange(self.n_lanes)[:, None]
        self.tables = Tables(
            self.mdp.n_internal,
            self.mdp.n_actions,
            config.init_q,
            config.init_reward,
            config.init_logit,
        )
        demo = self.mdp.expert_demo()
        self.expert_state = self.tables.add(self.lanes, demo.node[None, :])
        self.expert_next = np.where(demo.done, -1, np.roll(self.expert_state, -1, axis=1))
        self.expert_next_action = np.maximum(demo.next_action, 0)
        self.expert_done = demo.done
        self.replay = Replay(self.n_lanes, config.rollouts * self.mdp.horizon * 16)
        self.train_streams = Streams(seeds, stream=0)
        self.eval_streams = Streams(seeds, stream=1)
        self.exact_return = not config.parent_action

    # ---- one iteration -------------------------------------------------------------------

    def iteration(self) -> None:
        if self.method == "bc":
            for _ in range(self.config.sac_updates):
                self.bc_update()
            return
        self.reward_update(*self.collect())
        for _ in range(self.config.sac_updates):
            self.sac_update()

    def collect(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fresh learner episodes: register their states, add them to the replay buffer, and
        return their (state rows, actions, valid) for the reward update."""
        c = self.config
        ep = run_episodes(self.mdp, self.tables, c.rollouts, self.train_streams, c.parent_return)
        lanes = np.broadcast_to(self.lanes[:, :, None], ep.node.shape)
        rows = np.full(ep.node.shape, -1)
        rows[ep.valid] = self.tables.add(lanes[ep.valid], ep.node[ep.valid])
        inner = ep.valid & ~ep.done
        next_rows = np.full(ep.node.shape, -1)
        next_rows[inner] = self.tables.add(lanes[inner], ep.next_node[inner])
        flat = (self.n_lanes, -1)
        self.replay.extend(
            ep.valid.reshape(flat),
            state=rows.reshape(flat),
            action=ep.action.reshape(flat),
            next_state=next_rows.reshape(flat),
            done=ep.done.reshape(flat),
        )
        return rows, ep.action, ep.valid

    def reward_update(self, rows: np.ndarray, actions: np.ndarray, valid: np.ndarray) -> None:
        """Eq. 14 on the demonstration's pairs and this iteration's learner pairs."""
        c = self.config
        n_actions = self.mdp.n_actions
        learner_pairs = (rows * n_actions + actions)[valid]
        expert_pairs = (self.expert_state * n_actions + LEFTMOST).ravel()
        if c.reward_weighting == "indicator":
            learner_pairs = np.unique(learner_pairs)
        learner_weight = 1.0 / c.rollouts if c.reward_weighting == "per_trajectory" else 1.0
        flat = self.tables.reward.reshape(-1)
        np.add.at(flat, expert_pairs, updates.reward_step(1.0, 0.0, c.reward_lr))
        np.add.at(flat, learner_pairs, updates.reward_step(0.0, learner_weight, c.reward_lr))

    # ---- batches ---------------------------------------------------------------------------

    def sample_batch(self, expert_fraction: float) -> dict[str, np.ndarray]:
        """A batch per lane: ``recipes.erb_split`` expert transitions first, then learner ones,
        each drawn uniformly with replacement from that lane's data."""
        n_expert, n_learner = recipes.erb_split(self.config.batch_size, expert_fraction)
        u = self.train_streams.uniform(self.config.batch_size)
        i_expert = (u[:, :n_expert] * self.mdp.depth).astype(np.int64)
        i_learner = (u[:, n_expert:] * self.replay.size[:, None]).astype(np.int64)
        expert = {
            "state": self.expert_state,
            "action": np.zeros_like(self.expert_state),
            "next_state": self.expert_next,
            "done": np.broadcast_to(self.expert_done, self.expert_state.shape),
        }
        batch = {
            name: np.concatenate(
                [
                    np.take_along_axis(expert[name], i_expert, axis=1),
                    np.take_along_axis(self.replay.data[name], i_learner, axis=1),
                ],
                axis=1,
            )
            for name in Replay.FIELDS
        }
        next_action = np.take_along_axis(
            np.broadcast_to(self.expert_next_action, self.expert_state.shape), i_expert, axis=1
        )
        batch["expert_next_action"] = np.pad(next_action, ((0, 0), (0, n_learner)))
        batch["is_expert"] = np.broadcast_to(np.arange(self.config.batch_size) < n_expert, u.shape)
        return batch

    def apply(self, name: str, rows: np.ndarray, steps: np.ndarray, actions=None) -> None:
        """Add per-transition ``steps`` to table ``name`` at ``rows`` (and ``actions``), combined
        as ``ToyConfig.step_normalisation`` says."""
        table = getattr(self.tables, name)
        n_actions = self.mdp.n_actions
        how = self.config.step_normalisation
        if actions is None:  # a whole row of logits per transition
            index, values = rows.ravel(), steps.reshape(-1, n_actions)
        else:
            index, values = (rows * n_actions + actions).ravel(), steps.ravel()
            table = table.reshape(-1)
        if how == "mean":
            values = values / self.config.batch_size
        elif how == "distinct":
            index, inverse, counts = np.unique(index, return_inverse=True, return_counts=True)
            summed = np.zeros((len(index), *values.shape[1:]))
            np.add.at(summed, inverse, values)
            values = summed / counts.reshape(-1, *([1] * (values.ndim - 1)))
        np.add.at(table, index, values)

    # ---- the updates -----------------------------------------------------------------------

    def sac_update(self) -> None:
        """One SAC update: the critic step (Eq. 9/11), then the policy step (Eq. 13)."""
        c = self.config
        fraction = 0.0 if self.method == "maxentirl" else c.expert_fraction
        b = self.sample_batch(fraction)
        t = self.tables
        q_next = t.q[np.maximum(b["next_state"], 0)]
        logits_next = t.logits[np.maximum(b["next_state"], 0)]
        sampled = updates.sample_actions(logits_next, self.train_streams.uniform(c.batch_size))
        q_sa = t.q[b["state"], b["action"]]
        target = updates.critic_targets(
            reward=t.reward[b["state"], b["action"]],
            done=b["done"].astype(np.float64),
            q_next=q_next,
            logits_next=logits_next,
            sampled_next=sampled,
            expert_next=b["expert_next_action"],
            use_eqb=b["is_expert"] & ~b["done"] & (self.method == "erb+eqb"),
            gamma=c.gamma,
            alpha=c.alpha,
            alpha_expert=c.alpha_expert,
            keep_eqb_entropy=c.eqb_entropy == "kept",
        )
        self.apply("q", b["state"], updates.td_step(q_sa, target, c.q_lr), b["action"])
        states = b["state"]
        if not c.policy_on_expert_states:  # the learner part of the batch only
            states = states[:, recipes.erb_split(c.batch_size, fraction)[0] :]
        gradient = updates.policy_gradient(t.logits[states], t.q[states], c.alpha)
        self.apply("logits", states, self.policy_lr * gradient)

    def bc_update(self) -> None:
        """Behaviour cloning: one ascent step on log pi(a_E|s_E) over a batch of expert pairs."""
        b = self.sample_batch(1.0)
        gradient = updates.bc_gradient(self.tables.logits[b["state"]], b["action"])
        self.apply("logits", b["state"], self.policy_lr * gradient)

    # ---- evaluation ------------------------------------------------------------------------

    def true_return(self) -> tuple[np.ndarray, np.ndarray]:
        """The true return of each lane's policy and its standard error (0 where exact).

        Without the parent action it is exact: the learner earns level k's reward iff its first
        k + 1 executed actions are leftmost, so E[return] = sum_k prod_{j <= k} p_j with
        p_j = (1 - shaky) pi(0|path node j) + shaky / n_actions. With the parent action it is a
        Monte-Carlo mean over ``eval_episodes`` episodes.
        """
        if self.exact_return:
            pi_left = np.exp(updates.log_softmax(self.tables.logits[self.expert_state]))[..., 0]
            p = (1 - self.mdp.shaky) * pi_left + self.mdp.shaky / self.mdp.n_actions
            return np.cumprod(p, axis=1).sum(axis=1), np.zeros(self.n_lanes)
        c = self.config
        r = run_episodes(self.mdp, self.tables, c.eval_episodes, self.eval_streams, c.parent_return)
        se = r.returns.std(axis=1, ddof=1) / np.sqrt(c.eval_episodes) if c.eval_episodes > 1 else 0
        return r.returns.mean(axis=1), np.broadcast_to(se, (self.n_lanes,))
