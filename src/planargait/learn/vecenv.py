"""A multi-env-per-worker vector env on shared memory, for PPO, SAC and REINFORCE.

``EnvPool`` steps its envs in *lanes*: by default one block of envs in this
process and one block in one worker process (two lanes for two cores); any
number of workers, with or without the block here, can be asked for. Each worker
owns its envs (one PyBullet client each, created inside the worker). The
observations, actions, rewards and end flags of all envs live in shared arrays;
one step costs one one-byte message to each worker and one reply each, which is
empty unless an episode ended there. Per-step ``info`` dicts never cross the
process boundary: each lane sums the ``reward_<term>`` values of an episode and
reports them, with Monitor's ``episode`` dict, the last ``x_position`` and the
terminal observation, only at the step that ends it.

Hand-offs: both sides spin on shared doorbells for up to ``spin_s`` (yielding the
CPU to any other runnable process at each turn) before blocking on the pipe.
On the 2-vCPU Firecracker VMs this project runs on, a blocked process takes up to
~1 ms to wake on the other vCPU, which is as long as stepping 4 walkers. With
``pin`` each process is also pinned to its own CPU; that helps only on an
otherwise idle machine and collapses under other load (measured: see
``benchmarks/ppo_pipeline.py``), so it is off by default.

``SharedMemoryVecEnv`` puts the pool behind Stable-Baselines3's ``VecEnv``
(auto-reset, ``terminal_observation`` and ``TimeLimit.truncated`` in ``info``,
as ``SubprocVecEnv`` does). Its ``infos`` hold, at the step that ends an
episode, the episode's sum of each ``reward_<term>``, Monitor's ``episode`` and the
last ``x_position``; at other steps they are empty. planargait's ``_RunCallback`` adds the
``reward_<term>`` values of every step, so it gets the same episode totals.

The same pool steps only a subset of its envs without auto-reset
(``EnvPool.step(..., active=mask)`` after ``set_auto_reset(False)``), which is
what REINFORCE's ``collect_episodes`` needs: see ``planargait.learn.reinforce.collect_episodes_pool``.

Seeding: env ``i`` is reset with ``seeds[i]`` like in ``DummyVecEnv``, and later
resets continue that env's own generator, so a pool gives the same episodes as
``DummyVecEnv`` with the same seeds and actions, whatever its lanes (tested).

Workers start with ``forkserver`` (default) or ``spawn``, never ``fork``: a
PyBullet client, torch's thread pool and open files in the parent are not
fork-safe. Env factories must be picklable (``planargait.learn.environments.TrainingEnvFactory``
is), and scripts that build a pool need an ``if __name__ == "__main__":`` guard.
The doorbells rely on x86's store order (data written before the counter).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import pickle
import time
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
KEEP_KEYS = ("episode", "x_position")
"""Info keys copied from the last step of an episode (Monitor's ``episode`` dict, and the torso's
``x_position`` that ``TrainConfig.ramp_after_speed_mps``'s gate reads)."""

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
    bells: Any
    """Per worker: messages sent to it (a doorbell it spins on; the message itself is in the pipe)."""
    answers: Any
    """Per worker: replies it sent (a doorbell the parent spins on)."""
    n_envs: int
    obs_dim: int
    act_dim: int
    n_workers: int

    def views(self) -> tuple[np.ndarray, ...]:
        """NumPy views: obs, actions, rewards, terminated, truncated, active, bells, answers."""
        return (
            np.frombuffer(self.obs, dtype=np.float32).reshape(self.n_envs, self.obs_dim),
            np.frombuffer(self.actions, dtype=np.float32).reshape(self.n_envs, self.act_dim),
            np.frombuffer(self.rewards, dtype=np.float64),
            np.frombuffer(self.terminated, dtype=np.uint8),
            np.frombuffer(self.truncated, dtype=np.uint8),
            np.frombuffer(self.active, dtype=np.uint8),
            np.frombuffer(self.bells, dtype=np.int64),
            np.frombuffer(self.answers, dtype=np.int64),
        )


def _wait(counter: np.ndarray, index: int, seen: int, spin_s: float) -> None:
    """Spin until ``counter[index] != seen`` or ``spin_s`` has passed (then the caller blocks on its pipe).

    On this kind of VM a vCPU that halts takes ~1 ms to wake, and the scheduler packs
    short-lived wake-ups onto one vCPU, so a blocking hand-off between two processes
    costs ~1 ms and the two never run in parallel; a pinned process that spins on
    shared memory hands off in microseconds.
    """
    if spin_s <= 0.0:
        return
    deadline = time.perf_counter() + spin_s
    while counter[index] == seen:
        os.sched_yield()  # lets another runnable process on this CPU go first
        if time.perf_counter() > deadline:
            return


def _pin(cpu: int | None) -> None:
    if cpu is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {cpu})


