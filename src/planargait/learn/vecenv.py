"""A multi-env-per-worker vector env on shared memory, for PPO, SAC and REINFORCE.

``EnvPool`` starts ``W`` worker processes (default 2, one per core), each owning
``k`` environments (one PyBullet client each, created inside the worker). The
observations, actions, rewards and end flags of all envs live in shared arrays;
one step costs one one-byte message to each worker and one reply each, which is
empty unless an episode ended there. Per-step ``info`` dicts never cross the
process boundary: each worker sums the ``reward_<term>`` values of an episode
and sends them, with Monitor's ``episode`` dict and the terminal observation,
only at the step that ends it.

``SharedMemoryVecEnv`` puts the pool behind Stable-Baselines3's ``VecEnv``
(auto-reset, ``terminal_observation`` and ``TimeLimit.truncated`` in ``info``,
as ``SubprocVecEnv`` does). Its ``infos`` hold, at the step that ends an
episode, the episode's sum of each ``reward_<term>`` and Monitor's ``episode``;
at other steps they are empty. planargait's ``_RunCallback`` adds the
``reward_<term>`` values of every step, so it gets the same episode totals.

The same pool steps only a subset of its envs without auto-reset
(``EnvPool.step(..., active=mask, auto_reset=False)``), which is what
REINFORCE's ``collect_episodes`` needs (see ``collect_episodes_pool``).

Seeding: env ``i`` is reset with ``seeds[i]`` like in ``DummyVecEnv``, and later
resets continue that env's own generator, so a pool gives the same episodes as
``DummyVecEnv`` with the same seeds and actions, whatever ``W`` (tested).

Workers start with ``forkserver`` (default) or ``spawn``, never ``fork``: a
PyBullet client, torch's thread pool and open files in the parent are not
fork-safe. Env factories must be picklable (``planargait.learn.sb3._EnvFactory``
is), and scripts that build a pool need an ``if __name__ == "__main__":`` guard.
"""

from __future__ import annotations

import multiprocessing as mp
import pickle
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import (
    CloudpickleWrapper,
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

SUM_PREFIX = "reward_"
"""Info keys with this prefix are summed over the episode in the worker."""
KEEP_KEYS = ("episode",)
"""Info keys copied from the last step of an episode (Monitor's ``episode`` dict)."""

_STEP = b"s"
_ERROR = b"E"


@dataclass
class EpisodeEnd:
    """What a worker reports about an episode that ended at this step."""

    env: int
    terminated: bool
    truncated: bool
    terminal_obs: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)
    """Summed ``reward_<term>`` values and ``KEEP_KEYS`` of the last step's info."""


@dataclass
class _Shared:
    """The shared arrays of a pool (created in the parent, mapped in the workers)."""

    obs: Any
    actions: Any
    rewards: Any
    terminated: Any
    truncated: Any
    active: Any
    n_envs: int
    obs_dim: int
    act_dim: int

    def views(self) -> tuple[np.ndarray, ...]:
        """NumPy views, in the order obs, actions, rewards, terminated, truncated, active."""
        return (
            np.frombuffer(self.obs, dtype=np.float32).reshape(self.n_envs, self.obs_dim),
            np.frombuffer(self.actions, dtype=np.float32).reshape(self.n_envs, self.act_dim),
            np.frombuffer(self.rewards, dtype=np.float64),
            np.frombuffer(self.terminated, dtype=np.uint8),
            np.frombuffer(self.truncated, dtype=np.uint8),
            np.frombuffer(self.active, dtype=np.uint8),
        )


