"""Training configuration: dataclasses whose field help is the ``--help`` text.

A run is fully described by one :class:`TrainConfig`; ``config.toml`` in the run
folder holds it and reruns it exactly. Fields are set from a TOML file
(``--config``), from command-line flags, and from ``--set key=value`` with dotted
keys (``--set reinforce.gamma=0.995``, ``--set reward_weights.planar=5``,
``--set env.planar_unit=deg``).

The paper does not give activations, learning rates, gamma or how the variance is
parameterised; the defaults chosen here are documented field by field.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planargait.errors import InputError, unknown_name
from planargait.settings import coerce, help_field
from planargait.sim.config import WalkerConfig

ALGOS = ("reinforce", "ppo", "sac")
VEC_ENVS = ("dummy", "subproc", "shared")
PAPER_EPISODES = 500_000
RAMP_GATE_EPISODES = 100  # finished training episodes whose mean length opens ramp_after_episode_length


_f = help_field


@dataclass
class ReinforceConfig:
    """The paper's learner: REINFORCE with a state-value baseline (SPEC 1.4).

    The paper fixes the algorithm, the network sizes, the optimisers (RMSprop for the
    policy, Adam for the value net), the losses (its Eqs. 13 and 15), one update per
    episode and the 500,000-episode budget. Everything else is left open; the defaults
    here are the settings under which the learner learns (issue 14), and
    :data:`LEGACY_REINFORCE` holds the ones of planargait < 0.3.
    """

    gamma: float = _f(0.995, "discount factor of the Monte-Carlo return G_t (open in the paper; 0.99 before 0.3, "
                             "under which standing still was worth less than a lunge)")
    policy_lr: float = _f(1e-4, "RMSprop learning rate of the policy (open in the paper)")
    value_lr: float = _f(1e-3, "Adam learning rate of the value network (open in the paper)")
    policy_hidden: list = _f([220, 114, 60], "hidden layer sizes of the policy MLP (paper: 220-114-60)")
    value_hidden: list = _f([220, 33, 5], "hidden layer sizes of the value MLP (paper: 220-33-5)")
    activation: str = _f("tanh", "hidden activation: tanh, relu or elu (open in the paper)")
    log_std_min: float = _f(-1.6, "lower bound of the state-dependent log standard deviation (open; -5 before 0.3)")
    log_std_max: float = _f(0.0, "upper bound of the state-dependent log standard deviation (open; 0.5 before 0.3)")
    log_std_init: float = _f(-0.5, "initial log standard deviation")
    log_std_bound: str = _f("tanh", "how log std is kept in [min, max]: tanh (a smooth rescale, gradient everywhere) "
                                    "or clamp (zero gradient outside; before 0.3)")
    mean_squash: str = _f("tanh", "action mean through tanh, so that it cannot sit past the action bound [-1, 1] "
                                  "(tanh), or unbounded (none; before 0.3)")
    value_norm: bool = _f(True, "standardise the value targets with a running mean and sd of the returns, "
                                "preserving the value net's outputs when they move (PopArt); off before 0.3")
    value_norm_rate: float = _f(0.01, "weight of each update's returns in the running mean and sd (value_norm)")
    value_steps: int = _f(10, "Adam steps of the value net per update, on the same episodes (1 before 0.3)")
    bootstrap_truncation: bool = _f(True, "a time-out is not a fall: G at truncation is V(S_T), not 0 "
                                          "(off before 0.3)")
    loss_reduction: str = _f("sum", "per-episode loss: sum over steps (the paper) or mean")
    normalize_advantages: bool = _f(True, "scale G_t - V(S_t) by its sd within each update (open; off before 0.3)")
    advantage_centering: bool = _f(False, "with normalize_advantages, also subtract the update's mean advantage; "
                                          "false keeps its sign, which one episode per update needs")
    max_grad_norm: float = _f(0.5, "clip gradient norms to this value; 0 = no clipping (open; off before 0.3)")
    normalize_obs: bool = _f(True, "running mean/std observation normalisation (open; off before 0.3)")
    max_env_steps: int | None = _f(None, "stop also after this many env steps, whichever of it and episodes comes "
                                         "first (none: episodes only; issue 14's budget and the matrix's: 20M)")


LEGACY_REINFORCE: dict[str, Any] = {
    "gamma": 0.99, "log_std_min": -5.0, "log_std_max": 0.5, "log_std_bound": "clamp", "mean_squash": "none",
    "value_norm": False, "value_steps": 1, "bootstrap_truncation": False, "advantage_centering": True,
}
"""The REINFORCE settings of planargait < 0.3 (fields added in 0.3 were absent from its files)."""


REINFORCE_FIELDS_0_2 = frozenset({
    "gamma", "policy_lr", "value_lr", "policy_hidden", "value_hidden", "activation", "log_std_min", "log_std_max",
    "log_std_init", "loss_reduction", "normalize_advantages", "max_grad_norm", "normalize_obs"})
"""The fields of the ``[reinforce]`` table that planargait 0.2 wrote."""


def upgrade_reinforce_section(section: dict[str, Any]) -> dict[str, Any]:
    """A stored ``[reinforce]`` table of planargait < 0.3 with the settings it meant.

    A complete table (every field of 0.2 present) without the 0.3 fields was written by
    0.2 and trained under :data:`LEGACY_REINFORCE`; any other table is returned as it is.
    """
    if not REINFORCE_FIELDS_0_2 <= set(section) or "mean_squash" in section:
        return section
    return {**{key: value for key, value in LEGACY_REINFORCE.items() if key not in REINFORCE_FIELDS_0_2}, **section}


@dataclass
class PPOConfig:
    """Stable-Baselines3 PPO; defaults from the RL Baselines3 Zoo for Walker2DBulletEnv-v0."""

    learning_rate: float = _f(3e-5, "Adam learning rate (Zoo: 3e-5)")
    learning_rate_decay: bool = _f(False, "decay the learning rate linearly to 0 over the run (Zoo: constant)")
    learning_rate_decay_from: float = _f(0.0, "with learning_rate_decay: the fraction of the run at the full rate "
                                              "before the linear decay to 0 starts (0: decay from the first step)")
    fused_adam: bool = _f(False, "Adam as one fused kernel: the same update, rounded differently, with an "
                                 "optimiser step about 2.5x faster (not in the Zoo)")
    n_steps: int = _f(512, "rollout length per environment (Zoo: 512)")
    batch_size: int = _f(128, "minibatch size (Zoo: 128)")
    n_epochs: int = _f(20, "epochs per update (Zoo: 20)")
    gamma: float = _f(0.99, "discount (Zoo: 0.99)")
    gamma_until_gate: float | None = _f(None, "the discount while ramp_after_episode_length's gate is shut, gamma "
                                              "after it opens (none: gamma throughout; not in the Zoo)")
    gae_lambda: float = _f(0.92, "GAE lambda (Zoo: 0.92)")
    clip_range: float = _f(0.4, "initial clip range, decayed linearly to 0 (Zoo: lin_0.4)")
    ent_coef: float = _f(0.0, "entropy coefficient (Zoo: 0.0)")
    vf_coef: float = _f(0.5, "value loss coefficient (Zoo: 0.5)")
    max_grad_norm: float = _f(0.5, "gradient clipping (Zoo: 0.5)")
    use_sde: bool = _f(True, "generalised state-dependent exploration (Zoo: True)")
    sde_sample_freq: int = _f(4, "resample the SDE noise every N steps (Zoo: 4)")
    log_std_init: float = _f(-2.0, "initial log std (Zoo: -2)")
    net_arch: list = _f([256, 256], "hidden layers of the policy and value MLPs (Zoo: 256-256, ReLU)")
    normalize_obs: bool = _f(True, "VecNormalize observations, statistics saved with the policy (Zoo: True)")
    mirror_policy: bool = _f(False, "left-right mirror-equivariant actor (one leg network used for both legs; "
                                    "needs use_sde = false); not in the Zoo")


@dataclass
class SACConfig:
    """Stable-Baselines3 SAC; defaults from the RL Baselines3 Zoo for Walker2DBulletEnv-v0."""

    learning_rate: float = _f(7.3e-4, "initial learning rate, decayed linearly to 0 (Zoo: lin_7.3e-4)")
    buffer_size: int = _f(300_000, "replay buffer size (Zoo: 300000)")
    batch_size: int = _f(256, "minibatch size (Zoo: 256)")
    gamma: float = _f(0.98, "discount (Zoo: 0.98)")
    tau: float = _f(0.02, "target smoothing (Zoo: 0.02)")
    train_freq: int = _f(64, "train every N steps (Zoo: 64)")
    gradient_steps: int = _f(64, "gradient steps per training (Zoo: 64)")
    learning_starts: int = _f(10_000, "steps of random actions before learning (Zoo: 10000)")
    use_sde: bool = _f(True, "generalised state-dependent exploration (Zoo: True)")
    log_std_init: float = _f(-3.0, "initial log std (Zoo: -3)")
    net_arch: list = _f([400, 300], "hidden layers of actor and critics (Zoo: 400-300)")
    normalize_obs: bool = _f(False, "VecNormalize observations (Zoo: False)")
    save_replay_buffer: bool = _f(True, "keep the replay buffer in checkpoints (exact resume; large files)")


@dataclass
class TrainConfig:
    """Everything one training run needs; ``config.toml`` of a run holds it."""

    preset: str = _f("proposed", "reward preset: proposed, comparative, planar_deg, heel_bonus, pv3, humanlike")
    algo: str = _f("reinforce", "learner: reinforce (the paper), ppo or sac (Stable-Baselines3)")
    seed: int = _f(0, "seed of networks, action noise and environment resets")
    episodes: int = _f(200, "reinforce budget in episodes (paper: 500000, see --paper-budget)")
    steps: int = _f(100_000, "ppo/sac budget in environment steps (the Zoo used 2e6 for PPO)")
    envs: int = _f(1, "parallel environments (reinforce: episodes per update; ppo/sac: vector env size)")
    vec_env: str = _f("dummy", "vector env: dummy (in-process), subproc (SB3, one process per env; ppo/sac) or "
                               "shared (planargait.learn.vecenv: vec_workers processes on shared memory, lean infos; "
                               "for reinforce, the envs episodes of an update step there)")
    vec_workers: int = _f(1, "vec_env = shared: worker processes (besides the block of envs stepped in this process)")
    vec_main_envs: int = _f(0, "vec_env = shared: envs stepped in this process (0: an equal share); fewer leave it "
                               "time for the policy and the update")
    checkpoint_every_s: float = _f(120.0, "write a checkpoint at least this often (wall seconds)")
    checkpoint_every_steps: int = _f(0, "also write a checkpoint as the env steps pass each multiple of this (0: "
                                        "off): checkpoints at the same steps on any machine, to choose one on "
                                        "validation seeds (scripts/validate_checkpoints.py)")
    keep_checkpoints: int = _f(3, "how many checkpoints to keep")
    log_every_steps: int = _f(4096, "ppo/sac: one metrics.csv row per this many environment steps")
    torch_threads: int = _f(1, "torch threads (1 is fastest for these small MLPs)")
    update_threads: int = _f(0, "ppo/sac: torch threads during each update (0: torch_threads); 2 lets the update use "
                                "the core that a vec_env = shared worker leaves idle while it waits")
    init_from: str = _f("", "ppo/sac warm start: the weights and observation normaliser of a policy.safetensors, run "
                            "folder or shipped walker name (same learner and network); counters start at 0")
    train_episode_steps: int = _f(0, "time limit of the training episodes, control steps (0: the env's, "
                                     "env.max_episode_steps or 1000); evaluations keep the env's. The walker meets "
                                     "the standing reset once an episode: shorter episodes show it the launch "
                                     "more often (a time-out is bootstrapped, not a fall)")
    reward_weights: dict = _f({}, "reward weight overrides by term name, e.g. planar = 5.0")
    ramp_terms: list = _f([], "ppo/sac: reward terms whose weights rise linearly from 0 to their value over the first "
                              "ramp_steps env steps (a walk is learnt first, then shaped)")
    ramp_steps: int = _f(0, "ppo/sac: env steps over which the ramp_terms reach their weights")
    ramp_support_flicker: bool = _f(False, "ppo/sac: env.support_flicker_steps rises from 1 (any lift ends double "
                                           "support) to its value over ramp_steps, with the ramp_terms")
    ramp_after_episode_length: int = _f(0, "ppo/sac: the ramp waits until the mean length of the last "
                                           f"{RAMP_GATE_EPISODES} finished training episodes first reaches this many "
                                           "control steps (a walk was found), then rises over ramp_steps from there; "
                                           "0: it starts at the first step")
    ramp_after_speed_mps: float = _f(0.0, "ppo/sac: ramp_after_episode_length's gate also waits until the mean "
                                          "forward speed of those episodes (the torso's x at the end over the "
                                          "episode's time) reaches this, m/s: a walk, not a stand (0: length alone)")
    ramp_target_speed_from_mps: float = _f(0.0, "ppo/sac, with env.target_speed_mps: the speed that progress pays "
                                                "best for rises from this (m/s) to env.target_speed_mps with the "
                                                "ramp (this until its gate opens): the walk is found slow, then sped "
                                                "up (0: env.target_speed_mps throughout)")
    scales_until_stand: dict = _f({}, "ppo/sac: factors on the named terms' weights until the walker first "
                                      "stands, that is until ramp_after_episode_length's mean length is first met "
                                      "(ramp_after_speed_mps aside), then 1: balance first (e.g. fall = 4.0), then "
                                      "walk (ramp_after_speed_mps), then the shaping")
    starts: int = _f(1, "ppo/sac: up to this many fresh starts (seed, then seeds drawn from it) train one after "
                        "another for start_steps env steps each; the first whose training episodes end "
                        "start_distance_m forward on average is kept (if none does, the furthest), and it trains on "
                        "to steps. A take-off that one start misses, the next may find; each start dropped costs "
                        "start_steps more env steps (starts.json in the run says which was kept)")
    start_steps: int = _f(0, "ppo/sac, with starts > 1: env steps of each start before the choice (its schedules "
                             "run over steps, as if it went on)")
    start_distance_m: float = _f(0.0, "ppo/sac, with starts > 1: the mean forward distance (m) of a start's training "
                                      "episodes over its last tenth that keeps it at once (0: every start runs, "
                                      "the furthest is kept)")
    start_speed_mps: float = _f(0.0, "ppo/sac, with starts > 1: the mean forward speed (m/s) of a start's training "
                                     "episodes over its last tenth (the torso's x at the end over the episode's "
                                     "time) that keeps it at once, with start_distance_m met too; if no start "
                                     "does, the fastest is kept (0: distance alone)")
    start_waveform_rms_deg: float = _f(0.0, "ppo/sac, with starts > 1: a start that meets start_distance_m and "
                                            "start_speed_mps is kept only if, over start_gait_episodes deterministic "
                                            "episodes from reset seed start_gait_seed, the mean RMS of its cycle-mean "
                                            "thigh, shank and foot waveforms against the human reference is at most "
                                            "this (deg) for each segment and leg; if none is, the one of those that "
                                            "met the travel test with the lowest worst RMS (0: off). Speed does not "
                                            "tell a walker that swings its leg early from a near-human one")
    start_pv3_percent: float = _f(0.0, "ppo/sac, with starts > 1: like start_waveform_rms_deg (and with it, if both "
                                       "are set), a start is kept only if its worst leg's mean PV3 (%) over the "
                                       "same episodes is at most this (0: off). A second stage does not move the "
                                       "PV3 a first stage settles on")
    start_gait_seed: int = _f(500, "ppo/sac, with a gait gate (start_waveform_rms_deg, start_pv3_percent): the "
                                   "first reset seed of its episodes (validation seeds, not the held-out 1000-1019)")
    start_gait_episodes: int = _f(5, "ppo/sac, with a gait gate: its episodes")
    assist_steps: int = _f(0, "ppo/sac: env steps over which env.assist_pitch_gains' torque on the torso falls "
                              "linearly from full to none (0: no assistance). It is full until the ramp starts (at "
                              "ramp_after_episode_length's gate, if any), then falls: the walker learns to step "
                              "while held up (Yu, Turk & Liu 2018), then to balance as the shaping comes in")
    assist_before_gate: bool = _f(False, "ppo/sac: the aid falls from the first step instead, and "
                                         "ramp_after_episode_length's gate waits until it is gone, so that the "
                                         "shaping starts on a walk found without it")
    env: WalkerConfig = field(default_factory=WalkerConfig, metadata={
        "help": "walker settings (planargait.sim.config.WalkerConfig)"})
    reinforce: ReinforceConfig = field(default_factory=ReinforceConfig, metadata={"help": "REINFORCE settings"})
    ppo: PPOConfig = field(default_factory=PPOConfig, metadata={"help": "PPO settings"})
    sac: SACConfig = field(default_factory=SACConfig, metadata={"help": "SAC settings"})

    def __post_init__(self) -> None:
        if not isinstance(self.env, WalkerConfig):  # TrainConfig(env={"min_hold_steps": 1}) from Python
            self.env = WalkerConfig().updated(self.env, source="TrainConfig(env=...)", prefix="env.")

    def validate(self) -> TrainConfig:
        if self.algo not in ALGOS:
            raise unknown_name("algorithm", self.algo, ALGOS)
        from planargait.sim.rewards import PRESETS, TERM_NAMES

        if self.preset not in PRESETS:
            raise unknown_name("reward preset", self.preset, PRESETS)
        for term in self.reward_weights:
            if term not in TERM_NAMES:
                raise unknown_name("reward term", term, TERM_NAMES)
        for term in self.ramp_terms:
            if term not in TERM_NAMES:
                raise unknown_name("reward term in ramp_terms", term, TERM_NAMES)
        if self.ramp_terms and (self.ramp_steps < 1 or self.algo == "reinforce"):
            raise InputError("ramp_terms needs ramp_steps >= 1 and algo ppo or sac (REINFORCE keeps the paper's fixed "
                             f"reward), got ramp_steps = {self.ramp_steps}, algo = {self.algo}")
        if self.ramp_support_flicker and (self.ramp_steps < 1 or self.algo == "reinforce"):
            raise InputError("ramp_support_flicker needs ramp_steps >= 1 and algo ppo or sac, got ramp_steps = "
                             f"{self.ramp_steps}, algo = {self.algo}")
        if not (math.isfinite(self.ramp_after_speed_mps) and self.ramp_after_speed_mps >= 0.0) or (
                self.ramp_after_speed_mps and not self.ramp_after_episode_length):
            raise InputError("ramp_after_speed_mps must be a number >= 0 and needs ramp_after_episode_length's gate "
                             f"(> 0), got {self.ramp_after_speed_mps}, ramp_after_episode_length = "
                             f"{self.ramp_after_episode_length}")
        if not (math.isfinite(self.ramp_target_speed_from_mps) and self.ramp_target_speed_from_mps >= 0.0) or (
                self.ramp_target_speed_from_mps and (self.ramp_steps < 1 or self.algo == "reinforce"
                                                     or self.env.target_speed_mps is None)):
            raise InputError("ramp_target_speed_from_mps must be a number >= 0, and > 0 needs ramp_steps >= 1, algo "
                             f"ppo or sac and env.target_speed_mps, got {self.ramp_target_speed_from_mps}, ramp_steps "
                             f"= {self.ramp_steps}, algo = {self.algo}, env.target_speed_mps = "
                             f"{self.env.target_speed_mps}")
        if self.ramp_after_episode_length < 0 or (self.ramp_after_episode_length and not (
                self.ramp_terms or self.ramp_support_flicker or self.ramp_target_speed_from_mps)):
            raise InputError("ramp_after_episode_length must be >= 0 and gates a ramp: give ramp_terms, "
                             "ramp_support_flicker or ramp_target_speed_from_mps as well, got "
                             f"{self.ramp_after_episode_length}")
        for term, factor in self.scales_until_stand.items():
            if term not in TERM_NAMES:
                raise unknown_name("reward term in scales_until_stand", term, TERM_NAMES)
            if term in self.ramp_terms:
                raise InputError(f"scales_until_stand.{term}: the term is in ramp_terms, which hold it at 0 until "
                                 "the gate; drop it from one of the two")
            if not (isinstance(factor, (int, float)) and math.isfinite(factor) and factor >= 0.0):
                raise InputError(f"scales_until_stand.{term} must be a number >= 0, got {factor!r}")
        if self.scales_until_stand and not self.ramp_after_episode_length:
            raise InputError("scales_until_stand needs ramp_after_episode_length's gate (> 0), which says when the "
                             "walker stands: also --set ramp_after_episode_length=500")
        if bool(self.assist_steps) != any(self.env.assist_pitch_gains) or self.assist_steps < 0 or (
                self.assist_steps and self.algo == "reinforce") or (self.assist_before_gate and not self.assist_steps):
            raise InputError("assist_steps > 0 and env.assist_pitch_gains (kp, kd) go together (and assist_before_gate "
                             "needs them), with algo ppo or sac, "
                             f"got assist_steps = {self.assist_steps}, env.assist_pitch_gains = "
                             f"{tuple(self.env.assist_pitch_gains)}, algo = {self.algo}")
        if self.starts < 1 or (self.starts > 1 and not (
                self.algo != "reinforce" and 0 < self.start_steps < self.steps
                and all(math.isfinite(v) and v >= 0.0 for v in (self.start_distance_m, self.start_speed_mps)))):
            raise InputError("starts must be >= 1, and starts > 1 needs algo ppo or sac, 0 < start_steps < steps, "
                             f"start_distance_m >= 0 and start_speed_mps >= 0, got starts = {self.starts}, algo = "
                             f"{self.algo}, start_steps = {self.start_steps}, steps = {self.steps}, start_distance_m = "
                             f"{self.start_distance_m}, start_speed_mps = {self.start_speed_mps}")
        gates = (self.start_waveform_rms_deg, self.start_pv3_percent)
        if not (all(math.isfinite(v) and v >= 0.0 for v in gates) and (self.starts > 1 or not any(gates))
                and self.start_gait_episodes >= 1 and self.start_gait_seed >= 0):
            raise InputError("start_waveform_rms_deg and start_pv3_percent must be >= 0 (and > 0 needs starts > 1), "
                             "start_gait_episodes >= 1 and start_gait_seed >= 0, got start_waveform_rms_deg = "
                             f"{self.start_waveform_rms_deg}, start_pv3_percent = {self.start_pv3_percent}, starts = "
                             f"{self.starts}, start_gait_episodes = {self.start_gait_episodes}, start_gait_seed = "
                             f"{self.start_gait_seed}")
        for name, minimum in (("episodes", 1), ("steps", 1), ("envs", 1), ("keep_checkpoints", 1),
                              ("log_every_steps", 1), ("torch_threads", 1), ("update_threads", 0),
                              ("train_episode_steps", 0), ("checkpoint_every_steps", 0)):
            if getattr(self, name) < minimum:
                raise InputError(f"{name} must be >= {minimum}, got {getattr(self, name)}")
        if self.train_episode_steps and self.ramp_after_episode_length > self.train_episode_steps:
            raise InputError(f"ramp_after_episode_length = {self.ramp_after_episode_length} can never be reached in "
                             f"training episodes of train_episode_steps = {self.train_episode_steps}; lower the gate "
                             "or lengthen the episodes")
        if self.ppo.gamma_until_gate is not None and not (
                0.0 < self.ppo.gamma_until_gate < 1.0 and self.algo == "ppo" and self.ramp_after_episode_length):
            raise InputError("ppo.gamma_until_gate must be in (0, 1), with algo ppo and a gate "
                             f"(ramp_after_episode_length > 0), got {self.ppo.gamma_until_gate}, algo = {self.algo}, "
                             f"ramp_after_episode_length = {self.ramp_after_episode_length}")
        if self.ppo.mirror_policy and self.ppo.use_sde:
            raise InputError("ppo.mirror_policy needs Gaussian noise per action: also --set ppo.use_sde=false")
        if self.init_from and self.algo == "reinforce":
            raise InputError("init_from (a warm start) is for ppo and sac; leave it empty for reinforce")
        if self.vec_env not in VEC_ENVS:
            raise unknown_name("vec_env", self.vec_env, VEC_ENVS)
        if self.algo == "reinforce" and self.vec_env == "subproc":
            raise InputError("vec_env = subproc is for ppo and sac; reinforce steps its episodes in-process (dummy) "
                             "or on shared memory (shared)")
        if self.vec_env == "shared" and not 0 <= self.vec_workers < self.envs:
            raise InputError(f"vec_workers must be in 0..{self.envs - 1} (envs - 1) with vec_env = shared, "
                             f"got {self.vec_workers}")
        if self.vec_main_envs < 0 or self.vec_main_envs > self.envs - self.vec_workers:
            raise InputError(f"vec_main_envs must be in 0..{self.envs - self.vec_workers}, got {self.vec_main_envs}")
        if not 0.0 <= self.ppo.learning_rate_decay_from < 1.0:
            raise InputError(f"ppo.learning_rate_decay_from must be in [0, 1), got {self.ppo.learning_rate_decay_from}")
        if self.reinforce.max_env_steps is not None and self.reinforce.max_env_steps < 1:
            raise InputError(f"reinforce.max_env_steps must be >= 1 or none, got {self.reinforce.max_env_steps}")
        if self.reinforce.activation not in ("tanh", "relu", "elu"):
            raise unknown_name("activation", self.reinforce.activation, ("tanh", "relu", "elu"))
        if self.reinforce.loss_reduction not in ("sum", "mean"):
            raise unknown_name("loss_reduction", self.reinforce.loss_reduction, ("sum", "mean"))
        if self.reinforce.log_std_bound not in ("tanh", "clamp"):
            raise unknown_name("log_std_bound", self.reinforce.log_std_bound, ("tanh", "clamp"))
        if self.reinforce.mean_squash not in ("tanh", "none"):
            raise unknown_name("mean_squash", self.reinforce.mean_squash, ("tanh", "none"))
        if not self.reinforce.log_std_min < self.reinforce.log_std_init < self.reinforce.log_std_max:
            raise InputError(f"reinforce.log_std_init must lie strictly between log_std_min and log_std_max, got "
                             f"{self.reinforce.log_std_init} outside ({self.reinforce.log_std_min}, "
                             f"{self.reinforce.log_std_max})")
        if self.reinforce.value_steps < 1:
            raise InputError(f"reinforce.value_steps must be >= 1, got {self.reinforce.value_steps}")
        if not 0.0 < self.reinforce.value_norm_rate <= 1.0:
            raise InputError(f"reinforce.value_norm_rate must be in (0, 1], got {self.reinforce.value_norm_rate}")
        return self

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        data["env"] = self.env.to_dict()
        return data

    def to_toml(self) -> str:
        return dict_to_toml(self.to_dict())


def config_from_dict(data: dict[str, Any], base: TrainConfig | None = None, source: str = "config") -> TrainConfig:
    """A :class:`TrainConfig` from nested ``data``; unknown keys and wrong types are errors."""
    config = base if base is not None else TrainConfig()
    if isinstance(data.get("reinforce"), dict):
        data = {**data, "reinforce": upgrade_reinforce_section(data["reinforce"])}
    _apply(config, data, prefix="", source=source)
    return config.validate()


def read_toml_file(path: str | Path, kind: str = "config", hint: str = "") -> dict[str, Any]:
    """The tables of a TOML file; a missing or malformed file is a one-line :class:`InputError`."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such {kind} file; check the path{hint}")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: not valid TOML ({error}); fix the syntax") from None


