"""Coarse-grained collection: rollout workers that act with their own policy copy, one sync per rollout.

Measures PPO-style collection env steps/s (SB3's actor-critic forward with
gSDE, k envs per process, ``n_steps`` per rollout) for:

- ``inproc``: one process, 2k envs, the policy batched over all of them (what
  DummyVecEnv + SB3 do, without SB3's buffer and callback overhead);
- ``workers``: 2 processes, each with a copy of the policy (weights sent once
  per rollout) and k envs, running their half of the rollout on their own and
  writing it to shared arrays; the parent only waits once per rollout.

and the 2-core random-action limit right before. On this project's VMs a
per-step hand-off between processes costs up to ~1 ms and the scheduler packs
short-lived wake-ups onto one vCPU; workers that stay busy for a whole rollout
get a vCPU each, like the random-action processes.

Usage: ``python benchmarks/rollout_workers.py [--envs-per-worker K] [--n-steps N] [--rollouts R]``
"""

from __future__ import annotations

import argparse
import io
import multiprocessing as mp
import time

import numpy as np
import torch

from ppo_pipeline import random_limit_steps_per_s

from planargait.learn import TrainConfig


def _policy(config: TrainConfig, n_envs: int):
    from stable_baselines3.common.vec_env import DummyVecEnv

    from planargait.learn.environments import TrainingEnvFactory
    from planargait.learn.sb3 import build_model

    venv = DummyVecEnv([TrainingEnvFactory(config, monitor=True)])
    model = build_model(config, venv)
    return model.policy, venv


def run_rollout(policy, envs: list, obs: np.ndarray, n_steps: int, sde_sample_freq: int,
                out_obs: np.ndarray, out_actions: np.ndarray, out_rewards: np.ndarray) -> np.ndarray:
    """``n_steps`` steps of ``envs`` acting with ``policy``; writes the rollout, returns the last obs."""
    k = len(envs)
    for t in range(n_steps):
        if policy.use_sde and t % sde_sample_freq == 0:
            policy.reset_noise(k)
        with torch.no_grad():
            actions, _, _ = policy(torch.as_tensor(obs))
        actions = np.clip(actions.numpy(), -1.0, 1.0)
        out_obs[t] = obs
        out_actions[t] = actions
        for i, env in enumerate(envs):
            ob, reward, terminated, truncated, _ = env.step(actions[i])
            if terminated or truncated:
                ob, _ = env.reset()
            obs[i] = ob
            out_rewards[t, i] = reward
    return obs


def _worker(conn, config: TrainConfig, k: int, first_seed: int, n_steps: int, buffers) -> None:
    torch.set_num_threads(1)
    from planargait.learn.environments import make_training_env

    policy, venv = _policy(config, k)
    envs = [make_training_env(config) for _ in range(k)]
    obs = np.stack([env.reset(seed=first_seed + i)[0] for i, env in enumerate(envs)]).astype(np.float32)
    out_obs, out_actions, out_rewards = (np.frombuffer(b, dtype=np.float32).reshape(n_steps, k, -1) for b in buffers)
    while True:
        message = conn.recv_bytes()
        if message == b"c":
            break
        policy.load_state_dict(torch.load(io.BytesIO(message)))
        obs = run_rollout(policy, envs, obs, n_steps, config.ppo.sde_sample_freq, out_obs, out_actions,
                          out_rewards[..., 0])
        conn.send_bytes(b"")
    venv.close()


def measure(config: TrainConfig, k: int, n_steps: int, rollouts: int) -> tuple[float, float]:
    """Collection env steps/s: (in-process with 2k envs, 2 workers of k envs each)."""
    from planargait.learn.environments import make_training_env

    policy, venv = _policy(config, 2 * k)
    envs = [make_training_env(config) for _ in range(2 * k)]
    obs = np.stack([env.reset(seed=i)[0] for i, env in enumerate(envs)]).astype(np.float32)
    bufs = (np.zeros((n_steps, 2 * k, 22), np.float32), np.zeros((n_steps, 2 * k, 6), np.float32),
            np.zeros((n_steps, 2 * k), np.float32))
    start = time.perf_counter()
    for _ in range(rollouts):
        obs = run_rollout(policy, envs, obs, n_steps, config.ppo.sde_sample_freq, *bufs)
    inproc = rollouts * n_steps * 2 * k / (time.perf_counter() - start)
    for env in envs:
        env.close()

    ctx = mp.get_context("forkserver")
    conns, procs = [], []
    for w in range(2):
        buffers = [ctx.RawArray("f", n_steps * k * d) for d in (22, 6, 1)]
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_worker, args=(child, config, k, w * k, n_steps, buffers), daemon=True)
        proc.start()
        conns.append(parent)
        procs.append(proc)
    weights = io.BytesIO()
    torch.save(policy.state_dict(), weights)
    for conn in conns:  # one rollout to warm up (imports, env creation)
        conn.send_bytes(weights.getvalue())
    for conn in conns:
        conn.recv_bytes()
    start = time.perf_counter()
    for _ in range(rollouts):
        weights = io.BytesIO()
        torch.save(policy.state_dict(), weights)
        for conn in conns:
            conn.send_bytes(weights.getvalue())
        for conn in conns:
            conn.recv_bytes()
    workers = rollouts * n_steps * 2 * k / (time.perf_counter() - start)
    for conn in conns:
        conn.send_bytes(b"c")
    for proc in procs:
        proc.join()
    venv.close()
    return inproc, workers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs-per-worker", type=int, nargs="*", default=[4, 8])
    parser.add_argument("--n-steps", type=int, default=512)
    parser.add_argument("--rollouts", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = TrainConfig(algo="ppo")
    print(f"{'envs':>5s} {'limit':>6s} {'inproc':>16s} {'2 workers':>16s}")
    for _ in range(args.repeats):
        for k in args.envs_per_worker:
            limit = random_limit_steps_per_s(config, 4000)
            inproc, workers = measure(config, k, args.n_steps, args.rollouts)
            print(f"{2 * k:5d} {limit:6.0f} {inproc:7.0f} = {inproc / limit:4.2f}x {workers:7.0f} = {workers / limit:4.2f}x",
                  flush=True)


if __name__ == "__main__":
    main()
