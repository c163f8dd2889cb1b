"""Demonstrations as Minari datasets: ``demos --export-minari NAME`` and ``--demos minari:NAME``.

A Minari episode of T steps holds T + 1 observations (s_0..s_T) and T actions, rewards,
terminations and truncations, so ``next_obs`` and, inside an episode, a'_E (the next row's
action) follow from the episode structure. What does not follow is a'_E of the last step: a
truncated demo episode stores the expert's action at s_T (``mujoco_exp.demos``). It is kept
in two per-observation ``infos`` arrays (T + 1 rows, aligned with the observations, as
Minari's DataCollector aligns infos):

    infos["expert_action"]      (T + 1, act_dim)  the expert's action at s_t (zeros where none)
    infos["has_expert_action"]  (T + 1,)          True for t < T; at s_T whether a'_E exists

A dataset without them (one made elsewhere) imports with has_next_action = False on the last
step of every episode: SAC's target there instead of EQB's (after a termination nothing is
lost, since d = 1). The expert's deterministic return is the dataset's ``ref_max_score``
(``ref_min_score`` is Minari's own random-policy estimate), and this project's whole
``NAME.json`` rides along in the metadata under ``mujoco_exp_demos``.

Datasets live under ``MINARI_DATASETS_PATH`` (default ``~/.minari/datasets``).
"""

from __future__ import annotations

import json
import shutil
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np

from mujoco_exp.demos_file import FIELDS, check_demos, read_demos_file
from mujoco_exp.envs import STREAM_DEMOS, episode_seed, make_env
from toytree.errors import UserError

METADATA_KEY = "mujoco_exp_demos"
RANDOM_SCORE_EPISODES = 20  # Minari's ref_min_score: a random policy's mean return over these


def check_new_dataset_id(dataset_id: str) -> None:
    """Refuse (before any rollout) a malformed Minari id or one that already exists."""
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.storage.datasets_root_dir import get_dataset_path

    try:
        parse_dataset_id(dataset_id)
    except (ValueError, TypeError):  # minari 0.5.4 raises TypeError when -vN is missing
        raise UserError(
            f"--export-minari {dataset_id!r}: a Minari id is (namespace/)name-vN, e.g. "
            "mujoco_exp/hopper/expert-v0"
        ) from None
    if get_dataset_path(dataset_id).exists():
        raise UserError(f"Minari dataset {dataset_id} exists already at {get_dataset_path()}")


def export_minari(demos_path: str, dataset_id: str) -> str:
    """Write the demo file ``demos_path`` (with its ``NAME.json``) as the Minari dataset
    ``dataset_id``; returns the dataset's folder."""
    import minari
    from minari.data_collector import EpisodeBuffer
    from minari.storage.datasets_root_dir import get_dataset_path

    check_new_dataset_id(dataset_id)
    data = read_demos_file(demos_path)
    meta_path = Path(demos_path).with_suffix(".json")
    if not meta_path.is_file():
        raise UserError(f"demos {demos_path} have no {meta_path.name} beside them (env id)")
    meta = json.loads(meta_path.read_text())
    env = make_env(meta["env"])
    space = env.action_space
    check_demos(
        data, demos_path, meta["env"], env.observation_space.shape[0], space.low, space.high
    )
    buffers = []
    for ep in range(int(data["episode"].max()) + 1 if len(data["obs"]) else 0):
        rows = {k: v[data["episode"] == ep] for k, v in data.items()}
        _check_one_episode(rows, demos_path, ep)
        has_last = rows["has_next_action"][-1:]
        buffers.append(
            EpisodeBuffer(
                seed=episode_seed(meta["seed"], STREAM_DEMOS, ep) if "seed" in meta else None,
                observations=np.concatenate([rows["obs"], rows["next_obs"][-1:]]),
                actions=rows["actions"],
                rewards=rows["rewards"],
                terminations=rows["terminated"],
                truncations=rows["truncated"],
                infos={
                    "expert_action": np.concatenate(
                        [rows["actions"], rows["next_actions"][-1:] * has_last]
                    ),
                    "has_expert_action": np.concatenate(
                        [np.ones(len(rows["obs"]), bool), has_last]
                    ),
                },
            )
        )
    versions = meta.get("versions", {})
    try:
        with warnings.catch_warnings():
            # Minari warns about every unset optional field (author e-mail, permalink, ...).
            warnings.simplefilter("ignore", UserWarning)
            dataset = minari.create_dataset_from_buffers(
                dataset_id,
                buffers,
                env=meta["env"],
                algorithm_name=f"SAC expert, {meta.get('actions', 'deterministic')} actions",
                author="irl-bootstrap (mujoco_exp demos)",
                ref_max_score=meta.get("expert_det_return_mean"),
                num_episodes_average_score=RANDOM_SCORE_EPISODES,
                description=f"Expert demonstrations of {meta['env']} exported from {demos_path}",
                requirements=[
                    f"{n}=={versions[n]}" for n in ("gymnasium", "mujoco") if n in versions
                ],
            )
            dataset.storage.update_metadata({METADATA_KEY: meta})
    except BaseException as e:
        shutil.rmtree(get_dataset_path(dataset_id), ignore_errors=True)  # no half dataset
        if isinstance(e, OSError):  # a full disk, a read-only MINARI_DATASETS_PATH (h5py too)
            raise UserError(
                f"cannot write the Minari dataset {dataset_id}: {e.strerror or e}; "
                "nothing of it is left"
            ) from None
        raise
    return str(get_dataset_path(dataset_id))


