"""PPO env steps/s of vector-env and update settings, side by side, against the 2-core limit.

The reference is the *2-core random-action limit*: 2 processes, each stepping
one training walker (``gait_info=False``) with random actions, total steps/s;
measured right before each candidate (the load of other processes varies). Each
candidate then trains Stable-Baselines3 PPO (planargait's ``build_model``,
VecNormalize and ``_RunCallback`` as in ``planargait train``) for ``--updates``
rollouts + updates after one warm-up rollout + update, and reports:

- env steps/s over the whole learn loop (collection + update), and its ratio to
  the limit (target >= 0.4x);
- the time split between ``collect_rollouts`` and ``train`` (the update), and
  env steps/s during collection alone.

Candidates (``--only NAME ...`` picks some; see ``CANDIDATES``): ``dummy`` is
DummyVecEnv (the baseline, ``dummy8_zoo``: 8 envs, the Zoo's n_steps 512,
minibatch 128, 20 epochs); ``shm1+m`` SharedMemoryVecEnv with one worker and a
block of envs in this process, ``shm2`` with two workers (``_block``: no spin);
``shm0`` the same vec env with no worker (DummyVecEnv with lean infos); ``gym``
Gymnasium's AsyncVectorEnv(shared_memory=True), one process per env, behind an
SB3 adapter; ``bB eE`` minibatch B, E epochs; ``_t2`` 2 torch threads in the update.

Usage: ``python benchmarks/ppo_pipeline.py [--updates N] [--only NAME ...] [--config TOML]``
(``--config configs/humanlike_mirror_fast_ppo.toml --only shm1+m12_32 shm1+m16_32_t2 ...``
measures the fast humanlike recipe with other balances of envs and update threads).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from common import random_limit_steps_per_s, time_phases

from planargait.learn import TrainConfig
from planargait.learn.config import apply_overrides, load_config_file


# -- the 2-core random-action limit ---------------------------------------------


# -- vector envs -------------------------------------------------------------------


class GymAsyncAdapter:
    """Gymnasium ``AsyncVectorEnv(shared_memory=True)`` as an SB3 ``VecEnv`` (for comparison only).

    Gymnasium 1.x auto-resets on the *next* step (``autoreset_mode`` NEXT_STEP by
    default); SAME_STEP is the SB3 convention, with the terminal observation in
    ``infos["final_obs"]``.
    """

    @staticmethod
    def build(env_fns: list[Callable[[], Any]]):
        import gymnasium as gym
        from stable_baselines3.common.vec_env.base_vec_env import VecEnv

        class _Adapter(VecEnv):
            def __init__(self) -> None:
                self.venv = gym.vector.AsyncVectorEnv(
                    env_fns, shared_memory=True, context="forkserver",
                    autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
                super().__init__(self.venv.num_envs, self.venv.single_observation_space,
                                 self.venv.single_action_space)

            def reset(self):
                seeds = self._seeds if any(s is not None for s in self._seeds) else None
                obs, _ = self.venv.reset(seed=seeds)
                self._reset_seeds()
                return obs

            def step_async(self, actions):
                self.venv.step_async(actions)

            def step_wait(self):
                obs, rewards, terminated, truncated, info = self.venv.step_wait()
                dones = terminated | truncated
                # Per-step reward terms, as _RunCallback reads them (the vector info batches them).
                terms = [key for key in info if key.startswith("reward_")]
                infos: list[dict] = [{key: info[key][i] for key in terms} for i in range(self.num_envs)]
                for i in np.flatnonzero(dones):
                    final = info["final_info"]
                    infos[i] = {key: ({k: v[i] for k, v in value.items()} if isinstance(value, dict) else value[i])
                                for key, value in final.items() if not key.startswith("_")}
                    infos[i]["terminal_observation"] = info["final_obs"][i]
                    infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                return obs, rewards.astype(np.float32), dones, infos

            def close(self):
                self.venv.close()

            def get_attr(self, attr_name, indices=None):
                return list(self.venv.get_attr(attr_name))

            def set_attr(self, attr_name, value, indices=None):
                self.venv.set_attr(attr_name, value)

            def env_method(self, method_name, *args, indices=None, **kwargs):
                return list(self.venv.call(method_name, *args, **kwargs))

            def env_is_wrapped(self, wrapper_class, indices=None):
                return [True] * self.num_envs  # every env here is Monitor-wrapped

        return _Adapter()


def build_venv(config: TrainConfig, kind: str, n_envs: int, n_workers: int, main_envs: int | None = None):
    """The vector env of a candidate, with VecNormalize as ``planargait.learn.sb3.build_vec_env``."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from planargait.learn.environments import TrainingEnvFactory
    from planargait.learn.vecenv import SharedMemoryVecEnv

    factories = [TrainingEnvFactory(config, monitor=True) for _ in range(n_envs)]
    if kind == "dummy":
        venv = DummyVecEnv(factories)
    elif kind in ("shm", "shm_block"):
        # n_workers 0 or 1: a block of envs in this process (and one worker); 2: two workers, none here.
        venv = SharedMemoryVecEnv(factories, n_workers=n_workers, main_block=n_workers < 2, pin=False,
                                  spin_s=0.0 if kind == "shm_block" else 0.05, main_envs=main_envs)
    elif kind == "gym":
        venv = GymAsyncAdapter.build(factories)
    else:
        raise ValueError(kind)
    venv.seed(config.seed)
    return VecNormalize(venv, norm_obs=True, norm_reward=False, gamma=config.ppo.gamma)


