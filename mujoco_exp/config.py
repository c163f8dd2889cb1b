"""The configuration: documented dataclasses, the same ones behind the command line.

Defaults are f-IRL's settings (Ni et al., 2020), which the paper keeps for every MuJoCo run
(Section 7: "All hyperparameters remain the same as in the original f-IRL configs except for
the entropy weight alpha on expert state EQB Q updates"). Each field's ``help`` is its
documentation and its ``--flag`` text (``toytree.configcli`` builds the options).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mujoco_exp.bounds import BOUNDS
from toytree.bootstrapping import BOOTSTRAPS, Bootstrapping, check_bootstrapping
from toytree.bounds import check_fields
from toytree.configcli import flag
from toytree.errors import ConfigError
from toytree.recipes import EQB_VALUES

OBJECTIVES = ("maxentirl", "fkl", "rkl", "js")
ACTOR_ROWS = ("all", "learner")
REWARD_NETS = ("firl", "mlp")  # the layer structures of mujoco_exp.nets.RewardNet
DISC_NETS = ("firl", "relu")  # mujoco_exp.objectives.make_discriminator


def _doc(default: Any, help_text: str, **kw: Any) -> Any:
    return field(default=default, metadata={"help": help_text, **kw})


@dataclass
class SACConfig:
    """Soft actor-critic, Spinning Up style, with f-IRL's hyperparameters."""

    env: str = _doc("Hopper-v5", "gymnasium MuJoCo env id")
    seed: int = _doc(0, "seed of networks, replay sampling, actions and env resets")
    device: str = _doc("auto", "torch device: auto (cuda if present), cpu or cuda")
    hidden: int = _doc(256, "width of the two hidden layers of actor and critics")
    lr: float = _doc(1e-3, "Adam learning rate of actor and critics")
    gamma: float = _doc(0.99, "discount factor")
    tau: float = _doc(0.005, "polyak step of the target critics (f-IRL polyak 0.995)")
    alpha: float = _doc(0.2, "entropy weight alpha of SAC (fixed unless --auto-alpha)")
    auto_alpha: bool = _doc(False, "tune alpha towards entropy -|A| (f-IRL: off)")
    batch_size: int = _doc(100, "SAC minibatch size")
    replay_size: int = _doc(1_000_000, "replay buffer capacity (transitions)")
    random_steps: int = _doc(1000, "uniform random actions for the first N env steps")
    eval_episodes: int = _doc(10, "episodes of each evaluation (deterministic and stochastic)")
    checkpoint_buffer: int = _doc(
        0, "keep only the newest N replay transitions in checkpoints (0: all; exact resume)"
    )

    def __post_init__(self) -> None:
        # Built from Python or from flags, a config out of range never reaches a run.
        validate(self, require_paths=False)

    @property
    def recipe(self) -> Bootstrapping:
        """How SAC uses expert transitions: plain SAC draws none (``IRLConfig`` names its
        run's)."""
        return Bootstrapping()


@dataclass
class ExpertConfig(SACConfig):
    """``train-expert``: SAC on the environment's true reward."""

    # f-IRL's experts start with 10 episodes of random actions, its IRL learners with one. With
    # one, SAC's HalfCheetah runs here (ours and SB3's alike) flipped onto their backs.
    random_steps: int = _doc(10_000, "uniform random actions for the first N env steps")
    steps: int = _doc(1_000_000, "environment steps in total")
    eval_every: int = _doc(10_000, "environment steps between evaluations (curve rows)")
    checkpoint_every: int = _doc(50_000, "environment steps between checkpoints")
    checkpoint_minutes: float = _doc(10.0, "at most this many minutes between checkpoints")
    stop_at_return: float = _doc(
        0.0, "also stop after an evaluation whose deterministic return reaches this (0: never)"
    )

    # May change when a run is continued: they change neither its rows nor its results, only
    # where it ends.
    MUTABLE = ("steps", "checkpoint_every", "checkpoint_minutes", "stop_at_return")
    out: str = _doc("", "run folder (created; resumed when it already holds this run)")


TRUE_REWARD = "true"


@dataclass
class TransferConfig(ExpertConfig):
    """``transfer``: SAC from scratch on a frozen reward, evaluated on the true one."""

    reward: str = _doc(
        TRUE_REWARD,
        "reward to train on: a snapshot reward/iterNNNN.pt of an irl run, or true (the "
        "task's own reward: the control)",
    )
    # The IRL loop's SAC, not the expert's: 1000 random steps, as f-IRL's learners.
    random_steps: int = _doc(1000, "uniform random actions for the first N env steps")
    steps: int = _doc(200_000, "environment steps in total")
    MUTABLE = ("steps", "checkpoint_every", "checkpoint_minutes")
    out: str = _doc("", "run folder (created; resumed when it already holds this run)")


