"""Environments, seeded resets, evaluation and fixed-horizon learner rollouts.

Every reset gets its own seed drawn from (run seed, stream, episode number), so any episode can
be replayed from a checkpoint without saving the simulator's random state.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np

from toytree.errors import UserError

Policy = Callable[[np.ndarray], np.ndarray]

STREAM_TRAIN, STREAM_LEARNER, STREAM_EVAL_DET, STREAM_EVAL_STOCH, STREAM_DEMOS = range(5)


# The paper's tasks as f-IRL ran them, where gymnasium's v5 default differs. f-IRL's Ant-v2 had
# 111 observation entries, but under MuJoCo 2.x its 84 contact-force entries (cfrc_ext) were
# always zero (openai/gym issue 1541), so its learners saw 27 informative entries. v5 computes
# those forces and observes them by default (105 entries); we leave them out, as f-IRL's runs
# effectively did. The reward keeps v5's small contact cost.
ENV_OPTIONS: dict[str, dict[str, object]] = {
    "Ant-v5": {"include_cfrc_ext_in_observation": False},
}


def make_env(env_id: str) -> gym.Env:
    """A gymnasium env with its time limit and the options of ``ENV_OPTIONS``; a bad id is a
    UserError (one line, exit 2)."""
    try:
        env = gym.make(env_id, **ENV_OPTIONS.get(env_id, {}))
    except gym.error.Error as e:
        raise UserError(f"unknown env id {env_id!r}: {e}") from None
    if not isinstance(env.action_space, gym.spaces.Box):
        raise UserError(f"{env_id} has no continuous action space")
    return env


def episode_seed(seed: int, stream: int, episode: int) -> int:
    return int(np.random.SeedSequence([seed, stream, episode]).generate_state(1)[0])


def dims(env: gym.Env) -> tuple[int, int, float]:
    return (
        env.observation_space.shape[0],
        env.action_space.shape[0],
        float(env.action_space.high[0]),
    )


def run_episode(
    env: gym.Env,
    policy: Policy,
    seed: int,
    after_step: Callable[[gym.Env, dict], None] | None = None,
) -> tuple[float, int]:
    """Return and length of one episode (until termination or the time limit).

    ``after_step(env, info)``, if given, is called after every step, so that a caller can read
    the simulator's state along the way (``posture`` reads the torso's pitch).
    """
    obs, _ = env.reset(seed=seed)
    total, steps, done = 0.0, 0, False
    while not done:
        obs, r, terminated, truncated, info = env.step(policy(obs))
        total += float(r)
        steps += 1
        done = terminated or truncated
        if after_step is not None:
            after_step(env, info)
    return total, steps


def evaluate(
    env: gym.Env,
    act: Callable[[np.ndarray, np.random.Generator | None], np.ndarray],
    seed: int,
    episodes: int,
    index: int,
) -> dict[str, float]:
    """Deterministic and stochastic returns (mean, std) over ``episodes`` episodes each.

    ``index`` numbers the evaluation so each one sees fresh but reproducible start states.
    """
    out: dict[str, float] = {}
    for name, stream in (("det", STREAM_EVAL_DET), ("stoch", STREAM_EVAL_STOCH)):
        rng = None if name == "det" else np.random.default_rng([seed, stream, index])
        returns = [
            run_episode(
                env, lambda o, g=rng: act(o, g), episode_seed(seed, stream, index * episodes + k)
            )[0]
            for k in range(episodes)
        ]
        out[f"{name}_return_mean"] = float(np.mean(returns))
        out[f"{name}_return_std"] = float(np.std(returns))
    return out


def fixed_horizon_states(
    env: gym.Env, policy: Policy, seed: int, horizon: int
) -> tuple[np.ndarray, float]:
    """States s_0..s_{T-1} of one trajectory of exactly ``horizon`` states, and its true return.

    As in f-IRL's fixed-horizon wrapper, after termination the terminal state is repeated (and
    earns no true reward), so every trajectory holds ``horizon`` states (horizon <= time limit).
    """
    obs, _ = env.reset(seed=seed)
    states = np.empty((horizon, len(obs)), np.float32)
    total = 0.0
    for t in range(horizon):
        states[t] = obs
        obs, r, terminated, truncated, _ = env.step(policy(obs))
        total += float(r)
        if terminated or truncated:
            states[t + 1 :] = obs
            break
    return states, total
