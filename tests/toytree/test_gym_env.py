"""The tree as a gymnasium env: registration, spaces, the env checkers, seeding."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import toytree  # noqa: F401  (registers toytree/Tree-v0)
from toytree.gym_env import ENV_ID, TreeEnv


def test_make_builds_the_tree_with_its_knobs():
    env = gym.make(ENV_ID, branching=3, depth=2, shaky=0.2, parent_action=True)
    assert env.action_space == gym.spaces.Discrete(4)
    assert env.observation_space == gym.spaces.Discrete(1 + 3 + 9)
    obs, info = env.reset(seed=0)
    assert obs == 0 and info == {"level": 0}


def test_gymnasium_env_checker_passes():
    check_env(gym.make(ENV_ID, branching=3, depth=3, shaky=0.2, parent_action=True).unwrapped)


def test_stable_baselines3_env_checker_passes():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(TreeEnv(branching=3, depth=3), warn=True)


def test_expert_walk_earns_depth_and_terminates_at_the_leaf():
    env = TreeEnv(branching=4, depth=3)
    env.reset(seed=1)
    total, terminated = 0.0, False
    while not terminated:
        obs, reward, terminated, truncated, _ = env.step(0)
        total += reward
        assert not truncated
    assert total == 3.0 and obs == 1 + 4 + 16  # the leftmost leaf


def test_same_seed_same_shaky_episode():
    def episode(seed):
        env = TreeEnv(branching=3, depth=4, shaky=0.5, parent_action=True)
        env.reset(seed=seed)
        return [env.step(0)[4]["executed_action"] for _ in range(4)]

    assert episode(3) == episode(3)
    assert any(episode(s) != episode(3) for s in range(4, 10))


def test_bad_knob_is_a_one_line_error():
    with pytest.raises(ValueError, match="branching must be an integer >= 2"):
        gym.make(ENV_ID, branching=1)


def test_off_the_shelf_dqn_runs_on_the_tree():
    from stable_baselines3 import DQN

    model = DQN("MlpPolicy", TreeEnv(branching=3, depth=2), learning_starts=10, seed=0)
    model.learn(total_timesteps=50)
    action, _ = model.predict(np.int64(0), deterministic=True)
    assert 0 <= int(action) < 3


def test_path_observation_names_the_node_by_its_actions():
    env = TreeEnv(observation="path", branching=3, depth=3, parent_action=True)
    assert env.observation_space == gym.spaces.MultiDiscrete([4, 4, 4])
    obs, _ = env.reset(seed=0)
    assert obs.tolist() == [3, 3, 3]  # the root: no action taken yet
    assert env.step(2)[0].tolist() == [2, 3, 3]  # node 3, the root's rightmost child
    assert env.step(1)[0].tolist() == [2, 1, 3]  # node 3 * 3 + 1 + 1 = 11
    assert env.step(3)[0].tolist() == [2, 3, 3]  # the parent action: back to node 3
    # every node of the tree has its own path, and the path rebuilds the heap index
    paths = {tuple(env.observe(node)) for node in range(env.tree.n_nodes)}
    assert len(paths) == env.tree.n_nodes == 1 + 3 + 9 + 27
    assert env.observe(1 + 3 + 9).tolist() == [0, 0, 0]  # the leftmost leaf


def test_path_observation_passes_the_env_checkers():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    knobs = dict(branching=3, depth=3, shaky=0.2, parent_action=True)
    check_env(gym.make(ENV_ID, observation="path", **knobs).unwrapped)
    sb3_check_env(TreeEnv(observation="path", branching=10, depth=6), warn=True)
    with pytest.raises(ValueError, match="observation must be one of"):
        TreeEnv(observation="pixels")


def test_off_the_shelf_dqn_curve_on_the_learners_step_budget():
    from toytree import ToyConfig
    from toytree.off_the_shelf import dqn_true_reward_curve, learner_env_steps

    # notebook 1's budget: 300 iterations of 10 rollouts of the 6 steps to a leaf
    assert learner_env_steps(ToyConfig(iterations=300)) == 18_000
    with pytest.raises(ValueError, match="plain tree"):
        learner_env_steps(ToyConfig(shaky=0.2))
    small = ToyConfig(branching=3, depth=2)
    curve = dqn_true_reward_curve(small, steps=300, seed=0, evaluations=3)
    assert curve.steps.tolist() == [100, 200, 300]
    assert curve.returns.shape == (3,) and set(curve.returns) <= {0.0, 1.0, 2.0}
    again = dqn_true_reward_curve(small, steps=300, seed=0, evaluations=3)
    assert again.returns.tolist() == curve.returns.tolist()  # seeded