class _Block:
    """Envs ``first .. first + len(envs) - 1`` of a pool, stepped in this process."""

    def __init__(self, envs: list[gym.Env], first: int, views: tuple[np.ndarray, ...]) -> None:
        self.envs, self.first = envs, first
        self.obs, self.actions, self.rewards, self.terminated, self.truncated, self.active = views[:6]
        self.sums: list[dict[str, float]] = [{} for _ in envs]
        self.auto_reset = True

    def step(self) -> list[EpisodeEnd]:
        obs, actions, rewards, terminated, truncated, active = (
            self.obs, self.actions, self.rewards, self.terminated, self.truncated, self.active)
        ended: list[EpisodeEnd] = []
        for local, env in enumerate(self.envs):
            i = self.first + local
            if not active[i]:
                continue
            ob, reward, term, trunc, info = env.step(actions[i])
            total = self.sums[local]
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
                self.sums[local] = {}
                if self.auto_reset:
                    ob, _ = env.reset()
            obs[i] = ob
        return ended

    def handle(self, command: str, data: Any) -> Any:
        """Every command but ``step``; env indices in ``data`` are the pool's."""
        envs, first = self.envs, self.first
        if command == "reset":
            seeds, options = data
            for local, env in enumerate(envs):
                i = first + local
                kwargs = {"options": options[i]} if options[i] else {}
                self.obs[i], _ = env.reset(seed=seeds[i], **kwargs)
                self.sums[local] = {}
            return None
        if command == "auto_reset":
            self.auto_reset = bool(data)
            return None
        if command == "get_attr":
            return [envs[i - first].get_wrapper_attr(data[0]) for i in data[1]]
        if command == "set_attr":
            return [setattr(envs[i - first], data[0], data[1]) for i in data[2]]
        if command == "env_method":
            name, args, kwargs, indices = data
            return [envs[i - first].get_wrapper_attr(name)(*args, **kwargs) for i in indices]
        if command == "is_wrapped":
            from stable_baselines3.common.env_util import is_wrapped

            return [is_wrapped(envs[i - first], data[0]) for i in data[1]]
        if command == "close":
            for env in envs:
                env.close()
            return None
        raise ValueError(f"unknown command {command!r}")


def _worker(conn: Connection, shared: _Shared, w: int, first: int, env_fns: CloudpickleWrapper,
            torch_threads: int, cpu: int | None, spin_s: float) -> None:
    """Worker ``w``: own envs ``first ..``; serve commands until ``close``."""
    _pin(cpu)
    try:
        import torch

        torch.set_num_threads(torch_threads)
    except ImportError:  # pragma: no cover - torch is a dependency
        pass
    views = shared.views()
    bells, answers = views[6], views[7]
    block = _Block([fn() for fn in env_fns.var], first, views)
    served = 0
    while True:
        _wait(bells, w, served, spin_s)
        try:
            message = conn.recv_bytes()
        except (EOFError, KeyboardInterrupt):
            break
        served += 1
        try:
            if message == _STEP:
                ended = block.step()
                reply = pickle.dumps(ended, pickle.HIGHEST_PROTOCOL) if ended else b""
            else:
                command, data = pickle.loads(message)  # from this pool's own parent process, never a file
                reply = pickle.dumps(block.handle(command, data), pickle.HIGHEST_PROTOCOL)
                if command == "close":
                    conn.send_bytes(reply)
                    break
        except Exception:  # noqa: BLE001 - handed to the parent, which raises it
            reply = _ERROR + traceback.format_exc().encode()
        conn.send_bytes(reply)
        answers[w] = served
    conn.close()