def _worker(conn: Connection, shared: _Shared, first: int, env_fns: CloudpickleWrapper, torch_threads: int) -> None:
    """Own envs ``first .. first + len(env_fns) - 1``; serve commands until ``close``."""
    try:
        import torch

        torch.set_num_threads(torch_threads)
    except ImportError:  # pragma: no cover - torch is a dependency
        pass
    envs = [fn() for fn in env_fns.var]
    obs, actions, rewards, terminated, truncated, active = shared.views()
    mine = range(first, first + len(envs))
    sums: list[dict[str, float]] = [{} for _ in envs]
    auto_reset = True
    while True:
        try:
            message = conn.recv_bytes()
        except (EOFError, KeyboardInterrupt):
            break
        try:
            if message == _STEP:
                ended: list[EpisodeEnd] = []
                for local, i in enumerate(mine):
                    if not active[i]:
                        continue
                    ob, reward, term, trunc, info = envs[local].step(actions[i])
                    total = sums[local]
                    for key, value in info.items():
                        if key.startswith(SUM_PREFIX):
                            total[key] = total.get(key, 0.0) + value
                    rewards[i] = reward
                    terminated[i] = term
                    truncated[i] = trunc
                    if term or trunc:
                        summary = dict(total)
                        summary.update({key: info[key] for key in KEEP_KEYS if key in info})
                        ended.append(EpisodeEnd(i, bool(term), bool(trunc), np.asarray(ob, np.float32), summary))
                        sums[local] = {}
                        if auto_reset:
                            ob, _ = envs[local].reset()
                    obs[i] = ob
                conn.send_bytes(pickle.dumps(ended, pickle.HIGHEST_PROTOCOL) if ended else b"")
                continue
            command, data = pickle.loads(message)
            if command == "reset":
                seeds, options = data
                for local, i in enumerate(mine):
                    kwargs = {"options": options[i]} if options[i] else {}
                    obs[i], _ = envs[local].reset(seed=seeds[i], **kwargs)
                    sums[local] = {}
                reply: Any = None
            elif command == "auto_reset":
                auto_reset = bool(data)
                reply = None
            elif command == "spaces":
                reply = (envs[0].observation_space, envs[0].action_space)
            elif command == "get_attr":
                reply = [envs[i - first].get_wrapper_attr(data[0]) for i in data[1]]
            elif command == "set_attr":
                reply = [setattr(envs[i - first], data[0], data[1]) for i in data[2]]
            elif command == "env_method":
                name, args, kwargs, indices = data
                reply = [envs[i - first].get_wrapper_attr(name)(*args, **kwargs) for i in indices]
            elif command == "is_wrapped":
                from stable_baselines3.common.env_util import is_wrapped

                reply = [is_wrapped(envs[i - first], data[0]) for i in data[1]]
            elif command == "close":
                for env in envs:
                    env.close()
                conn.send_bytes(pickle.dumps(None))
                break
            else:
                raise ValueError(f"unknown command {command!r}")
            conn.send_bytes(pickle.dumps(reply, pickle.HIGHEST_PROTOCOL))
        except Exception:  # noqa: BLE001 - handed to the parent, which raises it
            conn.send_bytes(_ERROR + traceback.format_exc().encode())
    conn.close()


