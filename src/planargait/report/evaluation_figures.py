"""All figures of an evaluation, written into its ``figures/`` folder."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planargait.errors import DegenerateDataError, InputError
from planargait.gait.reference import human_kinematic_reference
from planargait.gait.report import GaitReport
from planargait.gait.trajectory import load_trajectory, recording_from_trajectory
from planargait.layout import EvaluationLayout, RunLayout
from planargait.report.figures import (
    contact_pattern_figure,
    cycle_angles_figure,
    elevation_loop_figure,
    joint_angles_figure,
    kinematics_figure,
    motion_figure,
    save_figure,
)

if TYPE_CHECKING:
    from planargait.evaluate.rollout import Evaluation

MOTION_FRAMES = 5
VIDEO_EVERY = 2  # render every 2nd control step: 30 fps for a 0.0165 s step


def featured_episode(evaluation: Evaluation) -> int:
    """The episode the figures show: the longest (the first among equals)."""
    return max(range(len(evaluation.episodes)), key=lambda i: (evaluation.episodes[i].steps, -i))


def motion_steps(heel_strike: np.ndarray, touchdown: np.ndarray | None, steps: int) -> tuple[list[int], str]:
    """Five steps from one left heel strike to the next (touchdowns, or the whole episode, as fallbacks)."""
    for events, what in ((heel_strike[:, 0], "left heel strike"), (touchdown[:, 0] if touchdown is not None else None, "left touchdown")):
        if events is None:
            continue
        hits = np.flatnonzero(events)
        if hits.size >= 2:
            # The last complete step: the gait has settled by then.
            start, end = int(hits[-2]), int(hits[-1])
            return [int(round(v)) for v in np.linspace(start, end, MOTION_FRAMES)], f"from one {what} to the next"
    return [int(round(v)) for v in np.linspace(0, steps, MOTION_FRAMES)], "over the whole episode (no complete step)"


def write_evaluation_figures(evaluation: Evaluation, folder: Path, source_run: Path | None, video: bool,
                             figures: bool = True, human_loop: bool = False, video_every: int = VIDEO_EVERY,
                             video_size: tuple[int, int] = (480, 360)) -> list[Path]:
    from planargait.report.analysis import human_reference

    layout = EvaluationLayout(folder)
    out = layout.figures
    out.mkdir(exist_ok=True)
    index = featured_episode(evaluation)
    episode = evaluation.episodes[index]
    arrays = load_trajectory(layout.trajectory(index))
    recording = recording_from_trajectory(arrays, source=str(episode.trajectory),
                                          min_hold_steps=evaluation.config.env.min_hold_steps)
    report = episode.report
    written: list[Path] = []
    label = f"{evaluation.config.preset} ({evaluation.policy.algo}), episode {index}, seed {episode.seed}"
    if figures:
        human = human_reference("walk1")
        tasks = [
            ("elevation_loop", (recording, report, f"Planar covariation: {label}", human if human_loop else None)),
            ("elevation_cycle", (recording, report, human)),
            ("joint_angles", (recording, report, np.degrees(arrays["joint_angles"]), human)),
            ("contact_pattern", (recording, arrays["contact_s_min"], arrays["contact_s_max"])),
            ("kinematics", (GaitReport.from_dict(evaluation.summary), human_kinematic_reference(),
                            f"Kinematics, mean of {len(evaluation.episodes)} episodes: "
                            f"{evaluation.config.preset} ({evaluation.policy.algo})")),
        ]
        if source_run is not None:
            tasks.append(("learning_curves", (source_run, f"{evaluation.config.preset} ({evaluation.policy.algo})")))
        # Figures are independent: draw them in worker processes while this one
        # replays the episode for the motion frames.
        with _pool() as pool:
            futures = [pool.submit(_draw, kind, args, out / kind) for kind, args in tasks]
            steps, how = motion_steps(recording.heel_strike, recording.touchdown, episode.steps)
            frames = _frames(evaluation, arrays, episode.seed, steps)
            cycle = [f"({k + 1}) {100 * (s - steps[0]) / max(steps[-1] - steps[0], 1):.0f} %" for k, s in enumerate(steps)]
            written += save_figure(motion_figure([frames[s] for s in steps], cycle, f"One step, {how}: {label}"),
                                   out / "motion")
            for future in futures:
                written += future.result()
    if video:
        from planargait.report.video import write_videos

        frames = _frames(evaluation, arrays, episode.seed, list(range(0, episode.steps + 1, video_every)), video_size)
        ordered = [frames[s] for s in sorted(frames)]
        control_dt = evaluation.config.env.control_dt
        written += write_videos(ordered, layout.video, fps=1.0 / (control_dt * video_every))
    return written


def _frames(evaluation: Evaluation, arrays: dict, seed: int, steps: list[int],
            size: tuple[int, int] = (480, 360)) -> dict[int, np.ndarray]:
    """Images of recorded steps: from the stored states, or by replaying the episode (older files)."""
    from planargait.evaluate.rollout import render_states
    from planargait.learn.rollout import run_episode

    if "qpos" in arrays and "qvel" in arrays:
        return render_states(evaluation.config, arrays["qpos"], arrays["qvel"], steps, *size)
    frames = run_episode(evaluation.policy, evaluation.config, seed, render_steps=set(steps),
                         width=size[0], height=size[1])["frames"]
    _check_replay(frames, steps)
    return frames


def _check_replay(frames: dict[int, np.ndarray], steps: list[int]) -> None:
    missing = [s for s in steps if s not in frames]
    if missing:
        raise InputError(f"the replay ended before step {missing[0]}; the policy or environment is not deterministic")


def _pool():
    """Two worker processes (forked: the figure code is already imported), or one where fork is missing."""
    import concurrent.futures
    import multiprocessing
    import os

    if "fork" not in multiprocessing.get_all_start_methods():
        return concurrent.futures.ThreadPoolExecutor(max_workers=1)
    _warm_up()
    workers = max(1, min(2, os.cpu_count() or 1))
    return concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"))


def _warm_up() -> None:
    """Draw a tiny figure once, so forked workers inherit loaded fonts and caches."""
    import io

    import matplotlib.pyplot as plt

    figure = plt.figure(figsize=(1, 1))
    axes = figure.add_subplot(projection="3d")
    axes.plot([0, 1], [0, 1], [0, 1])
    axes.set_title("warm-up")
    for fmt in ("png", "svg"):
        figure.savefig(io.BytesIO(), format=fmt)
    plt.close(figure)


def _draw(kind: str, args: tuple, stem: Path) -> list[Path]:
    """Build one figure and save it (runs in a worker process)."""
    if kind == "elevation_loop":
        recording, report, title, reference = args
        try:
            return save_figure(elevation_loop_figure(recording, report, title=title, reference=reference), stem)
        except DegenerateDataError:
            return []  # an episode too short for a plane: the report says why
    if kind == "elevation_cycle":
        return save_figure(cycle_angles_figure(*args), stem)
    if kind == "joint_angles":
        return save_figure(joint_angles_figure(*args), stem)
    if kind == "contact_pattern":
        return save_figure(contact_pattern_figure(*args), stem)
    if kind == "kinematics":
        return save_figure(kinematics_figure(*args), stem)
    if kind == "learning_curves":
        return _learning_curves(*args, stem)
    raise ValueError(kind)


def _learning_curves(run: Path, label: str, stem: Path) -> list[Path]:
    from planargait.report.curves import learning_curves_figure, read_metrics

    layout = RunLayout(run)
    try:
        metrics = read_metrics(layout.metrics)
    except InputError:
        return []
    x_key = "episodes" if layout.algo() == "reinforce" else "env_steps"
    return save_figure(learning_curves_figure({label: [metrics]}, x_key=x_key), stem)
