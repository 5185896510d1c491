"""PPO update cost of Stable-Baselines3 (torch) against SBX (JAX) on CPU, side by side.

Both train the walker with the same settings (16 envs in-process, n_steps 512,
the Zoo's 256-256 ReLU networks, no gSDE: SBX's PPO has none) for ``--updates``
rollouts + updates after one warm-up (JAX compiles there), and print seconds per
update and per rollout. SBX is not a planargait dependency: run this with an
interpreter that has ``sbx-rl`` (e.g. a separate venv whose ``.pth`` adds the
project's site-packages), not the project's venv.

Usage: ``python benchmarks/sbx_update_cost.py [--updates N] [--batch B] [--epochs E]``
"""

from __future__ import annotations

import argparse

import torch
from common import time_phases


def timed_learn(model, updates: int, rollout: int) -> tuple[float, float]:
    """Seconds per ``collect_rollouts`` and per ``train`` (mean over ``updates`` after the first)."""
    timings = time_phases(model)
    model.learn(total_timesteps=rollout * (updates + 1), progress_bar=False)
    mean = lambda values: sum(values[1:]) / len(values[1:])  # noqa: E731
    return mean(timings["collect"]), mean(timings["train"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--updates", type=int, default=2)
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--batch", type=int, nargs="*", default=[128, 4096])
    parser.add_argument("--epochs", type=int, default=10)
    args = parser.parse_args()
    torch.set_num_threads(1)
    import sbx
    import stable_baselines3 as sb3
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from planargait.learn import TrainConfig
    from planargait.learn.environments import TrainingEnvFactory

    config = TrainConfig(algo="ppo")
    n_steps = config.ppo.n_steps
    rollout = n_steps * args.envs
    print(f"{args.envs} envs x n_steps {n_steps} = {rollout} samples per update, {args.epochs} epochs")
    for batch in args.batch:
        for name, module in (("sb3 (torch)", sb3), ("sbx (jax)", sbx)):
            venv = VecNormalize(DummyVecEnv([TrainingEnvFactory(config, monitor=True) for _ in range(args.envs)]), gamma=0.99)
            venv.seed(0)
            arch = dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=torch.nn.ReLU)
            if module is sbx:
                import flax.linen as nn

                arch = dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), activation_fn=nn.relu)
            model = module.PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=batch, n_epochs=args.epochs,
                               learning_rate=3e-5, gamma=0.99, gae_lambda=0.92, seed=0, device="cpu",
                               policy_kwargs=arch, verbose=0)
            collect_s, train_s = timed_learn(model, args.updates, rollout)
            venv.close()
            print(f"batch {batch:5d} {name:12s} collect {collect_s:6.2f} s  update {train_s:6.2f} s  "
                  f"=> {rollout / (collect_s + train_s):6.0f} env steps/s in-process", flush=True)


if __name__ == "__main__":
    main()