@dataclass
class DemosConfig:
    """``demos``: roll a trained expert out into the demonstration schema."""

    expert: str = _doc("", "actor.pt written by train-expert")
    episodes: int = _doc(16, "demonstration episodes")
    stochastic: bool = _doc(False, "sample the expert's actions (default: tanh of the mean)")
    eval_episodes: int = _doc(10, "episodes of each expert evaluation stored in the metadata")
    seed: int = _doc(0, "seed of the episodes' start states")
    out: str = _doc("", "demonstration file NAME.npz (NAME.json is written beside it)")
    export_minari: str = _doc(
        "", "also write the demos as the Minari dataset NAME (under MINARI_DATASETS_PATH)"
    )
    from_demos: str = _doc(
        "", "with --export-minari: export this existing NAME.npz instead of recording"
    )

    def __post_init__(self) -> None:
        validate(self, require_paths=False)


@dataclass
class IRLConfig(SACConfig):
    """``irl``: MaxEntIRL or f-IRL with SAC kept across iterations, plus ERB / EQB."""

    demos: str = _doc("", "demonstrations .npz (see mujoco_exp.demos_file)")
    objective: str = _doc("maxentirl", "reward objective", choices=OBJECTIVES)
    bootstrap: str = _doc("none", "expert bootstrapping of the SAC learner", choices=BOOTSTRAPS)
    expert_fraction: float = _doc(0.5, "ERB: share of expert transitions in each SAC batch")
    alpha_expert: float = _doc(1.0, "EQB: entropy weight alpha_E of V_EQB on expert rows")
    eqb_value: str = _doc(
        "soft-max",
        "EQB: value on expert rows, soft-max is the paper's Eq. 6 "
        "(ablations: toytree.recipes.expert_row_value)",
        choices=EQB_VALUES,
    )
    eqb_without_next_action: bool = _doc(
        False, "EQB plumbing check: ignore every a'_E, so erb+eqb must equal erb bit for bit"
    )
    eqb_anneal: int = _doc(
        0,
        "EQB annealed to ERB: the share of expert rows using V_EQB falls linearly from 1 in "
        "iteration 1 to 0 from iteration N + 1 on (0: never annealed)",
    )
    expert_fraction_final: float = _doc(
        -1.0,
        "ERB: the expert fraction falls linearly from --expert-fraction in iteration 1 to this "
        "from iteration --expert-fraction-decay + 1 on (-1: constant), as Hybrid IRL decays it",
    )
    expert_fraction_decay: int = _doc(
        0, "ERB: iterations over which the expert fraction falls to --expert-fraction-final"
    )
    actor_rows: str = _doc(
        "all",
        "rows of the actor's loss (Eq. 3): all, or learner (no policy step at expert states)",
        choices=ACTOR_ROWS,
    )
    actor_alpha_expert: bool = _doc(
        False,
        "the actor's entropy weight on expert rows is alpha_E, V_EQB's temperature (Eq. 6), "
        "instead of SAC's alpha",
    )
    expert_episodes: int = _doc(4, "demo episodes used (f-IRL: Hopper 4, others 16)")
    iterations: int = _doc(200, "IRL iterations (f-IRL Hopper: 200)")
    sac_steps: int = _doc(5000, "SAC env steps per iteration on the learned reward")
    learner_episodes: int = _doc(10, "fresh learner trajectories per reward update")
    horizon: int = _doc(1000, "length T of every learner trajectory (padded after a fall)")
    reward_hidden: int = _doc(64, "width of the two hidden layers of r(s) (f-IRL Ant: 128)")
    reward_lr: float = _doc(1e-4, "Adam learning rate of r(s)")
    reward_weight_decay: float = _doc(1e-3, "Adam weight decay of r(s)")
    reward_clamp: float = _doc(10.0, "r(s) output clamped to [-c, c]")
    reward_net: str = _doc(
        "firl",
        "layer structure of r(s): firl (f-IRL's MLPReward: Linear, "
        "Linear+ReLU, Linear) or mlp (ReLU after both hidden layers)",
        choices=REWARD_NETS,
    )
    freeze_reward: bool = _doc(False, "never update r(s): keep it at its initialisation")
    reward_snapshot_every: int = _doc(
        10,
        "save r(s) under reward/ after every Nth iteration, at its initialisation and after "
        "the last (0: those two only); mujoco_exp.snapshots",
    )
    disc_net: str = _doc(
        "firl",
        "f-IRL's discriminator: firl (its ResNetAIRLDisc: Linear, --disc-blocks residual tanh "
        "blocks, Linear, logit clamped to +-10) or relu (three residual ReLU blocks of two "
        "Linear layers, no clamp: the runs made before it; a config.json without disc_net)",
        choices=DISC_NETS,
    )
    disc_blocks: int = _doc(2, "residual blocks of the firl discriminator (f-IRL: 2, Ant 5)")
    disc_steps: int = _doc(1200, "f-IRL: discriminator steps per iteration")
    disc_batch: int = _doc(800, "f-IRL: discriminator batch per class")
    disc_lr: float = _doc(3e-4, "f-IRL: discriminator learning rate")
    eval_episodes: int = _doc(20, "episodes of each evaluation (f-IRL: 20)")
    out: str = _doc("", "run folder (created; resumed when it already holds this run)")

    @property
    def recipe(self) -> Bootstrapping:
        """The run's bootstrapping, one description with the toy's and ``ERBSAC``'s (the flat
        fields stay the options and config.json's keys)."""
        return Bootstrapping(
            self.bootstrap,
            self.expert_fraction,
            self.alpha_expert,
            self.eqb_value,
            self.eqb_without_next_action,
        )