# -- PPO with timing ---------------------------------------------------------------


@dataclass
class _StubSession:
    """What ``_RunCallback`` asks of a training session, doing nothing."""

    config: TrainConfig
    rows: int = 0
    stop: Any = field(default_factory=lambda: type("Stop", (), {"requested": False})())

    def record(self, row: dict, advance: int) -> None:
        self.rows += 1

    def checkpoint_due(self) -> bool:
        return False


@dataclass
class Candidate:
    name: str
    kind: str
    n_envs: int
    n_workers: int = 2
    overrides: tuple[str, ...] = ()
    main_envs: int | None = None
    update_threads: int = 1


@dataclass
class Measurement:
    steps: int
    collect_s: float
    train_s: float

    @property
    def steps_per_s(self) -> float:
        return self.steps / (self.collect_s + self.train_s)

    @property
    def collect_steps_per_s(self) -> float:
        return self.steps / self.collect_s


def measure_ppo(candidate: Candidate, updates: int, base: TrainConfig | None = None) -> Measurement:
    """PPO env steps/s of one candidate over ``updates`` rollouts + updates (after one warm-up),
    with the candidate's overrides on ``base`` (default: ``TrainConfig(algo="ppo")``)."""
    from dataclasses import replace

    from stable_baselines3.common.logger import Logger

    from planargait.learn.sb3 import _Capture, _RunCallback, build_model, set_update_threads

    config = replace(base or TrainConfig(algo="ppo"), envs=candidate.n_envs)
    config = apply_overrides(config, list(candidate.overrides))
    venv = build_venv(config, candidate.kind, candidate.n_envs, candidate.n_workers, candidate.main_envs)
    model = build_model(config, venv)
    capture = _Capture()
    model.set_logger(Logger(folder=None, output_formats=[capture]))
    set_update_threads(model, candidate.update_threads)
    timings = time_phases(model)
    from types import SimpleNamespace

    learner = SimpleNamespace(config=config, counters={"env_steps": 0, "episodes": 0, "updates": 0},
                              state_dict=dict)
    callback = _RunCallback(learner, _StubSession(config), capture)
    rollout = config.ppo.n_steps * candidate.n_envs
    try:
        model.learn(total_timesteps=rollout * (updates + 1), callback=callback, progress_bar=False)
    finally:
        venv.close()
    # learn collects one more rollout only if the budget is not reached: exactly updates + 1 here.
    return Measurement(rollout * updates, sum(timings["collect"][1:]), sum(timings["train"][1:]))