def _check_one_episode(rows: dict[str, np.ndarray], path: str, ep: int) -> None:
    """Minari stores s_{t+1} and a'_E inside an episode once, as the next step's s and a, so
    a file whose rows disagree with that could not be written exactly."""
    for name, nxt in (("next_obs", "obs"), ("next_actions", "actions")):
        same = (rows[name][:-1] == rows[nxt][1:]).all(1)
        if name == "next_actions":
            same |= ~rows["has_next_action"][:-1]
        if not same.all():
            raise UserError(
                f"demos {path}: episode {ep} step {int(np.argmin(same))}: {name} is not the "
                f"next step's {nxt}, so it has no Minari episode form"
            )
    if not rows["has_next_action"][:-1].all():
        raise UserError(f"demos {path}: episode {ep} lacks a'_E before its last step")


def _load(dataset_id: str):  # -> minari.MinariDataset
    import minari
    from minari.storage.datasets_root_dir import get_dataset_path

    try:
        return minari.load_dataset(dataset_id)
    except FileNotFoundError:
        local = ", ".join(sorted(minari.list_local_datasets())) or "none"
        raise UserError(
            f"no Minari dataset {dataset_id!r} under {get_dataset_path()} "
            f"(MINARI_DATASETS_PATH; local datasets: {local})"
        ) from None
    except (ValueError, OSError) as e:  # an unsupported version, a damaged file
        raise UserError(f"cannot read Minari dataset {dataset_id!r}: {e}") from None


def _metadata(dataset, dataset_id: str) -> dict:
    metadata = dataset.storage.metadata
    return metadata.get(METADATA_KEY) or {
        "env": dataset.env_spec.id if dataset.env_spec is not None else None,
        "expert_det_return_mean": metadata.get("ref_max_score"),
        "source": f"minari:{dataset_id}",
    }


def minari_metadata(dataset_id: str) -> dict:
    """A Minari dataset's metadata in the form of ``NAME.json``: this project's own, when it
    wrote the dataset; else the env id and ``ref_max_score`` as the expert's return."""
    return _metadata(_load(dataset_id), dataset_id)


def read_minari(dataset_id: str) -> tuple[dict[str, np.ndarray], dict]:
    """The Minari dataset ``dataset_id`` in ``mujoco_exp.demos_file``'s schema (unchecked), and its
    ``minari_metadata``."""
    dataset = _load(dataset_id)
    for name, space in (
        ("observation", dataset.observation_space),
        ("action", dataset.action_space),
    ):
        if not (isinstance(space, gym.spaces.Box) and len(space.shape) == 1):
            raise UserError(f"Minari dataset {dataset_id}: {name} space {space} is not a flat Box")
    parts: dict[str, list[np.ndarray]] = {k: [] for k in FIELDS}
    for episode in dataset.iterate_episodes():
        n = len(episode)
        if n == 0:
            continue
        obs, actions = np.asarray(episode.observations), np.asarray(episode.actions)
        infos = episode.infos or {}
        next_actions = np.zeros_like(actions)
        next_actions[:-1] = actions[1:]
        has_next = np.ones(n, bool)
        if "expert_action" in infos and "has_expert_action" in infos:
            next_actions[-1] = np.asarray(infos["expert_action"])[-1]
            has_next[-1] = bool(np.asarray(infos["has_expert_action"])[-1])
        else:
            has_next[-1] = False  # a'_E at s_T was not stored
        for key, value in (
            ("obs", obs[:-1]),
            ("actions", actions),
            ("rewards", episode.rewards),
            ("next_obs", obs[1:]),
            ("next_actions", next_actions),
            ("has_next_action", has_next),
            ("terminated", episode.terminations),
            ("truncated", episode.truncations),
            ("episode", np.full(n, len(parts["episode"]))),
        ):
            parts[key].append(np.asarray(value))
    data = {
        k: np.concatenate(v).astype(t) if v else np.zeros(0, t)
        for (k, v), t in zip(parts.items(), FIELDS.values(), strict=True)
    }
    return data, _metadata(dataset, dataset_id)
