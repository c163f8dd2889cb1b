"""The tabular MaxEntIRL learner of Section 6, with ERB and EQB, for many lanes at once.

One iteration follows Algorithm 1: collect ``rollouts`` learner episodes with the current policy
(they become the learner pairs of the reward update and join the replay buffer), one reward
update (Eq. 16), then ``sac_updates`` SAC updates, each a critic step (Eq. 11-13) and a policy
step (Eq. 14-15) on one batch. Methods differ only in the batch and the target:

- ``maxentirl``: batches of learner transitions only, SAC targets (Eq. 11);
- ``erb``: ERB batches (``recipes.erb_split``: ``expert_fraction`` of expert transitions);
- ``erb+eqb``: ERB batches, and the EQB target (Eq. 13) on their expert transitions;
- ``bc``: no reward and no critic; the policy climbs log pi(a_E|s_E) on batches of expert pairs.

Every lane is an independent learner with its own seed (and possibly its own eta_pi); all lanes
advance together in numpy, and counter-based random streams keep each lane's numbers
independent of its neighbours.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from toytree import recipes, updates
from toytree.config import ToyConfig
from toytree.qtables import Replay, Tables
from toytree.streams import Streams, UniformBlocks
from toytree.tree import LEFTMOST, TreeMDP


def make_tree(config: ToyConfig) -> TreeMDP:
    return TreeMDP(
        config.branching,
        config.depth,
        config.shaky,
        config.parent_action,
        config.horizon,
        config.absorbing_leaf and config.parent_action,  # the plain tree has no horizon to fill
    )


@dataclass(frozen=True)
class Episodes:
    """Episodes of many agents, arrays (lanes, agents, steps): ``key`` is the Tables key of the
    state, ``valid`` marks the steps that happened; ``returns`` (lanes, agents) is the true
    return (``None`` unless asked for)."""

    key: np.ndarray
    action: np.ndarray
    next_node: np.ndarray
    done: np.ndarray
    valid: np.ndarray
    returns: np.ndarray | None


def episode_uniforms(mdp: TreeMDP, streams: Streams, n_agents: int) -> UniformBlocks:
    """The random numbers of ``run_episodes``: per step, one for the policy's choice and, with
    shaky hands, two for the slip."""
    n_steps = mdp.horizon if mdp.parent_action else mdp.depth
    return UniformBlocks(streams, (n_steps, 3 if mdp.shaky else 1, n_agents))


def run_episodes(
    mdp: TreeMDP, tables: Tables, u: np.ndarray, parent_return: str | None = None
) -> Episodes:
    """Roll out the current policies, all lanes at once, with uniforms ``u`` (lanes, steps,
    1 or 3, agents) from ``episode_uniforms``.

    Unvisited states act with the initial logits (row 0). With ``parent_return`` the true
    return of each episode is computed too (``ToyConfig.parent_return``). Without the parent
    action every episode lasts exactly ``depth`` steps, which needs no bookkeeping.
    """
    base = tables.lane_base[:, None]
    node = np.zeros((u.shape[0], u.shape[3]), dtype=np.int64)
    deepest = np.zeros_like(node)
    alive = np.ones(node.shape, dtype=bool)
    final = node
    steps = []
    for t in range(u.shape[1]):
        key = base + node
        logits = np.take(tables.logits, np.take(tables.index, key), axis=0)
        chosen = updates.sample_actions(logits, u[:, t, 0])
        action = mdp.executed_action(chosen, u[:, t, 1], u[:, t, 2]) if mdp.shaky else chosen
        if not mdp.parent_action:
            node = mdp.next_node(node, action)
            steps.append((key, action, node))
            continue
        next_node, _, done, next_deepest = mdp.step_batch(node, action, deepest)
        steps.append((key, action, next_node, done, alive))
        deepest = np.where(alive, next_deepest, deepest)
        final = np.where(alive, next_node, final)
        alive = alive & ~done
        if not alive.any():
            break
        node = np.where(alive, next_node, 0)  # finished agents park at the root
    if not mdp.parent_action:
        key, action, next_node = (np.stack(column, axis=-1) for column in zip(*steps, strict=True))
        done = np.zeros(key.shape, dtype=bool)
        done[..., -1] = True
        # without the parent action the deepest path level is that of the leaf reached
        returns = None if parent_return is None else mdp.path_level(node).astype(np.float64)
        return Episodes(key, action, next_node, done, np.ones_like(done), returns)
    columns = (np.stack(column, axis=-1) for column in zip(*steps, strict=True))
    returns = None
    if parent_return is not None:
        returns = deepest if parent_return == "deepest" else mdp.path_level(final)
        returns = returns.astype(np.float64)
    return Episodes(*columns, returns=returns)


class LaneLearner:
    """``len(seeds)`` independent tabular learners on one tree: one per lane, each with its own
    seed, eta_pi and method (any mix of maxentirl, erb and erb+eqb, or bc alone)."""

    def __init__(
        self,
        config: ToyConfig,
        method: str | Sequence[str],
        seeds: np.ndarray,
        policy_lrs: np.ndarray | None = None,
    ) -> None:
        self.config = c = config
        self.n_lanes = len(seeds)
        methods = [method] * self.n_lanes if isinstance(method, str) else list(method)
        lane_recipes = [c.recipe(name) for name in methods]  # unknown methods refused here
        if len(methods) != self.n_lanes:
            raise ValueError("one method per seed, please")
        self.is_bc = "bc" in methods
        if self.is_bc and set(methods) != {"bc"}:
            raise ValueError("bc has no critic and no reward: train it in lanes of its own")
        self.mdp = make_tree(config)
        lr = np.full(self.n_lanes, c.policy_lr) if policy_lrs is None else policy_lrs
        self.policy_lr = np.asarray(lr, dtype=np.float64)
        self.tables = Tables(
            self.n_lanes, self.mdp.n_states, self.mdp.n_actions, c.init_q, c.init_reward
        )
        demo = self.mdp.expert_demo()
        lanes = np.arange(self.n_lanes)[:, None]
        self.expert_state = self.tables.add(self.tables.keys(lanes, demo.node[None, :]))
        expert = np.zeros((self.n_lanes, len(demo.node), 4), dtype=np.int64)
        expert[..., Replay.STATE] = self.expert_state
        expert[..., Replay.ACTION] = demo.action
        expert[:, :-1, Replay.NEXT] = self.expert_state[:, 1:]
        if self.mdp.absorbing_leaf:  # the last step stays at the leaf, and is no termination
            expert[:, -1, Replay.NEXT] = self.expert_state[:, -1]
        expert[..., Replay.DONE] = demo.done
        self.replay = Replay(expert, c.rollouts * len(demo.node) * 64)
        self.n_expert = np.array(
            [recipes.erb_split(c.batch_size, r.batch_fraction)[0] for r in lane_recipes]
        )
        # per lane and slot: expert slots first (ERB), EQB on the expert slots of erb+eqb lanes
        self.expert_slot_grid = np.arange(c.batch_size) < self.n_expert[:, None]
        self.expert_slot = self.expert_slot_grid.ravel()
        lane_eqb = np.array([r.eqb for r in lane_recipes])
        self.eqb_slot = (
            (self.expert_slot_grid & lane_eqb[:, None]).ravel() if lane_eqb.any() else None
        )
        # the policy steps at every slot's state, or, if not ``policy_on_expert_states``, at
        # the learner slots only; each slot's lane sets its eta_pi
        self.slot_weight = (~self.expert_slot | c.policy_on_expert_states).astype(np.float64)
        self.slot_lr = np.repeat(self.policy_lr, c.batch_size)
        train_streams = Streams(seeds, stream=0)
        self.rollout_u = episode_uniforms(self.mdp, train_streams, c.rollouts)
        self.update_u = UniformBlocks(train_streams, (c.sac_updates, 2, c.batch_size))
        self.eval_u = episode_uniforms(self.mdp, Streams(seeds, stream=1), c.eval_episodes)

    # ---- one iteration -------------------------------------------------------------------

    def iteration(self) -> None:
        if not self.is_bc:
            self.reward_update(*self.collect())
        self.sac_updates()

    def collect(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fresh learner episodes: register their states, add them to the replay buffer, and
        return their (state rows, actions, valid) for the reward update."""
        ep = run_episodes(self.mdp, self.tables, self.rollout_u.next())
        inner = ep.valid & ~ep.done
        next_key = self.tables.lane_base[:, None, None] + ep.next_node
        n_valid = int(ep.valid.sum())
        rows = self.tables.add(np.concatenate([ep.key[ep.valid], next_key[inner]]))
        state = np.zeros(ep.key.shape, dtype=np.int64)
        state[ep.valid] = rows[:n_valid]
        next_state = np.zeros_like(state)
        next_state[inner] = rows[n_valid:]
        transitions = np.stack([state, ep.action, next_state, ep.done], axis=-1)
        flat = (self.n_lanes, -1)
        self.replay.extend(ep.valid.reshape(flat), transitions.reshape(*flat, 4))
        return state, ep.action, ep.valid

    def reward_update(self, rows: np.ndarray, actions: np.ndarray, valid: np.ndarray) -> None:
        """Eq. 16 on the demonstration's pairs and this iteration's learner pairs, weighted as
        ``ToyConfig.reward_weighting`` says."""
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

    # ---- the SAC updates -------------------------------------------------------------------

    def combine(self, index: np.ndarray, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per-transition critic ``steps`` at flat ``index``, combined as
        ``ToyConfig.step_normalisation`` says (see there), ready for ``np.add.at``."""
        how = self.config.step_normalisation
        if how == "mean":
            return index, steps / self.config.batch_size
        if how == "distinct":
            index, inverse, counts = np.unique(index, return_inverse=True, return_counts=True)
            return index, np.bincount(inverse, steps, minlength=len(index)) / counts
        return index, steps

    def sac_updates(self) -> None:
        """``sac_updates`` updates on fresh batches: a critic step (Eq. 12) then a policy step
        (Eq. 15), or for ``bc`` a behaviour-cloning step.

        The policy is evaluated once per distinct state of a batch (its states and next states):
        a batch repeats states often (every expert state about batch/12 times in ERB), and
        the policy's step at a state depends on that state only, so a state drawn k times gets
        k times its step, exactly the sum of the per-transition steps of Eq. 15."""
        u = self.update_u.next()
        scale, offset = self.slot_sampling()
        for j in range(self.config.sac_updates):
            self.sac_update((u[:, j, 0] * scale).astype(np.int64) + offset, u[:, j, 1].ravel())

    def sac_update(self, slots: np.ndarray, u_next: np.ndarray) -> np.ndarray:
        """One update on the batch at flat replay rows ``slots`` (lanes, batch_size), with
        uniforms ``u_next`` for the sampled next actions; returns the batch."""
        t = self.tables
        size = slots.size
        batch = np.take(self.replay.data.reshape(-1, 4), slots.ravel(), axis=0)
        state = batch[:, Replay.STATE]
        if self.is_bc:
            rows, inverse = t.distinct(state)
        else:
            rows, inverse = t.distinct(np.concatenate([state, batch[:, Replay.NEXT]]))
        pi, logp = updates.softmax_parts(np.take(t.logits, rows, axis=0))
        if not self.is_bc:
            self.critic_step(batch, u_next, pi, logp, inverse[size:])
        self.policy_step(rows, inverse[:size], pi, logp)
        return batch

    def slot_sampling(self) -> tuple[np.ndarray, np.ndarray]:
        """How uniforms map to flat replay rows this iteration: slot = floor(u * scale) + offset.
        Per lane the first ``recipes.erb_split`` slots draw uniformly from the demonstration,
        the others uniformly from that lane's learner transitions (with replacement)."""
        n_demo = self.replay.n_expert
        learner = (self.replay.size - n_demo)[:, None]
        scale = np.where(self.expert_slot_grid, n_demo, learner).astype(np.float64)
        lane_start = (np.arange(self.n_lanes) * self.replay.capacity)[:, None]
        return scale, lane_start + np.where(self.expert_slot_grid, 0, n_demo)

    def policy_step(self, rows: np.ndarray, inverse: np.ndarray, pi, logp) -> None:
        """Eq. 15 (or the BC step) at the batch's states. ``rows`` are the batch's distinct
        table rows with their policy ``pi`` and ``log pi``; ``inverse[k]`` is the position in
        ``rows`` of slot k's state."""
        c = self.config
        t = self.tables
        weight = np.bincount(inverse, self.slot_weight, minlength=len(rows))
        if c.step_normalisation == "distinct":  # one step per distinct state
            weight = (weight > 0).astype(np.float64)
        elif c.step_normalisation == "mean":
            weight = weight / c.batch_size
        lr = np.zeros(len(rows))
        lr[inverse] = self.slot_lr
        stepped = np.flatnonzero(weight)
        pi, logp, changed = pi[stepped], logp[stepped], rows[stepped]
        if self.is_bc:
            gradient = updates.bc_gradient(pi, LEFTMOST)
        else:
            gradient = updates.policy_gradient_at(pi, logp, np.take(t.q, changed, axis=0), c.alpha)
        step = (lr[stepped] * weight[stepped])[:, None] * gradient
        t.logits[changed] = np.take(t.logits, changed, axis=0) + step  # rows are distinct

    def critic_step(self, batch: np.ndarray, u_next: np.ndarray, pi, logp, inverse) -> None:
        """Eq. 12 on a batch (rows of replay data), with the SAC target (Eq. 11) or, on the
        expert transitions of ``erb+eqb``, the EQB target (Eq. 13). ``pi``, ``logp`` are the
        policy at the batch's distinct rows and ``inverse[k]`` the position of slot k's next
        state among them."""
        c = self.config
        t = self.tables
        n_actions = self.mdp.n_actions
        state, action, next_state, done = (batch[:, k] for k in range(4))
        cdf = np.cumsum(pi, axis=1)
        cdf[:, -1] = np.inf  # rounding must never let u pass the last action
        sampled = np.argmin(np.take(cdf, inverse, axis=0) < u_next[:, None], axis=1)
        logp_flat = logp.reshape(-1)
        logp_sampled = logp_flat[inverse * n_actions + sampled]
        q_flat = t.q.reshape(-1)
        sa = state * n_actions + action
        eqb = self.eqb_slot is not None
        use_eqb = self.eqb_slot & (done == 0) if eqb else None
        logp_expert = None  # log pi(a'_E|s'): only the entropy-kept value reads it
        if eqb and c.eqb_value == "entropy-kept":
            logp_expert = logp_flat[inverse * n_actions + LEFTMOST]
        if eqb and c.eqb_without_next_action:
            use_eqb = np.zeros_like(use_eqb)
        target = updates.critic_targets(
            reward=t.reward.reshape(-1)[sa],
            done=done.astype(np.float64),
            q_sampled=q_flat[next_state * n_actions + sampled],
            logp_sampled=logp_sampled,
            q_expert=q_flat[next_state * n_actions + LEFTMOST] if eqb else None,
            logp_expert=logp_expert,
            use_eqb=use_eqb,
            gamma=c.resolved_gamma,
            alpha=c.alpha,
            alpha_expert=c.alpha_expert,
            eqb_value=c.eqb_value,
        )
        index, steps = self.combine(sa, updates.td_step(q_flat[sa], target, c.q_lr))
        np.add.at(q_flat, index, steps)

    # ---- evaluation ------------------------------------------------------------------------

    def true_return(self) -> tuple[np.ndarray, np.ndarray]:
        """The true return of each lane's policy and its standard error (0 where exact).

        Without the parent action it is exact: the learner earns level k's reward iff its first
        k + 1 executed actions are leftmost, so E[return] = sum_k prod_{j <= k} p_j with
        p_j = (1 - shaky) pi(0|path node j) + shaky / n_actions. With the parent action it is a
        Monte-Carlo mean over ``eval_episodes`` episodes.
        """
        if not self.mdp.parent_action:
            weights = np.exp(self.tables.logits[self.expert_state])
            pi_left = weights[..., LEFTMOST] / updates.row_sum(weights)
            p = (1 - self.mdp.shaky) * pi_left + self.mdp.shaky / self.mdp.n_actions
            return np.cumprod(p, axis=1).sum(axis=1), np.zeros(self.n_lanes)
        c = self.config
        episodes = run_episodes(self.mdp, self.tables, self.eval_u.next(), c.parent_return)
        returns = episodes.returns
        se = returns.std(axis=1, ddof=1) / np.sqrt(c.eval_episodes) if c.eval_episodes > 1 else 0
        return returns.mean(axis=1), np.broadcast_to(se, (self.n_lanes,))