def load_config_file(path: str | Path, base: TrainConfig | None = None) -> TrainConfig:
    """A config file's TrainConfig. A top-level ``extends = "other.toml"`` (relative to the file) starts
    from that file's settings: its tables merge key by key, and any other value of this file replaces it."""
    return config_from_dict(read_config_tables(Path(path)), base, source=str(path))


def read_config_tables(path: Path, chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The settings of a config file with its ``extends`` chain resolved."""
    data = read_toml_file(path, hint=f" (named by extends in {chain[-1]})" if chain else "")
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str) or not parent:
        raise InputError(f"{path}: extends must name a config file, got {parent!r}")
    parent_path = (path.parent / parent).resolve()
    if parent_path in chain or parent_path == path.resolve():
        raise InputError(f"{path}: extends {parent!r} makes a loop of config files; remove one of the extends")
    return merge_tables(read_config_tables(parent_path, chain + (path.resolve(),)), data)


def merge_tables(base: dict[str, Any], update: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``update`` laid over it: tables merge recursively, other values are replaced."""
    merged = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = merge_tables(merged[key], value)
        else:
            merged[key] = value
    return merged


def apply_overrides(config: TrainConfig, items: list[str]) -> TrainConfig:
    """A copy of ``config`` with ``key=value`` strings applied (dotted keys; values parsed as TOML, else as
    text), validated; ``config`` itself is left as it was, also when an item is refused."""
    config = copy.deepcopy(config)
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--set {item!r} is not KEY=VALUE; for example --set reinforce.gamma=0.995")
        try:
            value = tomllib.loads(f"v = {raw.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw.strip()
        nested: dict[str, Any] = {}
        cursor = nested
        parts = key.split(".")
        for part in parts[:-1]:
            cursor = cursor.setdefault(part, {})
        cursor[parts[-1]] = value
        _apply(config, nested, prefix="", source="--set")
    return config.validate()


def apply_values(config: TrainConfig, values: dict[str, Any], source: str) -> TrainConfig:
    """Set fields from nested ``values`` with the same names and type checks as ``--set``
    (validated with the rest by :func:`apply_overrides` or :meth:`TrainConfig.validate`)."""
    _apply(config, values, prefix="", source=source)
    return config


def _apply(target: Any, data: dict[str, Any], prefix: str, source: str) -> None:
    fields = {f.name: f for f in dataclasses.fields(target)}
    hints = typing.get_type_hints(type(target))
    for key, value in data.items():
        name = f"{prefix}{key}"
        if key not in fields:
            raise unknown_name(f"config key in {source}:", name, [f"{prefix}{k}" for k in fields])
        current = getattr(target, key)
        if isinstance(current, WalkerConfig):
            if not isinstance(value, dict):
                raise InputError(f"{source}: {name} is a table of settings, got {value!r}")
            setattr(target, key, current.updated(value, source=source, prefix=f"{name}."))
            continue
        if dataclasses.is_dataclass(current):
            if not isinstance(value, dict):
                raise InputError(f"{source}: {name} is a table of settings, got {value!r}")
            _apply(current, value, prefix=f"{name}.", source=source)
            continue
        if isinstance(current, dict) and isinstance(value, dict):
            setattr(target, key, {**current, **value})
            continue
        setattr(target, key, coerce(value, hints[key], name, source))


def dict_to_toml(data: dict[str, Any]) -> str:
    """Serialise nested dicts of scalars and lists to TOML (tables after scalars; TOML has no null, so a
    None is left out, and reads back as the field's default)."""
    lines: list[str] = []
    _toml_table(data, [], lines)
    return "\n".join(lines).strip() + "\n"


def _toml_table(data: dict[str, Any], path: list[str], lines: list[str]) -> None:
    scalars = {k: v for k, v in data.items() if not isinstance(v, dict) and v is not None}
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    if path and (scalars or not tables):
        lines.append(f"\n[{'.'.join(path)}]")
    for key, value in scalars.items():
        lines.append(f"{key} = {_toml_value(value)}")
    for key, value in tables.items():
        _toml_table(value, [*path, key], lines)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} to TOML")


def help_table(config: Any | None = None, prefix: str = "") -> list[tuple[str, str, str]]:
    """(key, default, help) of every field, nested keys dotted: the ``--set`` reference."""
    config = config if config is not None else TrainConfig()
    rows = []
    for item in dataclasses.fields(config):
        value = getattr(config, item.name)
        if dataclasses.is_dataclass(value):
            rows.extend(help_table(value, prefix=f"{prefix}{item.name}."))
        else:
            if value is None:
                shown = "none"
            elif isinstance(value, dict):
                shown = str(value) if value else "{}"
            else:
                shown = _toml_value(value)
            rows.append((f"{prefix}{item.name}", shown, item.metadata.get("help", "")))
    return rows