B4096E10 = ("ppo.batch_size=4096", "ppo.n_epochs=10")
B4096E5 = ("ppo.batch_size=4096", "ppo.n_epochs=5")
N128B1024E10 = ("ppo.n_steps=128", "ppo.batch_size=1024", "ppo.n_epochs=10")
CANDIDATES = [
    Candidate("dummy8_zoo", "dummy", 8),
    Candidate("shm1+m_8_zoo", "shm", 8, n_workers=1),
    Candidate("shm2_8_zoo", "shm", 8, n_workers=2),
    Candidate("dummy16_b4096e10", "dummy", 16, overrides=B4096E10),
    Candidate("shm0_16_b4096e10", "shm", 16, n_workers=0, overrides=B4096E10),
    Candidate("shm1+m_16_b4096e10", "shm", 16, n_workers=1, overrides=B4096E10),
    Candidate("shm1+m_16_b4096e10_block", "shm_block", 16, n_workers=1, overrides=B4096E10),
    Candidate("shm2_16_b4096e10", "shm", 16, n_workers=2, overrides=B4096E10),
    Candidate("shm1+m6_16_b4096e10", "shm", 16, n_workers=1, overrides=B4096E10, main_envs=6),
    Candidate("shm1+m4_16_b4096e5", "shm", 16, n_workers=1, overrides=B4096E5, main_envs=4),
    Candidate("shm1+m6_16_b4096e5", "shm", 16, n_workers=1, overrides=B4096E5, main_envs=6),
    Candidate("shm1+m12_32_b4096e5", "shm", 32, n_workers=1, overrides=B4096E5, main_envs=12),
    Candidate("shm2_16_b4096e10_block", "shm_block", 16, n_workers=2, overrides=B4096E10),
    Candidate("shm1+m_16_b2048e10", "shm", 16, n_workers=1, overrides=("ppo.batch_size=2048", "ppo.n_epochs=10")),
    Candidate("shm1+m_16_b4096e5", "shm", 16, n_workers=1, overrides=("ppo.batch_size=4096", "ppo.n_epochs=5")),
    Candidate("dummy16_b4096e5", "dummy", 16, overrides=("ppo.batch_size=4096", "ppo.n_epochs=5")),
    Candidate("shm0_16_b4096e5", "shm", 16, n_workers=0, overrides=("ppo.batch_size=4096", "ppo.n_epochs=5")),
    Candidate("shm1+m_16_b4096e10_t2", "shm", 16, n_workers=1, overrides=B4096E10, update_threads=2),
    Candidate("dummy16_b4096e10_t2", "dummy", 16, overrides=B4096E10, update_threads=2),
    Candidate("gym16_b4096e10", "gym", 16, overrides=B4096E10),
    Candidate("shm1+m12_32_n128b1024e10", "shm", 32, n_workers=1, overrides=N128B1024E10, main_envs=12),
    Candidate("shm1+m12_32_n128b1024e10_t2", "shm", 32, n_workers=1, overrides=N128B1024E10, main_envs=12,
              update_threads=2),
    Candidate("shm1+m12_32_n128b512e5", "shm", 32, n_workers=1, main_envs=12,
              overrides=("ppo.n_steps=128", "ppo.batch_size=512", "ppo.n_epochs=5")),
    Candidate("shm1+m12_32_n128b1024e5", "shm", 32, n_workers=1, main_envs=12,
              overrides=("ppo.n_steps=128", "ppo.batch_size=1024", "ppo.n_epochs=5")),
    # With --config configs/humanlike_mirror_fast_ppo.toml (its own n_steps, minibatch and epochs):
    # how many of the 32 envs step in this process, and torch threads in the update.
    *[Candidate(f"shm1+m{main}_32{suffix}", "shm", 32, n_workers=1, main_envs=main, update_threads=threads)
      for main in (12, 14, 16, 18, 20) for suffix, threads in (("", 1), ("_t2", 2))],
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--updates", type=int, default=2, help="timed rollouts + updates per candidate")
    parser.add_argument("--random-steps", type=int, default=4000, help="steps per process of the random limit")
    parser.add_argument("--only", nargs="*", default=None, help="candidate names (default: all)")
    parser.add_argument("--config", type=Path, default=None,
                        help="a TOML config as the base of every candidate (default: TrainConfig(algo='ppo'))")
    args = parser.parse_args()
    base_config = load_config_file(args.config) if args.config else None
    torch.set_num_threads(1)
    chosen = [c for c in CANDIDATES if args.only is None or c.name in args.only]
    base = base_config or TrainConfig(algo="ppo")
    print(f"{'candidate':24s} {'steps/s':>8s} {'limit':>6s} {'x limit':>8s} {'collect s':>10s} {'update s':>9s} "
          f"{'update %':>9s} {'collect steps/s':>16s}", flush=True)
    for candidate in chosen:
        # The limit right before each candidate: the load from other processes changes.
        limit = random_limit_steps_per_s(base, args.random_steps)
        m = measure_ppo(candidate, args.updates, base_config)
        share = m.train_s / (m.collect_s + m.train_s)
        print(f"{candidate.name:24s} {m.steps_per_s:8.0f} {limit:6.0f} {m.steps_per_s / limit:8.2f} {m.collect_s:10.2f} "
              f"{m.train_s:9.2f} {share:9.0%} {m.collect_steps_per_s:16.0f}", flush=True)


if __name__ == "__main__":
    main()