class EnvPool:
    """``n_workers`` processes stepping ``len(env_fns)`` envs, contiguous blocks of them each.

    ``obs`` is the shared observation array (``n_envs x obs_dim`` float32): it is
    overwritten by the next step, so copy what you keep.
    """

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], n_workers: int = 2,
                 start_method: str = "forkserver", torch_threads: int = 1) -> None:
        if start_method == "fork":
            raise ValueError("start_method 'fork' is not supported (PyBullet and torch are not fork-safe); "
                             "use 'forkserver' or 'spawn'")
        self.n_envs = len(env_fns)
        if self.n_envs < 1:
            raise ValueError("an EnvPool needs at least one env")
        self.n_workers = max(1, min(n_workers, self.n_envs))
        ctx = mp.get_context(start_method)
        # The spaces come from one env built here; the workers build their own.
        probe = env_fns[0]()
        self.observation_space, self.action_space = probe.observation_space, probe.action_space
        probe.close()
        obs_dim = int(np.prod(self.observation_space.shape))
        act_dim = int(np.prod(self.action_space.shape))
        n = self.n_envs
        self._shared = _Shared(
            obs=ctx.RawArray("f", n * obs_dim), actions=ctx.RawArray("f", n * act_dim),
            rewards=ctx.RawArray("d", n), terminated=ctx.RawArray("B", n), truncated=ctx.RawArray("B", n),
            active=ctx.RawArray("B", n), n_envs=n, obs_dim=obs_dim, act_dim=act_dim,
        )
        self.obs, self._actions, self.rewards, self.terminated, self.truncated, self._active = self._shared.views()
        self._active[:] = 1
        bounds = np.linspace(0, n, self.n_workers + 1).round().astype(int)
        self._blocks = [range(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
        self._conns: list[Connection] = []
        self._processes = []
        for block in self._blocks:
            parent, child = ctx.Pipe()
            fns = CloudpickleWrapper([env_fns[i] for i in block])
            process = ctx.Process(target=_worker, args=(child, self._shared, block.start, fns, torch_threads),
                                  daemon=True)
            process.start()
            child.close()
            self._conns.append(parent)
            self._processes.append(process)
        self._auto_reset = True
        self.closed = False

    # -------------------------------------------------------------- messages
    @staticmethod
    def _receive(conn: Connection) -> bytes:
        reply = conn.recv_bytes()
        if reply[:1] == _ERROR:
            raise RuntimeError("an EnvPool worker failed:\n" + reply[1:].decode())
        return reply

    def _call(self, command: str, per_worker: Callable[[range], Any] | None = None,
              workers: Sequence[int] | None = None) -> list[Any]:
        """Send ``(command, per_worker(block))`` to each of ``workers`` (all by default), gather replies."""
        targets = range(self.n_workers) if workers is None else workers
        for w in targets:
            data = per_worker(self._blocks[w]) if per_worker else None
            self._conns[w].send_bytes(pickle.dumps((command, data), pickle.HIGHEST_PROTOCOL))
        return [pickle.loads(self._receive(self._conns[w])) for w in targets]

    def _by_worker(self, indices: Sequence[int]) -> dict[int, list[int]]:
        """The env indices grouped by their worker, in worker order."""
        grouped: dict[int, list[int]] = {}
        for i in indices:
            w = next(w for w, block in enumerate(self._blocks) if i in block)
            grouped.setdefault(w, []).append(i)
        return grouped

    # ------------------------------------------------------------------- API
    def reset(self, seeds: Sequence[int | None] | None = None,
              options: Sequence[dict | None] | None = None) -> np.ndarray:
        """Reset every env (env ``i`` with ``seeds[i]``); returns the shared ``obs`` array."""
        seeds = list(seeds) if seeds is not None else [None] * self.n_envs
        options = list(options) if options is not None else [None] * self.n_envs
        self._call("reset", lambda block: (seeds, options))
        return self.obs

    def set_auto_reset(self, auto_reset: bool) -> None:
        """Whether an env that ends an episode is reset at once (the next obs is the new episode's)."""
        if auto_reset != self._auto_reset:
            self._call("auto_reset", lambda block: auto_reset)
            self._auto_reset = auto_reset

    def step(self, actions: np.ndarray, active: np.ndarray | None = None) -> list[EpisodeEnd]:
        """Step the envs (only those where ``active`` is true, if given) with ``actions``.

        Afterwards ``obs``, ``rewards``, ``terminated`` and ``truncated`` hold the
        results (rows of inactive envs unchanged); returns the episodes that ended.
        """
        self._actions[:] = np.asarray(actions, dtype=np.float32).reshape(self._actions.shape)
        if active is None:
            self._active[:] = 1
            workers: Sequence[int] = range(self.n_workers)
        else:
            self._active[:] = active
            workers = [w for w, block in enumerate(self._blocks) if self._active[block.start:block.stop].any()]
        for w in workers:
            self._conns[w].send_bytes(_STEP)
        ended: list[EpisodeEnd] = []
        for w in workers:
            reply = self._receive(self._conns[w])
            if reply:
                ended.extend(pickle.loads(reply))
        return ended

    def get_attr(self, name: str, indices: Sequence[int]) -> list[Any]:
        return self._gather("get_attr", indices, lambda mine: (name, mine))

    def set_attr(self, name: str, value: Any, indices: Sequence[int]) -> None:
        self._gather("set_attr", indices, lambda mine: (name, value, mine))

    def env_method(self, name: str, args: tuple, kwargs: dict, indices: Sequence[int]) -> list[Any]:
        return self._gather("env_method", indices, lambda mine: (name, args, kwargs, mine))

    def is_wrapped(self, wrapper: type, indices: Sequence[int]) -> list[bool]:
        return self._gather("is_wrapped", indices, lambda mine: (wrapper, mine))

    def _gather(self, command: str, indices: Sequence[int], payload: Callable[[list[int]], Any]) -> list[Any]:
        """Run ``command`` on each env of ``indices``; the replies in the order of ``indices``."""
        grouped = self._by_worker(indices)
        workers = list(grouped)
        replies = self._call(command, lambda block: payload(grouped[self._blocks.index(block)]), workers)
        by_env = {i: value for w, reply in zip(workers, replies) for i, value in zip(grouped[w], reply)}
        return [by_env[i] for i in indices]

    def close(self) -> None:
        """Close the envs and stop the workers; safe to call more than once."""
        if self.closed:
            return
        self.closed = True
        for conn in self._conns:
            try:
                conn.send_bytes(pickle.dumps(("close", None)))
            except (BrokenPipeError, OSError):
                pass
        for conn in self._conns:
            try:
                conn.recv_bytes()
            except (EOFError, OSError):
                pass
            conn.close()
        for process in self._processes:
            process.join(timeout=5.0)
            if process.is_alive():
                process.terminate()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass


class SharedMemoryVecEnv(VecEnv):
    """Stable-Baselines3 ``VecEnv`` on an :class:`EnvPool` (auto-reset, lean infos; see the module doc)."""

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], n_workers: int = 2,
                 start_method: str = "forkserver", torch_threads: int = 1) -> None:
        self.pool = EnvPool(env_fns, n_workers=n_workers, start_method=start_method, torch_threads=torch_threads)
        super().__init__(self.pool.n_envs, self.pool.observation_space, self.pool.action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> VecEnvObs:
        obs = self.pool.reset(self._seeds, self._options).copy()
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        assert self._actions is not None, "step_async before step_wait"
        ended = self.pool.step(self._actions)
        self._actions = None
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for end in ended:
            info = infos[end.env]
            info.update(end.info)
            info["terminal_observation"] = end.terminal_obs
            info["TimeLimit.truncated"] = end.truncated and not end.terminated
        dones = (self.pool.terminated | self.pool.truncated).astype(bool)
        return self.pool.obs.copy(), self.pool.rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.pool.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return self.pool.get_attr(attr_name, list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self.pool.set_attr(attr_name, value, list(self._get_indices(indices)))

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        return self.pool.env_method(method_name, method_args, method_kwargs, list(self._get_indices(indices)))

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return self.pool.is_wrapped(wrapper_class, list(self._get_indices(indices)))

    def get_images(self) -> Sequence[np.ndarray | None]:
        raise NotImplementedError("SharedMemoryVecEnv does not render; use DummyVecEnv to render")
