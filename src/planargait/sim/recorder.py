"""``TrajectoryRecorder``: write each episode of the walker as a SPEC 4 ``trajectory.npz``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from planargait.errors import InputError
from planargait.gait.trajectory import save_trajectory
from planargait.sim.rewards import TERM_NAMES

_NEEDED_INFO = ("points", "elevation_deg", "contact", "contact_s_min", "contact_s_max", "events", "torso_xyz")


class TrajectoryRecorder(gym.Wrapper):
    """Record every control step of a :class:`~planargait.sim.walker.WalkerEnv` episode.

    Row 0 is the state after ``reset``; row k the state after k control steps,
    with the action (clipped to [-1, 1]), torques and reward terms of the step
    that led to it (zeros in row 0). Gait events, which the environment confirms
    ``delay_steps`` after they happen, are dated back to the step they happened.
    The file (SPEC 4 keys plus ``dt``, ``mass_kg`` and ``terminated``) is written
    atomically when the episode ends (terminated or truncated), or at
    :meth:`close` for an unfinished episode, and is readable by
    :func:`planargait.gait.trajectory.load_trajectory` and ``planargait analyze``.

    Args:
        env: a WalkerEnv, possibly wrapped (TimeLimit, OrderEnforcing, ...).
        path: the file to write; with ``{episode}`` in it (e.g.
            ``"runs/eval/trajectory_{episode:03d}.npz"``) every episode gets its
            own file, numbered from 0; otherwise each episode overwrites it.
    """

    def __init__(self, env: gym.Env, path: str | os.PathLike) -> None:
        super().__init__(env)
        self.path_template = str(path)
        self.episode = -1
        self.last_path: Path | None = None
        self._rows: dict[str, list] | None = None
        self._saved = True
        self._terminated = False

    # Gymnasium API ----------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._flush()
        obs, info = self.env.reset(seed=seed, options=options)
        self._check_info(info)
        self.episode += 1
        self._rows = {key: [] for key in _ROW_KEYS}
        self._events = {key: [] for key in ("touchdown", "liftoff", "heel_strike", "toe_off")}
        self._append(info, np.zeros(6), np.zeros(6), np.zeros(len(TERM_NAMES)))
        self._saved = False
        self._terminated = False
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._rows is not None and not self._saved:
            clipped = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
            terms = np.array([info.get(f"reward_{name}", 0.0) for name in TERM_NAMES], dtype=float)
            self._append(info, clipped, np.asarray(info.get("torques", np.zeros(6)), float), terms)
            row = len(self._rows["t"]) - 1
            for event in info["events"]:
                when = max(row - event.delay_steps, 0)
                self._events[event.kind].append((when, event.leg))
                if event.heel_strike:
                    self._events["heel_strike"].append((when, event.leg))
                if event.toe_off:
                    self._events["toe_off"].append((when, event.leg))
            if terminated or truncated:
                self._terminated = bool(terminated)
                self._flush()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self._flush()
        super().close()

    # Internals ----------------------------------------------------------------
    @staticmethod
    def _check_info(info: dict[str, Any]) -> None:
        missing = [key for key in _NEEDED_INFO if key not in info]
        if missing:
            raise InputError(
                f"TrajectoryRecorder needs a planargait WalkerEnv: info lacks {', '.join(missing)}; "
                "wrap an env made with planargait/Walker2D-v0"
            )

    def _append(self, info: dict[str, Any], action: np.ndarray, torques: np.ndarray, terms: np.ndarray) -> None:
        rows = self._rows
        rows["t"].append(len(rows["t"]) * self.env.unwrapped.dt)
        rows["elevation"].append(np.asarray(info["elevation_deg"], float))
        rows["points"].append(np.asarray(info["points"], float))
        contact = np.asarray(info["contact"], bool)
        rows["contact"].append(contact)
        # info marks a foot without contact with -1; SPEC 4 wants NaN.
        rows["contact_s_min"].append(np.where(contact, np.asarray(info["contact_s_min"], float), np.nan))
        rows["contact_s_max"].append(np.where(contact, np.asarray(info["contact_s_max"], float), np.nan))
        rows["torso_xyz"].append(np.asarray(info["torso_xyz"], float))
        rows["torso_pitch"].append(float(info["torso_pitch"]))
        rows["joint_angles"].append(np.asarray(info["joint_angles"], float))
        rows["joint_speeds"].append(np.asarray(info["joint_speeds"], float))
        rows["qpos"].append(np.asarray(info["qpos"], float))
        rows["qvel"].append(np.asarray(info["qvel"], float))
        rows["torques"].append(torques)
        rows["actions"].append(action)
        rows["reward_terms"].append(terms)

    def _flush(self) -> None:
        if self._rows is None or self._saved or not self._rows["t"]:
            return
        arrays = {key: np.asarray(values) for key, values in self._rows.items()}
        steps = arrays["t"].shape[0]
        for key, events in self._events.items():
            flags = np.zeros((steps, 2), dtype=bool)
            for when, leg in events:
                flags[when, leg] = True
            arrays[key] = flags
        arrays["reward_names"] = np.array(TERM_NAMES)
        arrays["dt"] = np.float64(self.env.unwrapped.dt)
        arrays["mass_kg"] = np.float64(self.env.unwrapped.mass_kg)
        arrays["terminated"] = np.bool_(self._terminated)
        arrays["engine"] = np.array(self.env.unwrapped.config.backend)
        path = Path(self.path_template.format(episode=self.episode)) if "{" in self.path_template else Path(self.path_template)
        self.last_path = save_trajectory(path, arrays)
        self._saved = True


_ROW_KEYS = (
    "t",
    "elevation",
    "points",
    "contact",
    "contact_s_min",
    "contact_s_max",
    "torso_xyz",
    "torso_pitch",
    "joint_angles",
    "joint_speeds",
    "qpos",
    "qvel",
    "torques",
    "actions",
    "reward_terms",
)
