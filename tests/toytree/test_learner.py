"""The tabular learner: ERB batches, determinism, the true return, snapshots, memory."""

import numpy as np
import pytest

from toytree import METHODS, ToyConfig, expert_return, learning_curves, train
from toytree.learner import LaneLearner, episode_uniforms, run_episodes
from toytree.qtables import Replay
from toytree.runs import train_lanes

SMALL = ToyConfig(branching=4, depth=4, iterations=12, sac_updates=2, rollouts=4)


@pytest.mark.parametrize(
    "method, fraction, n_expert",
    [("erb", 0.5, 50), ("erb", 0.3, 30), ("erb+eqb", 0.5, 50), ("maxentirl", 0.5, 0)],
)
def test_erb_batch_composition(method, fraction, n_expert):
    config = SMALL.with_(expert_fraction=fraction)
    learner = LaneLearner(config, method, np.arange(3))
    for _ in range(3):
        learner.iteration()
    scale, offset = learner.slot_sampling()
    slots = (np.random.default_rng(0).random(scale.shape) * scale).astype(np.int64) + offset
    batch = np.take(learner.replay.data.reshape(-1, 4), slots.ravel(), axis=0).reshape(3, 100, 4)
    expert, learner_part = batch[:, :n_expert], batch[:, n_expert:]
    for lane in range(3):
        # expert slots hold the lane's own demonstration; learner slots its own transitions
        assert set(expert[lane, :, Replay.STATE]) <= set(learner.expert_state[lane])
        assert (expert[lane, :, Replay.ACTION] == 0).all()
        own = learner.replay.data[lane, learner.replay.n_expert : learner.replay.size[lane]]
        assert {tuple(x) for x in learner_part[lane]} <= {tuple(x) for x in own}
    assert learner_part.shape[1] == 100 - n_expert


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_bit_identical_whatever_runs_beside_it(method):
    alone = learning_curves(SMALL, method, [3])
    again = train_lanes(SMALL, method, [3])[0]  # recomputed, not the cached copy
    together = learning_curves(SMALL, method, [7, 3, 1])
    assert np.array_equal(alone, again) and np.array_equal(alone[0], together[1])
    assert not np.array_equal(together[0], together[1])  # other seeds differ
    assert alone.shape == (1, SMALL.iterations + 1)


def test_methods_side_by_side_match_methods_alone():
    methods = ["erb+eqb", "maxentirl", "erb"]
    mixed = train_lanes(SMALL, methods, [2, 2, 2], policy_lrs=[1e-2, 1e-3, 1e-4])[0]
    for lane, (method, lr) in enumerate(zip(methods, [1e-2, 1e-3, 1e-4], strict=True)):
        alone = train_lanes(SMALL.with_(policy_lr=lr), method, [2])[0][0]
        assert np.array_equal(mixed[lane], alone)
    with pytest.raises(ValueError, match="bc"):
        LaneLearner(SMALL, ["bc", "erb"], np.arange(2))


def test_exact_return_matches_monte_carlo():
    config = SMALL.with_(shaky=0.3)
    learner = LaneLearner(config, "erb", np.arange(2))
    for _ in range(12):
        learner.iteration()
    exact, se = learner.true_return()
    assert (se == 0).all()
    episodes = run_episodes(
        learner.mdp,
        learner.tables,
        episode_uniforms(learner.mdp, learner.eval_u._streams, 20_000).next(),
        "deepest",
    )
    assert episodes.returns.mean(axis=1) == pytest.approx(exact, abs=0.03)


def test_uniform_policy_return_and_expert():
    # before learning the policy is uniform: sum_k b^-(k+1)
    assert learning_curves(SMALL, "erb", [0])[0, 0] == pytest.approx(
        sum(4.0 ** -(k + 1) for k in range(4))
    )
    assert expert_return(SMALL) == 4.0


def test_monte_carlo_return_with_parent_action_has_standard_error():
    result = train(SMALL.with_(shaky=0.2, parent_action=True, eval_episodes=50), "erb", 0)
    assert (result.return_se > 0).any() and result.returns.shape == (SMALL.iterations + 1,)
    assert (result.returns >= 0).all() and (result.returns <= 4).all()


def test_snapshots_show_the_tables_and_policy():
    result = train(SMALL, "erb+eqb", 0, snapshot_iterations=(0, 12))
    first, last = result.snapshots[0], result.snapshots[12]
    assert first.nodes.tolist() == [0, 1, 5, 21]  # only the demonstration's states so far
    assert first.policy([0, 3, 77]) == pytest.approx(np.full((3, 4), 0.25))
    assert len(last.nodes) > 4 and (last.reward[0, 0] > 0)  # expert pair's reward went up
    assert last.policy([0])[0, 0] > 0.25
    assert last.values("q", [0]).shape == (1, 4)


def test_memory_grows_with_visited_states_only():
    config = ToyConfig(branching=15, iterations=3, sac_updates=1)
    learner = LaneLearner(config, "maxentirl", np.arange(2))
    for _ in range(3):
        learner.iteration()
    rows = learner.tables.n_rows
    assert rows <= 1 + 2 * (6 + 3 * config.rollouts * 6)  # visited states, not 813,616 nodes
    assert learner.tables.q.nbytes < 2e6 and learner.tables.index.nbytes == 4 * 2 * 813_616


def test_eqb_without_next_action_is_erb_bit_for_bit():
    """The EQB study's plumbing identity: with no a'_E, EQB's rows get SAC's target."""
    c = ToyConfig(iterations=30, seeds=2, branching=4, depth=3)
    erb = learning_curves(c, "erb", [0, 1])
    ident = learning_curves(c.with_(eqb_without_next_action=True), "erb+eqb", [0, 1])
    np.testing.assert_array_equal(erb, ident)
    assert not np.array_equal(erb, learning_curves(c, "erb+eqb", [0, 1]))


@pytest.mark.parametrize(
    "variant",
    ["soft-max-minus-log2", "hard-max", "entropy-kept", "policy-entropy-kept", "sac-plus-bonus"],
)
def test_eqb_value_variants_change_the_curves(variant):
    c = ToyConfig(iterations=30, seeds=2, branching=4, depth=3)
    paper = learning_curves(c, "erb+eqb", [0, 1])
    other = learning_curves(c.with_(eqb_value=variant), "erb+eqb", [0, 1])
    assert np.isfinite(other).all() and not np.array_equal(paper, other)


def test_unknown_eqb_value_is_refused():
    with pytest.raises(ValueError, match="eqb-value must be one of"):
        ToyConfig(eqb_value="max")