class EnvPool:
    """Envs in contiguous blocks: one block stepped here (``main_block``), one per worker process.

    Both sides spin (``spin_s``, 0 to block at once) on shared doorbells before
    blocking on their pipes: see :func:`_wait`. With ``pin`` this process is
    pinned to the first allowed CPU and worker ``j`` to the next ones in turn
    (restored by :meth:`close`). The default, on 2 cores, is one worker and a
    block here: two lanes, one per core.

    ``obs`` is the shared observation array (``n_envs x obs_dim`` float32): it is
    overwritten by the next step, so copy what you keep.
    """

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], n_workers: int = 1, main_block: bool = True,
                 start_method: str = "forkserver", torch_threads: int = 1, pin: bool = False,
                 spin_s: float = 0.05, main_envs: int | None = None) -> None:
        """``main_envs``: how many envs the block in this process steps (default: an equal share);
        fewer than the workers' leaves this process time for the policy and the learner."""
        if start_method == "fork":
            raise ValueError("start_method 'fork' is not supported (PyBullet and torch are not fork-safe); "
                             "use 'forkserver' or 'spawn'")
        self.n_envs = len(env_fns)
        lanes = n_workers + int(main_block)
        if self.n_envs < lanes or n_workers < 0 or lanes < 1:
            raise ValueError(f"an EnvPool of {n_workers} workers{' and a main block' if main_block else ''} "
                             f"needs at least {max(lanes, 1)} envs, got {self.n_envs}")
        self.n_workers = n_workers
        ctx = mp.get_context(start_method)
        probe = env_fns[0]()  # for the spaces; the workers build their own envs
        self.observation_space, self.action_space = probe.observation_space, probe.action_space
        probe.close()
        obs_dim = int(np.prod(self.observation_space.shape))
        act_dim = int(np.prod(self.action_space.shape))
        n = self.n_envs
        self._shared = _Shared(
            obs=ctx.RawArray("f", n * obs_dim), actions=ctx.RawArray("f", n * act_dim),
            rewards=ctx.RawArray("d", n), terminated=ctx.RawArray("B", n), truncated=ctx.RawArray("B", n),
            active=ctx.RawArray("B", n), bells=ctx.RawArray("q", max(n_workers, 1)),
            answers=ctx.RawArray("q", max(n_workers, 1)), n_envs=n, obs_dim=obs_dim, act_dim=act_dim,
            n_workers=n_workers,
        )
        views = self._shared.views()
        self.obs, self._actions, self.rewards, self.terminated, self.truncated, self._active = views[:6]
        self._bells, self._answers = views[6], views[7]
        self._active[:] = 1
        if main_block and main_envs is not None:
            if not 0 < main_envs <= n - n_workers:
                raise ValueError(f"main_envs must be in 1..{n - n_workers}, got {main_envs}")
            rest = np.linspace(main_envs, n, n_workers + 1).round().astype(int)
            bounds = np.concatenate([[0], rest])
        else:
            bounds = np.linspace(0, n, lanes + 1).round().astype(int)
        blocks = [range(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
        self._main_range = blocks.pop(0) if main_block else range(0)
        self._blocks = blocks  # one per worker
        cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
        self.pinned = pin and len(cpus) > 1
        self._spin_s = spin_s
        self._saved_affinity = set(cpus)
        self._conns: list[Connection] = []
        self._processes = []
        self._sent = [0] * n_workers
        for w, block in enumerate(self._blocks):
            parent, child = ctx.Pipe()
            cpu = cpus[(w + 1) % len(cpus)] if self.pinned else None
            fns = CloudpickleWrapper([env_fns[i] for i in block])
            process = ctx.Process(target=_worker, daemon=True,
                                  args=(child, self._shared, w, block.start, fns, torch_threads, cpu, self._spin_s))
            process.start()
            child.close()
            self._conns.append(parent)
            self._processes.append(process)
        if self.pinned:
            _pin(cpus[0])
        self._main = _Block([env_fns[i]() for i in self._main_range], self._main_range.start, views)
        self.closed = False

    # -------------------------------------------------------------- messages
    def _send(self, w: int, message: bytes) -> None:
        self._conns[w].send_bytes(message)
        self._sent[w] += 1
        self._bells[w] = self._sent[w]

    def _receive(self, w: int) -> bytes:
        _wait(self._answers, w, self._sent[w] - 1, self._spin_s)
        reply = self._conns[w].recv_bytes()
        if reply[:1] == _ERROR:
            raise RuntimeError("an EnvPool worker failed:\n" + reply[1:].decode())
        return reply

    def _call(self, command: str, data: Callable[[range], Any], workers: Sequence[int] | None = None,
              main: bool = True) -> tuple[Any, list[Any]]:
        """Run ``command`` with ``data(block)`` in the main block and in each of ``workers`` (all by default).

        Returns the main block's reply and the workers' replies.
        """
        targets = range(self.n_workers) if workers is None else workers
        for w in targets:
            self._send(w, pickle.dumps((command, data(self._blocks[w])), pickle.HIGHEST_PROTOCOL))
        mine = self._main.handle(command, data(self._main_range)) if main and len(self._main_range) else None
        return mine, [pickle.loads(self._receive(w)) for w in targets]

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
        if auto_reset != self._main.auto_reset:
            self._call("auto_reset", lambda block: auto_reset)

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
            self._send(w, _STEP)
        ended = self._main.step()
        for w in workers:
            reply = self._receive(w)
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
        indices = list(indices)
        here = [i for i in indices if i in self._main_range]
        grouped = {w: [i for i in indices if i in block] for w, block in enumerate(self._blocks)}
        workers = [w for w, mine in grouped.items() if mine]
        by_block = {block.start: grouped[w] for w, block in enumerate(self._blocks)}
        by_block[self._main_range.start if len(self._main_range) else -1] = here
        mine, replies = self._call(command, lambda block: payload(by_block.get(block.start, [])), workers,
                                   main=bool(here))
        by_env = dict(zip(here, mine or []))
        for w, reply in zip(workers, replies):
            by_env.update(zip(grouped[w], reply))
        return [by_env[i] for i in indices]

    def close(self) -> None:
        """Close the envs, stop the workers and restore this process's CPU affinity; safe to call twice."""
        if getattr(self, "closed", True):
            return
        self.closed = True
        self._main.handle("close", None)
        for w, conn in enumerate(self._conns):
            try:
                self._send(w, pickle.dumps(("close", None)))
                conn.recv_bytes()
            except (BrokenPipeError, EOFError, OSError):
                pass
            conn.close()
        for process in self._processes:
            process.join(timeout=5.0)
            if process.is_alive():
                process.terminate()
        if self.pinned:
            os.sched_setaffinity(0, self._saved_affinity)

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass


class SharedMemoryVecEnv(VecEnv):
    """Stable-Baselines3 ``VecEnv`` on an :class:`EnvPool` (auto-reset, lean infos; see the module doc)."""

    def __init__(self, env_fns: Sequence[Callable[[], gym.Env]], n_workers: int = 1, main_block: bool = True,
                 **pool_options: Any) -> None:
        self.pool = EnvPool(env_fns, n_workers=n_workers, main_block=main_block, **pool_options)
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
