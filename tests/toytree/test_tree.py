"""TreeMDP: heap layout, Gymnasium-style episodes, the parent action, shaky-hands statistics."""

import numpy as np
import pytest

from toytree import TreeMDP


def test_heap_layout_and_sizes():
    mdp = TreeMDP(branching=10, depth=6)
    assert mdp.n_internal == 111_111  # (10**6 - 1) / 9 inner nodes, as in REFERENCE.md
    assert TreeMDP(branching=15, depth=6).n_internal == 813_616
    assert mdp.next_node(np.array([0, 0, 1]), np.array([0, 9, 2])).tolist() == [1, 10, 13]
    assert mdp.level(np.array([0, 1, 10, 11, 110, 111_110, 111_111])).tolist() == [
        0,
        1,
        1,
        2,
        2,
        5,
        6,
    ]
    # leftmost path 0, 1, 11, 111, ...; node 12 (second child of 1) hangs off it at level 1
    assert mdp.path_level(np.array([0, 1, 11, 12, 2, 111_111])).tolist() == [0, 1, 2, 1, 0, 6]


def test_parent_action_climbs_and_stays_at_root():
    mdp = TreeMDP(branching=3, depth=3, parent_action=True)
    assert mdp.n_actions == 4
    assert mdp.next_node(np.array([0, 1, 5, 12]), np.array([3, 3, 3, 3])).tolist() == [0, 0, 1, 3]


def test_episode_reward_and_termination():
    env = TreeMDP(branching=2, depth=3)
    assert env.reset(seed=0) == (0, {"level": 0})
    rewards = []
    for action in (0, 0, 1):
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
    assert rewards == [1.0, 1.0, 0.0] and terminated and not truncated and obs == 2 * 3 + 2
    with pytest.raises(RuntimeError):
        env.step(0)


def test_reward_cannot_be_farmed_by_going_up_and_down():
    env = TreeMDP(branching=2, depth=3, parent_action=True, horizon=8)
    env.reset(seed=0)
    # down-left (paid), up, down-left again (not paid: level 0 was passed), up, down, down, down
    total, done = 0.0, False
    for action in (0, 2, 0, 2, 0, 0, 0):
        _, reward, terminated, truncated, _ = env.step(action)
        total += reward
        done = terminated or truncated
    assert total == 3.0 and done  # the deepest path level reached, never more than depth


def test_truncation_at_horizon():
    env = TreeMDP(branching=2, depth=2, parent_action=True, horizon=3)
    env.reset()
    outcomes = [env.step(2)[2:4] for _ in range(3)]  # stay at the root three times
    assert outcomes == [(False, False), (False, False), (False, True)]


def test_shaky_hands_statistics():
    mdp = TreeMDP(branching=4, depth=2, shaky=0.2, parent_action=True)  # 5 actions
    rng = np.random.default_rng(0)
    n = 200_000
    executed = mdp.executed_action(np.full(n, 1), rng.random(n), rng.random(n))
    share = np.bincount(executed, minlength=5) / n
    # the chosen action survives with 1 - p + p/A; each other action appears with p/A
    assert share[1] == pytest.approx(0.8 + 0.2 / 5, abs=0.004)
    assert share[[0, 2, 3, 4]] == pytest.approx([0.04] * 4, abs=0.003)


def test_shaky_hands_through_step_and_clean_expert():
    env = TreeMDP(branching=3, depth=1, shaky=0.5)
    env.reset(seed=1)
    slips = 0
    for _ in range(4000):
        env.reset()
        slips += env.step(0)[4]["executed_action"] != 0
    assert slips / 4000 == pytest.approx(0.5 * 2 / 3, abs=0.03)
    demo = env.expert_demo()  # the expert's demonstration is clean whatever shaky is
    assert demo.action.tolist() == [0] and demo.done.tolist() == [True]


def test_expert_demo_carries_next_expert_action():
    demo = TreeMDP(branching=10, depth=3).expert_demo()
    assert demo.node.tolist() == [0, 1, 11] and demo.next_node.tolist() == [1, 11, 111]
    assert demo.next_action.tolist() == [0, 0, -1] and demo.done.tolist() == [False, False, True]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"branching": 1}, "branching"),
        ({"depth": 0}, "depth"),
        ({"shaky": 1.0}, "shaky"),
        ({"shaky": -0.1}, "shaky"),
        ({"horizon": 3, "depth": 6}, "horizon"),
    ],
)
def test_invalid_knobs(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TreeMDP(**kwargs)


def test_absorbing_leaf_by_hand():
    """b = 2, depth 2, horizon 4: the expert walks 0 -> 1 -> 3 and stays at leaf 3."""
    from toytree.errors import ConfigError

    mdp = TreeMDP(branching=2, depth=2, parent_action=True, horizon=4, absorbing_leaf=True)
    demo = mdp.expert_demo()
    assert demo.node.tolist() == [0, 1, 3, 3] and demo.next_node.tolist() == [1, 3, 3, 3]
    assert demo.action.tolist() == [0, 0, 0, 0] and demo.next_action.tolist() == [0, 0, 0, 0]
    assert not demo.done.any()
    # every action at a leaf stays there, pays no true reward and ends nothing
    nodes, actions = np.array([3, 3, 3, 4]), np.array([0, 1, 2, 0])
    next_nodes, rewards, terminated, _ = mdp.step_batch(nodes, actions, np.array([2, 2, 2, 2]))
    assert next_nodes.tolist() == [3, 3, 3, 4] and rewards.tolist() == [0, 0, 0, 0]
    assert not terminated.any()
    assert mdp.n_states == mdp.n_nodes == 7
    mdp.reset(seed=0)
    steps = [mdp.step(0) for _ in range(4)]
    assert [s[1] for s in steps] == [1.0, 1.0, 0.0, 0.0]
    assert [s[2] for s in steps] == [False] * 4 and [s[3] for s in steps] == [False] * 3 + [True]
    with pytest.raises(ConfigError, match="absorbing-leaf needs the parent action"):
        TreeMDP(branching=2, depth=2, absorbing_leaf=True)


def test_absorbing_leaf_changes_only_the_parent_action_tree():
    from toytree import ToyConfig, learning_curves

    plain = ToyConfig(branching=3, depth=3, iterations=20, seeds=2)
    assert np.array_equal(
        learning_curves(plain, "erb", [0, 1]),
        learning_curves(plain.with_(absorbing_leaf=False), "erb", [0, 1]),
    )
    shaky = plain.with_(shaky=0.2, parent_action=True)
    assert not np.array_equal(
        learning_curves(shaky, "erb", [0, 1]),
        learning_curves(shaky.with_(absorbing_leaf=False), "erb", [0, 1]),
    )