@dataclass
class DemoConfig:
    """``demo``: none vs erb+eqb, live. Everything else is f-IRL's setting (``IRLConfig``)."""

    env: str = _doc("InvertedDoublePendulum-v5", "env id (a shipped expert must exist)")
    demos: str = _doc("experts/{env}/demos.npz", "demonstrations; {env} is the env id")
    iterations: int = _doc(6, "IRL iterations of each run (about 40 s each with a core per run)")
    eval_episodes: int = _doc(5, "evaluation episodes per iteration (few, to keep it live)")
    seed: int = _doc(0, "seed of both runs")
    refresh: float = _doc(10.0, "seconds between redraws")
    out: str = _doc("runs/demo", "root of the two run folders and of demo.png")
    fresh: bool = _doc(
        False,
        "start afresh: delete this demo's two run folders and demo.png "
        "under --out first (a finished demo is otherwise refused)",
    )

    def __post_init__(self) -> None:
        check_fields(self, BOUNDS, flag)


def validate(config: SACConfig | DemosConfig, require_paths: bool = True) -> None:
    """Raise ``ConfigError`` (a ``ValueError``) with a one-line message for every knob out of
    range (its type and ``bounds.BOUNDS``, the bootstrapping's knobs as every learner's, then
    the rules that tie fields together), and,
    with ``require_paths``, for a missing input or output path (a sweep's base config has
    none)."""
    check_fields(config, BOUNDS, flag)
    if isinstance(config, IRLConfig):
        check_bootstrapping(config, flag)
    if isinstance(config, DemosConfig):
        if config.from_demos:
            if not config.export_minari:
                raise ConfigError("--from-demos needs --export-minari NAME")
            if config.expert:
                raise ConfigError("give --expert (record) or --from-demos (export), not both")
        elif require_paths and (not config.expert or not config.out.endswith(".npz")):
            raise ConfigError("--expert and --out NAME.npz are required (or --from-demos)")
        return
    if isinstance(config, TransferConfig) and config.stop_at_return:
        raise ConfigError("transfer runs every step of its budget: --stop-at-return is not used")
    # A run whose random start covers its whole budget would make no SAC update at all.
    budget = config.steps if isinstance(config, ExpertConfig) else None
    if isinstance(config, IRLConfig):
        budget = config.iterations * config.sac_steps
    if budget is not None and config.random_steps >= budget:
        raise ConfigError(
            f"--random-steps {config.random_steps} covers the whole run ({budget} env steps): "
            "SAC would never update"
        )
    if isinstance(config, IRLConfig):
        final = config.expert_fraction_final
        if final != -1.0 and not 0.0 <= final <= 1.0:
            raise ConfigError(f"--expert-fraction-final must be in [0, 1] or -1, got {final}")
        if (final != -1.0) != (config.expert_fraction_decay > 0):
            raise ConfigError("--expert-fraction-final and --expert-fraction-decay go together")
        if config.bootstrap == "sqil" and config.objective != "maxentirl":
            raise ConfigError("SQIL learns no reward: leave --objective at maxentirl")
        eqb_only = config.eqb_anneal or config.actor_alpha_expert
        if eqb_only and config.bootstrap != "erb+eqb":
            raise ConfigError("--eqb-anneal and --actor-alpha-expert need --bootstrap erb+eqb")
        if config.bootstrap == "none" and (config.actor_rows != "all" or final != -1.0):
            raise ConfigError("--actor-rows and --expert-fraction-final need expert rows (ERB)")
        if config.objective not in OBJECTIVES:
            raise ConfigError(f"unknown objective {config.objective!r}; choose from {OBJECTIVES}")
        for name, allowed in (
            ("actor_rows", ACTOR_ROWS),
            ("reward_net", REWARD_NETS),
            ("disc_net", DISC_NETS),
        ):
            if getattr(config, name) not in allowed:
                raise ConfigError(
                    f"unknown {name.replace('_', ' ')} {getattr(config, name)!r}; "
                    f"choose from {allowed}"
                )
        if require_paths and not config.demos:
            raise ConfigError("--demos is required")
    if config.device not in ("auto", "cpu", "cuda") and not config.device.startswith("cuda:"):
        raise ConfigError(f"unknown device {config.device!r}; use auto, cpu or cuda")
    if require_paths and not getattr(config, "out", "x"):
        raise ConfigError("--out is required")
